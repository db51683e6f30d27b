"""numba at arm's length: cloned, cached compilation and kernels that start interpreted.

Two tools every stage with compiled code uses:

* :func:`clone` and :func:`jit_cached` — numba's disk cache (``cache=True``) checks
  only the source file of the cached function itself, so a cached function that
  calls a jitted function of another module would keep the old callee after that
  module is edited. A cached clone is named after a hash of the source files it
  depends on, so an edit anywhere gives a new cache entry.
* :class:`kernel` — a numba kernel that is plain Python until it is first called
  compiled. numba itself is imported only then (importing numba and loading its
  cached machine code costs about a second; a small modal problem runs in
  milliseconds as Python). Inside :func:`interpreted` (``flexarm modes`` uses it),
  or with the environment variable ``FLEXARM_JIT=0``, kernels run as the same Python
  code; their results agree with the compiled ones to rounding (a few 1e-16).
* :func:`on_compile` — a hook called when numba compiles afresh (a cache miss), for
  the command line's notice that a first run compiles.
* :func:`njit` — ``numba.njit`` for a module-level function, deferred until numba is
  first needed (:func:`ensure_numba`), so that importing a module with compiled
  code does not import numba: a command whose kernels load ahead-of-time compiled
  (:mod:`flexarm._aot`) never imports it. Until then the module holds a stand-in
  that becomes the dispatcher at the first compiled use; :func:`on_numba` names
  a module's numba extensions (intrinsics, overloads), registered at that moment.

Everything is compiled ``nogil=True``: a compiled run releases the GIL, so runs in
threads proceed on all cores (:func:`flexarm.simulation.batch.simulate_many`).
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import os
import sys
import threading
import types
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "clone",
    "ensure_numba",
    "interpreted",
    "jit_cached",
    "kernel",
    "njit",
    "on_compile",
    "on_numba",
    "resolved",
]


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
    """A short hash of ``func``'s source file and of the source ``files``.

    The whole file of ``func`` is hashed (reading it costs less than
    ``inspect.getsource``: start-up); a function without one hashes its bytecode.
    """
    import hashlib  # here: importing it costs a command without numba ~10 ms

    code = getattr(func, "py_func", func).__code__
    own = code.co_filename
    h = hashlib.sha256()
    for path in dict.fromkeys((__file__, *files)):
        h.update(Path(path).read_bytes())
    # the function's own file, or its bytecode without one (exec'd code)
    h.update(Path(own).read_bytes() if os.path.isfile(own) else code.co_code)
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
    numba = ensure_numba()
    return numba.njit(cache=True, nogil=True)(
        clone(func, func.__globals__, _fingerprint(func, depends))
    )


_INTERPRETED: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "flexarm_interpreted", default=os.environ.get("FLEXARM_JIT", "1") == "0"
)


@contextlib.contextmanager
def interpreted() -> Iterator[None]:
    """Run every :class:`kernel` called inside as plain Python (no numba import)."""
    token = _INTERPRETED.set(True)
    try:
        yield
    finally:
        _INTERPRETED.reset(token)


class kernel:
    """``numba.njit(cache=True, nogil=True)``, compiled on first compiled use (module
    docstring).

    The decorated function is written for numba (plain scalars and arrays) and may
    call other kernels by their global names. Compiled, it is a clone whose globals
    name the compiled callees, cached on disk under a hash of its own source and of
    every kernel it reaches (:func:`jit_cached`); interpreted, it is the function
    itself, calling the callees' Python code.

    Attributes
    ----------
    py_func : function
        The Python function.
    """

    def __init__(self, func: Callable[..., Any]) -> None:
        self.py_func = func
        self._compiled: Any = None
        functools.update_wrapper(self, func)

    def __call__(self, *args: Any) -> Any:
        if _INTERPRETED.get():
            return self.py_func(*args)
        return (self._compiled or self.compiled)(*args)

    def _callees(self) -> dict[str, kernel]:
        names = self.py_func.__code__.co_names
        glb = self.py_func.__globals__
        return {n: glb[n] for n in names if isinstance(glb.get(n), kernel)}

    def _files(self, seen: set[int] | None = None) -> list[str]:
        """Source files of this kernel and of every kernel it reaches."""
        seen = set() if seen is None else seen
        if id(self) in seen:
            return []
        seen.add(id(self))
        files = [self.py_func.__code__.co_filename]
        for callee in self._callees().values():
            files += callee._files(seen)
        return files

    @property
    def compiled(self) -> Any:
        """The numba dispatcher (built, and loaded from or written to the cache,
        once)."""
        if self._compiled is None:
            numba = ensure_numba()
            glb = dict(self.py_func.__globals__)
            for name, callee in self._callees().items():
                glb[name] = callee if callee is self else callee.compiled
            suffix = _fingerprint(self.py_func, sorted(set(self._files())))
            jit = numba.njit(cache=True, nogil=True)
            dispatcher = jit(clone(self.py_func, glb, suffix))
            glb[self.py_func.__name__] = dispatcher  # recursion, if any
            self._compiled = dispatcher
        return self._compiled

    def __repr__(self) -> str:
        return f"<flexarm kernel {self.py_func.__module__}.{self.py_func.__qualname__}>"


# ---------------------------------------------------------------- deferred njit
class _Deferred:
    """``numba.njit(**options)(func)`` made at :func:`ensure_numba` (:func:`njit`).

    Calling it, or reading an attribute the function has not, makes the dispatcher;
    :attr:`py_func` is the Python function without numba.
    """

    def __init__(self, func: Callable[..., Any], options: dict[str, Any]) -> None:
        self.py_func = func
        self._options = options
        self._dispatcher: Any = None
        functools.update_wrapper(self, func)

    @property
    def dispatcher(self) -> Any:
        """The numba dispatcher (numba imported, every deferred function made)."""
        if self._dispatcher is None:
            ensure_numba()
        return self._dispatcher

    def __call__(self, *args: Any) -> Any:
        return (self._dispatcher or self.dispatcher)(*args)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.dispatcher, name)

    def __repr__(self) -> str:
        return f"<deferred numba function {self.py_func.__qualname__}>"


_PENDING: list[_Deferred] = []
_EXTENSIONS: list[Callable[[], None]] = []
_ACTIVE: list[bool] = []  # [True] once numba is in use
_LOCK = threading.RLock()


def njit(**options: Any) -> Callable[[Callable[..., Any]], Any]:
    """``numba.njit(**options)``, deferred until numba is first needed.

    Before :func:`ensure_numba` the decorated name is a stand-in, replaced by the
    dispatcher in every module of flexarm that holds it when numba comes in;
    afterwards (or once numba is imported anyway) the dispatcher itself.
    """

    def decorate(func: Callable[..., Any]) -> Any:
        deferred = _Deferred(func, options)
        with _LOCK:
            _PENDING.append(deferred)
            if _ACTIVE or "numba" in sys.modules:
                ensure_numba()
                return deferred.dispatcher
        return deferred

    return decorate


def on_numba(install: Callable[[], None]) -> None:
    """Call ``install()`` (a module's numba extensions) when numba comes in (now if
    it is in use)."""
    with _LOCK:
        _EXTENSIONS.append(install)
        if _ACTIVE:
            ensure_numba()


_COMPILE_HOOKS: list[Callable[[str], None]] = []
_LISTENING: list[bool] = []  # [True] once the listener is asked for (once a process)


def on_compile(hook: Callable[[str], None]) -> None:
    """Call ``hook(name)`` whenever numba starts to compile afresh (not a load from
    numba's disk cache, nor a module built ahead of time) the function a call from
    Python needs: the outermost compile only, not the callees it compiles on the
    way; ``name`` is that function's qualified name. An exception in ``hook`` is
    ignored. Installed when numba comes in (:func:`on_numba`); a hook is kept for
    the process."""
    with _LOCK:
        _COMPILE_HOOKS.append(hook)
        if not _LISTENING:
            _LISTENING.append(True)
            on_numba(_listen_to_compiles)


def _listen_to_compiles() -> None:
    """Register the listener of numba's ``numba:compile`` events (numba's event API:
    a compile, after a cache miss) that calls the :func:`on_compile` hooks."""
    from numba.core import event

    depth = threading.local()  # compiles nest: a callee compiles inside its caller

    class _Outermost(event.Listener):  # type: ignore[misc]
        def on_start(self, ev: Any) -> None:
            level = getattr(depth, "n", 0)
            depth.n = level + 1
            if level == 0:
                func = getattr(ev.data.get("dispatcher"), "py_func", None)
                name = str(getattr(func, "__qualname__", ""))
                for hook in list(_COMPILE_HOOKS):
                    with contextlib.suppress(Exception):
                        hook(name)

        def on_end(self, ev: Any) -> None:
            depth.n = max(0, getattr(depth, "n", 1) - 1)

    event.register("numba:compile", _Outermost())


def ensure_numba() -> Any:
    """Import numba, register the extensions of :func:`on_numba`, make the
    dispatchers of :func:`njit` and put them in place of their stand-ins.

    Returns the numba module. Every path that compiles or loads with numba calls it
    first (:func:`jit_cached`, :class:`kernel`, ``compile_around``).
    """
    import numba

    with _LOCK:
        if not _ACTIVE:
            _ACTIVE.append(True)
        made = bool(_PENDING)
        while _EXTENSIONS or _PENDING:
            if _EXTENSIONS:
                _EXTENSIONS.pop(0)()
                continue
            deferred = _PENDING.pop(0)
            deferred._dispatcher = numba.njit(**deferred._options)(deferred.py_func)
        if made:
            _replace_stand_ins()
    return numba


def _replace_stand_ins() -> None:
    """The made dispatchers in place of their stand-ins in flexarm's modules."""
    for name, module in list(sys.modules.items()):
        if not name.startswith("flexarm") or module is None:
            continue
        space = vars(module)
        for key, value in list(space.items()):
            if isinstance(value, _Deferred) and value._dispatcher is not None:
                space[key] = value._dispatcher


def resolved(value: Any) -> Any:
    """The dispatcher of a stand-in of :func:`njit` (numba in use), else ``value``."""
    return value.dispatcher if isinstance(value, _Deferred) else value
