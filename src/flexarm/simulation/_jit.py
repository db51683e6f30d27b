"""Compile plain Python functions around a jitted right-hand side, with a safe cache.

The integrators (:mod:`flexarm.simulation.dop853`, :mod:`flexarm.simulation.radau`)
and the arm's right-hand side (:mod:`flexarm.simulation._arm_rhs`) are written as
plain module-level functions that call a few global names (``_rhs``, the model
kernel, their helpers). They are compiled per right-hand side by cloning each
function into a namespace in which those names resolve to the compiled objects
(:func:`compile_around`), then jitting the clone with ``numba.njit``.

numba's disk cache (``cache=True``) checks only the source file of the cached
function itself, so a cached function that calls a jitted function of another module
would keep the old callee after that module is edited. Here every cached clone is
named after a hash of the source files it depends on (:func:`jit_cached`,
:func:`compile_around`), so an edit anywhere gives a new cache entry.

Every function is compiled ``nogil=True``: a run releases the GIL while it
integrates, so runs in threads proceed on all cores
(:func:`flexarm.simulation.batch.simulate_many`).
"""

from __future__ import annotations

import hashlib
import inspect
import types
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Literal

import numba

__all__ = ["clone", "compile_around", "jit_cached"]


def clone(func: Callable[..., Any], glb: dict[str, Any], suffix: str) -> Any:
    """A copy of ``func``, named ``<qualname>_<suffix>``, with the globals ``glb``.

    Parameters
    ----------
    func : function
        A plain module-level Python function.
    glb : dict
        The globals of the copy (a module namespace; its ``__name__`` becomes the
        copy's module).
    suffix : str
        Appended to the name, so that numba's cache keeps one entry per copy.

    Returns
    -------
    function
    """
    copy = types.FunctionType(
        func.__code__, glb, func.__name__, func.__defaults__, func.__closure__
    )
    copy.__qualname__ = f"{func.__qualname__}_{suffix}"
    copy.__module__ = glb["__name__"]
    return copy


def _fingerprint(func: Any, files: Sequence[str]) -> str:
    """A short hash of ``func``'s source and of the source ``files``."""
    h = hashlib.sha256()
    for path in dict.fromkeys((__file__, *files)):
        h.update(Path(path).read_bytes())
    py = getattr(func, "py_func", func)
    try:
        h.update(inspect.getsource(py).encode())
    except (OSError, TypeError):
        h.update(py.__code__.co_code)
    return h.hexdigest()[:10]


def jit_cached(func: Callable[..., Any], *, depends: Sequence[str] = ()) -> Any:
    """``numba.njit(cache=True, nogil=True)`` that never reuses stale machine code.

    The cache entry is named after a hash of ``func``'s source and of the files in
    ``depends``; an edit of any of them gives a new entry.

    Parameters
    ----------
    func : function
        A plain module-level Python function (numba-compatible).
    depends : sequence of str
        Source files of the jitted functions it calls.

    Returns
    -------
    numba dispatcher
    """
    return numba.njit(cache=True, nogil=True)(
        clone(func, func.__globals__, _fingerprint(func, depends))
    )


def compile_around(
    rhs: Callable[..., Any],
    namespace: dict[str, Any],
    names: Sequence[str],
    *,
    inline: Sequence[str] = (),
    cache: bool = False,
    depends: Sequence[str] = (),
) -> dict[str, Any]:
    """Jit the functions ``names`` of ``namespace`` with ``_rhs`` bound to ``rhs``.

    Each function is cloned into a copy of ``namespace`` in which ``_rhs`` and the
    other ``names`` resolve to the compiled clones (so a helper imported into
    ``namespace`` from another module is compiled here too). ``inline`` names are
    inlined at numba level into their callers: every separately compiled function
    that calls the right-hand side links (and LLVM re-optimises) the whole model
    kernel, so fewer of them compile faster.

    Parameters
    ----------
    rhs : numba dispatcher
        The right-hand side ``rhs(t, y, seg, data, out)``; a module-level function.
    namespace : dict
        Module globals holding every function in ``names``.
    names : sequence of str
        Functions to compile, callees before callers.
    inline : sequence of str
        Those of ``names`` to inline into their callers.
    cache : bool
        Cache the machine code on disk (numba ``cache=True``). The clones are then
        named after ``rhs`` and a hash of its source, of the source files of the
        compiled functions, of ``namespace``'s module and of ``depends``.
    depends : sequence of str
        Source files ``rhs`` calls into (for the cache key).

    Returns
    -------
    dict
        The namespace of the compiled clones.

    Raises
    ------
    KeyError
        A name of ``names`` that ``namespace`` does not hold.
    """
    glb = dict(namespace)
    glb["_rhs"] = rhs
    suffix = getattr(rhs, "__name__", "rhs")
    sources = {name: namespace[name] for name in names}
    if cache:
        files = (
            namespace["__file__"],
            *(f.__code__.co_filename for f in sources.values()),
            *depends,
        )
        suffix = f"{suffix}_{_fingerprint(rhs, files)}"
    for name, source in sources.items():
        how: Literal["always", "never"] = "always" if name in inline else "never"
        glb[name] = numba.njit(cache=cache, inline=how, nogil=True)(
            clone(source, glb, suffix)
        )
    return glb
