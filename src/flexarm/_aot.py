"""Kernels compiled ahead of time: a warm command that never imports numba.

Importing numba costs 0.4-0.5 s, most of a warm ``flexarm simulate`` (issue 11,
goal 5: at most 0.5 s). An :class:`Entry` is a compiled entry point called from
Python (an integrator's step, the kinetic-energy series): the first time it runs
for some argument types it runs numba's JIT as before, and asks for an
ahead-of-time build of the same function for those types; a later process finds
the built CPython extension module in the kernel cache and calls it, with neither
numba nor LLVM imported.

* **Build.** ``numba.pycc`` (numba's AOT compiler) compiles the very function the
  JIT compiled (the dispatcher's Python function, with the same globals) for the
  argument types of the call, into an extension module with numba's runtime (NRT)
  linked in, for this machine's CPU and its features as the JIT does, releasing
  the GIL as the JIT's ``nogil=True``; results are those of the JIT bit for bit
  (tests/test_aot.py). It needs a C compiler (numba's helpers are C). A process
  that asked for builds starts one background process at its exit
  (``python -m flexarm._aot``, at a lower priority; it builds every pending
  request, some 30-60 s each, under a lock): the run itself is not slowed.
  Without ``numba.pycc`` or a C compiler nothing is built and everything runs
  JIT-compiled as before; a failed build leaves a ``.failed`` note and is not
  retried until it is pruned.
* **Where, and when valid.** In :func:`flexarm._kernel_cache.cache_dir`'s
  directory (the flexarm, numba and Python versions), under ``aot/``, one module
  per entry and argument types, named after a hash of the entry, the types, the
  source files of flexarm's compiled code (:data:`SOURCE_DIRS`: an edit anywhere in
  them gives new names), the exact Python, NumPy and numba versions and the CPU
  (model and flags). A module that does not load is deleted and the JIT runs.
  Loading one refreshes its time; :func:`flexarm._kernel_cache.prune_cache`
  deletes those not used for 30 days, as the JIT's entries.
* **Off.** ``FLEXARM_AOT=0`` neither uses nor builds modules (the test suite
  sets it: its runs are the JIT's), nor does a cache left to numba
  (``FLEXARM_CACHE_DIR=""``).
"""

from __future__ import annotations

import contextlib
import importlib.machinery
import importlib.util
import os
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._kernel_cache import cache_dir, cache_root

__all__ = [
    "SOURCE_DIRS",
    "Entry",
    "aot_dir",
    "build_pending",
    "dispatcher_of",
    "enabled",
    "nameable",
    "type_key",
]

_PACKAGE = Path(__file__).resolve().parent
#: flexarm's compiled code: every ``.py`` file in these (relative to the package),
#: and this module, are part of a built module's name.
SOURCE_DIRS = ("dynamics", "simulation")
_EXTRA_SOURCES = ("_jit.py", "_aot.py")
_SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]
_PREFIX = "flexarm_aot_"
_LOCK_NAME = "build.lock"
#: A build lock older than this [s], or whose process is gone, is taken as left by
#: a killed build.
_STALE_LOCK = 3600.0
#: ``build.log`` starts afresh past this size [bytes].
_LOG_LIMIT = 1 << 20


def enabled() -> bool:
    """True unless ``FLEXARM_AOT=0`` or the cache is numba's own choice."""
    return os.environ.get("FLEXARM_AOT", "1") != "0" and cache_root() is not None


def aot_dir() -> Path | None:
    """The directory of the built modules (None when not :func:`enabled`)."""
    root = cache_root()
    if root is None or os.environ.get("FLEXARM_AOT", "1") == "0":
        return None
    return cache_dir(root, _numba_version()) / "aot"


def _numba_version() -> str:
    """numba's version without importing numba (its versioneer file), "none" if
    numba is not installed."""
    if "numba" in sys.modules:
        return str(sys.modules["numba"].__version__)
    # on the path, not through the meta path: flexarm._kernel_cache's finder would
    # take its one-shot configuration hook off for this look-up
    spec = importlib.machinery.PathFinder.find_spec("numba")
    if spec is None or spec.origin is None:
        return "none"
    text = ""
    with contextlib.suppress(OSError):
        text = (Path(spec.origin).parent / "_version.py").read_text()
    marker = '"version": "'
    at = text.find(marker)
    if at < 0:  # pragma: no cover - another numba layout
        from importlib.metadata import version

        return version("numba")
    return text[at + len(marker) : text.index('"', at + len(marker))]


