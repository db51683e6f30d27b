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

from collections.abc import Callable, Sequence
from typing import Any, Literal

from flexarm._jit import _fingerprint, clone, ensure_numba, jit_cached, resolved

__all__ = ["clone", "compile_around", "jit_cached"]  # clone, jit_cached: flexarm._jit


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
    numba = ensure_numba()
    glb = {name: resolved(value) for name, value in namespace.items()}
    glb["_rhs"] = rhs
    suffix = getattr(rhs, "__name__", "rhs")
    sources = {name: namespace[name] for name in names}
    if cache:
        files = (
            __file__,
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