_FINGERPRINT: list[str] = []


def _fingerprint() -> str:
    """A hash of the sources (:data:`SOURCE_DIRS`), versions and CPU (once)."""
    if not _FINGERPRINT:
        import hashlib
        import platform

        from flexarm._version import __version__

        h = hashlib.sha256()
        files = sorted(p for d in SOURCE_DIRS for p in (_PACKAGE / d).glob("*.py")) + [
            _PACKAGE / name for name in _EXTRA_SOURCES
        ]
        for path in files:
            h.update(path.name.encode())
            h.update(path.read_bytes())
        for item in (
            __version__, sys.version, _SUFFIX, np.__version__, _numba_version(),
            platform.machine(), _cpu(),
        ):  # fmt: skip
            h.update(str(item).encode() + b"\0")
        _FINGERPRINT.append(h.hexdigest())
    return _FINGERPRINT[0]


def _cpu() -> str:
    """The CPU's model and instruction-set flags (Linux), else the processor name."""
    with contextlib.suppress(OSError):
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as info:
            lines = []
            for line in info:
                if not line.strip():
                    break  # the first processor's record
                if line.startswith(("model name", "flags", "vendor_id", "Features")):
                    lines.append(line.strip())
            return "\n".join(lines)
    import platform

    return platform.processor()


# ------------------------------------------------------------------ argument types
class _Untyped(Exception):
    """An argument whose numba type this module does not derive."""


def type_key(args: Sequence[Any]) -> tuple[Any, ...] | None:
    """A key of the numba types of ``args`` (without numba), None if unknown.

    Two argument lists with the same key have the same numba types (the key holds
    what numba's ``typeof`` reads: dtype, dimensions, layout, writeability; the
    class of a named tuple); a built module is called only with the key of the call
    it was built for.
    """
    try:
        return tuple(_key(a) for a in args)
    except _Untyped:
        return None


def _key(value: Any) -> Any:
    kind = type(value)
    if kind is np.ndarray:
        flags = value.flags
        layout = "C" if flags.c_contiguous else "F" if flags.f_contiguous else "A"
        return ("a", value.dtype.str, value.ndim, layout, flags.writeable)
    if kind is bool or kind is float or kind is complex:
        return kind.__name__
    if kind is int:
        if -(2**63) <= value < 2**63:
            return "int"
        raise _Untyped
    if kind in (np.float64, np.int64, np.bool_):
        return ("s", kind.__name__)
    if isinstance(value, tuple):
        name = "" if kind is tuple else f"{kind.__module__}.{kind.__qualname__}"
        if name and not hasattr(kind, "_fields"):
            raise _Untyped
        return ("t", name, tuple(_key(v) for v in value))
    raise _Untyped


# ------------------------------------------------------------------ the entries
def nameable(module: Any) -> bool:
    """True when ``module`` is what importing its name gives, so that an
    :class:`Entry`'s recipe (and a build process) can name it; a kernel module made
    at run time (not in ``sys.modules`` under its name) runs on the JIT only."""
    return sys.modules.get(getattr(module, "__name__", "")) is module


class Entry:
    """A compiled entry point: built ahead of time when there is a build, else JIT.

    Parameters
    ----------
    recipe : tuple of str
        ``(module, function, *arguments)``: ``module.function(*arguments)`` returns
        the numba dispatcher (the JIT path; the build process makes it so).
    """

    def __init__(self, recipe: tuple[str, ...]) -> None:
        self.recipe = recipe
        self._lock = threading.Lock()  # runs in threads (simulate_many)
        self._dispatcher: Any = None
        self._built: dict[Any, Any] = {}
        self._asked: set[Any] = set()

    @property
    def dispatcher(self) -> Any:
        """The JIT's numba dispatcher (made, or loaded from numba's cache, once)."""
        if self._dispatcher is None:
            with self._lock:
                if self._dispatcher is None:
                    self._dispatcher = resolve(self.recipe)
        return self._dispatcher

    def __call__(self, *args: Any) -> Any:
        key = type_key(args)
        if key is not None:
            if key not in self._built:
                with self._lock:
                    if key not in self._built:
                        self._built[key] = _load(self.recipe, key)
            built = self._built[key]
            if built is not None:
                return built(*args)
        result = self.dispatcher(*args)
        if key is not None and key not in self._asked:
            self._asked.add(key)
            _request(self.recipe, key, self.dispatcher, args)
        return result

    def __repr__(self) -> str:
        return f"<flexarm compiled entry {':'.join(self.recipe)}>"


def resolve(recipe: tuple[str, ...]) -> Any:
    """The dispatcher of a recipe (:class:`Entry`)."""
    module, function, *arguments = recipe
    return getattr(importlib.import_module(module), function)(*arguments)


def dispatcher_of(module: str, name: str) -> Any:
    """The dispatcher of the module-level compiled function ``module.name`` (a
    recipe for :class:`Entry`: ``("flexarm._aot", "dispatcher_of", module, name)``)."""
    from flexarm._jit import resolved

    return resolved(getattr(importlib.import_module(module), name))


def _name(recipe: tuple[str, ...], key: tuple[Any, ...]) -> str:
    """The module name of a build: a hash of the recipe, the key and the sources."""
    import hashlib

    text = repr((recipe, key, _fingerprint()))
    return _PREFIX + hashlib.sha256(text.encode()).hexdigest()[:24]


def _load(recipe: tuple[str, ...], key: tuple[Any, ...]) -> Any:
    """The built function for ``key``, None without one (or if it does not load:
    the file is deleted, to be built again)."""
    directory = aot_dir()
    if directory is None:
        return None
    name = _name(recipe, key)
    path = directory / f"{name}{_SUFFIX}"
    if not path.is_file():
        return None
    try:
        spec = importlib.util.spec_from_file_location(name, path)
        if spec is None or spec.loader is None:
            raise ImportError(name)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        function = module.entry
    except Exception:  # a corrupt or foreign file: the JIT instead
        with contextlib.suppress(OSError):
            path.unlink()
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # the last use, for prune_cache
    return function


# ------------------------------------------------------------------ requests
_SPAWN = threading.Lock()
_SPAWNED: list[bool] = []


def _request(
    recipe: tuple[str, ...], key: tuple[Any, ...], dispatcher: Any, args: Sequence[Any]
) -> None:
    """Ask for a build of ``dispatcher`` for the types of ``args`` (after a JIT call):
    a request file, and a build process at this one's exit."""
    directory = aot_dir()
    if directory is None or not _compiler():
        return
    name = _name(recipe, key)
    if (directory / f"{name}{_SUFFIX}").exists() or (
        directory / f"{name}.failed"
    ).exists():
        return
    types = tuple(dispatcher.typeof_pyval(a) for a in args)
    overload = dispatcher.overloads.get(types)
    if overload is None:  # pragma: no cover - a call numba did not compile as typed
        return
    import pickle

    requests = directory / "requests"
    with contextlib.suppress(OSError):
        requests.mkdir(parents=True, exist_ok=True)
        tmp = requests / f".{name}.{os.getpid()}.tmp"
        tmp.write_bytes(pickle.dumps((name, recipe, overload.signature)))
        os.replace(tmp, requests / f"{name}.pkl")
        with _SPAWN:
            if not _SPAWNED:
                _SPAWNED.append(True)
                import atexit

                atexit.register(_spawn_builder, directory)


def _compiler() -> bool:
    """True if the C compiler Python builds extensions with is on the path."""
    import shutil
    import sysconfig

    cc = (sysconfig.get_config_var("CC") or "cc").split()
    return bool(cc) and shutil.which(cc[0]) is not None


def _spawn_builder(directory: Path) -> None:
    """Start ``python -m flexarm._aot`` in the background (its own session, a lower
    priority, output in ``build.log``)."""
    import subprocess

    with contextlib.suppress(OSError):
        path = directory / "build.log"
        # kept short: a new log once it has grown past _LOG_LIMIT bytes
        large = path.exists() and path.stat().st_size > _LOG_LIMIT
        log = open(path, "wb" if large else "ab")
        with log:
            subprocess.Popen(
                [sys.executable, "-m", "flexarm._aot"],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=log,
                start_new_session=True,
                close_fds=True,
                preexec_fn=_lower_priority if os.name == "posix" else None,
            )


def _lower_priority() -> None:  # pragma: no cover - in the child
    with contextlib.suppress(OSError):
        os.nice(10)


# ------------------------------------------------------------------ building
def build_pending(directory: Path | None = None) -> list[Path]:
    """Build every requested module in ``directory`` (default :func:`aot_dir`).

    Waits for a build running in another process (its lock), then builds what is
    left. Returns the modules built; a failed build leaves ``<name>.failed``.
    """
    directory = aot_dir() if directory is None else directory
    if directory is None:
        return []
    built: list[Path] = []
    with _build_lock(directory):
        for request in sorted((directory / "requests").glob("*.pkl")):
            path = _build_request(directory, request)
            if path is not None:
                built.append(path)
    return built


@contextlib.contextmanager
def _build_lock(directory: Path) -> Any:
    """An exclusive lock file in ``directory`` (waits; takes over a stale one)."""
    import time

    directory.mkdir(parents=True, exist_ok=True)
    lock = directory / _LOCK_NAME
    while True:
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            break
        except FileExistsError:
            with contextlib.suppress(OSError):
                if _lock_left(lock, time.time()):
                    lock.unlink()
                    continue
            time.sleep(0.5)
    try:
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        yield
    finally:
        with contextlib.suppress(OSError):
            lock.unlink()


def _lock_left(lock: Path, now: float) -> bool:
    """True if the build lock ``lock`` was left behind: its process (the pid it
    holds) is gone, or it is older than :data:`_STALE_LOCK` [s]. Raises OSError
    when the lock cannot be read (taken away meanwhile)."""
    if now - lock.stat().st_mtime > _STALE_LOCK:
        return True
    text = lock.read_text().strip()
    if not text.isdigit():  # just made, its pid not yet written
        return False
    try:
        os.kill(int(text), 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # alive, another user's
        return False
    return False


def _build_request(directory: Path, request: Path) -> Path | None:
    """Build one request file's module; None if it failed (noted) or is gone."""
    import pickle
    import traceback

    try:
        name, recipe, signature = pickle.loads(request.read_bytes())
    except Exception:  # unreadable: a class of __main__, a torn file
        with contextlib.suppress(OSError):
            request.unlink()
        return None
    target = directory / f"{name}{_SUFFIX}"
    try:
        if not target.exists():
            _compile(name, resolve(recipe).py_func, signature, target)
    except Exception:  # noted; the JIT keeps serving the entry
        (directory / f"{name}.failed").write_text(traceback.format_exc())
        target = None  # type: ignore[assignment]
    with contextlib.suppress(OSError):
        request.unlink()
    return target


def _compile(name: str, func: Callable[..., Any], signature: Any, target: Path) -> None:
    """``numba.pycc`` of ``func`` for ``signature`` into the module file ``target``:
    this CPU and its features, the GIL released (module docstring)."""
    import tempfile
    import warnings

    from numba.core import codegen

    with warnings.catch_warnings():  # pycc is pending deprecation since numba 0.57
        warnings.simplefilter("ignore")
        from numba.pycc import CC, compiler

    original_features = codegen.AOTCPUCodegen._customize_tm_features
    original_compile = compiler.compile_extra

    def host_features(self: Any) -> str:
        return str(self._get_host_cpu_features())  # as the JIT (JITCPUCodegen)

    def compile_nogil(*args: Any, **kwargs: Any) -> Any:
        flags = args[5] if len(args) > 5 else kwargs["flags"]
        flags.release_gil = True  # as the JIT's nogil=True
        return original_compile(*args, **kwargs)

    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".build-") as tmp:
        cc = CC(name)
        cc.output_dir = tmp
        cc.target_cpu = "host"
        cc.export("entry", signature)(func)
        codegen.AOTCPUCodegen._customize_tm_features = host_features  # type: ignore[method-assign]
        compiler.compile_extra = compile_nogil
        try:
            cc.compile()
        finally:
            codegen.AOTCPUCodegen._customize_tm_features = original_features  # type: ignore[method-assign]
            compiler.compile_extra = original_compile
        os.replace(Path(tmp) / cc.output_file, target)


if __name__ == "__main__":  # pragma: no cover - the background build
    for built_path in build_pending():
        print(f"built {built_path}", flush=True)
