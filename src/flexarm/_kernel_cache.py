"""numba's disk cache of flexarm's kernels: where it lives, how it is kept safe.

The compiled-kernel cache (issue 11, instant start). :func:`install_cache`, called by
``import flexarm``, configures numba when numba is imported:

* **Where.** numba's cache files of flexarm's own functions go to :func:`cache_root`
  ``/<flexarm version>-numba<version>-py<XY>/<subpackage>/<module>-<content hash>/``:
  the user's cache directory (``$FLEXARM_CACHE_DIR``, else ``$XDG_CACHE_HOME/flexarm``
  or ``~/.cache/flexarm``; ``%LOCALAPPDATA%`` on Windows, ``~/Library/Caches`` on
  macOS), shared by every checkout and environment of the same versions — an entry
  is valid while the source file's *content* is unchanged (numba's content hash),
  wherever the file lives. ``FLEXARM_CACHE_DIR=""`` or a set ``NUMBA_CACHE_DIR``
  (without ``FLEXARM_CACHE_DIR``) leaves numba's own choice. Other functions (the
  user's) are untouched.
* **Safe under concurrency.** numba numbers a function's data files 1, 2, ... in the
  order its overloads are compiled; two processes compiling different overloads of
  one function at once (test workers, ``flexarm reproduce``'s warm-up) both write
  ``<f>.1.nbc`` and leave an index that names the other's machine code for their
  signature. Loading it runs machine code compiled for other argument types: the
  ``descr is NULL in PyArray_NewFromDescr`` fault (an array boxed with a dtype read
  from the wrong constant table), or worse. Here a data file is named after a hash
  of its index key and written before the index names it, so an index entry always
  points to code compiled for that key; a lost index update only costs a compile.
  This naming serves flexarm's cache only (other functions keep numba's own
  naming); numba reads whatever name an index gives, so the files stay compatible
  with plain numba both ways.
* **Pruned.** Loading an entry refreshes its files' modification time; once a day
  the entries (of every version) not used for :data:`PRUNE_AFTER_DAYS` are deleted
  (:func:`prune_cache`), so the entries left behind by edits or old versions go.
* **A cache load without numba's registries.** numba refreshes its typing and
  lowering registries (imports and installs every implementation it has: 0.3 s)
  before it loads a cached function, though machine code from the cache needs none
  of them, only numba's runtime (NRT) for its arrays. A load here initialises the
  runtime only; a compile, which needs the registries, refreshes them itself
  (numba's compiler does), so a cache miss compiles as before.
* **A cache load without parsing the linkable copy.** numba stores with each
  cached function its machine code and, for linking it into later compiles, its
  LLVM bitcode (with a copy of every kernel it calls), and parses that bitcode at
  every load: about half the load. Loaded from flexarm's cache, the bitcode is
  parsed only if something needs it: a compile that links the function, or a symbol
  lookup the function's own entry points (registered at the load) do not answer.
* **A cache load without numba's other start-up work** (each measured on a warm
  ``flexarm simulate``, which loads two or three kernels): numba scans every
  installed package's entry points for its extensions (``importlib.metadata``,
  60-110 ms) before any compile *or load*; a flexarm kernel with a disk cache
  waits for a cache miss to do it, as the compile that follows needs it. numba
  compiles its runtime's own LLVM library (50-100 ms) at the first load; here the
  load registers the runtime's C functions only, and the library compiles when a
  compile links it (``rtsys.library``). Rebuilding a cached function's
  environments imports the modules of numba's own functions it contains
  (``numba.np.arrayobj``, ``numba.np.npyimpl``: 80-150 ms); nopython code never
  reads an environment's globals (only object mode does), so those of numba's
  modules not yet imported get the module's name alone. numba's type of an array
  argument asks ``np.ma`` (importing ``numpy.ma``, 20-60 ms) whether it is a masked
  array; a plain ``ndarray`` is typed without asking. numba resolves a cached
  function's source path and writes a temporary file into its cache directory
  (a writability check) for every function it builds (~1.5 ms each, some 50 per
  command); here once per source file and per directory.
* **No SciPy for cached code.** numba's first compile or cache load imports its
  ``np.linalg`` support, which imports ``scipy.linalg`` (0.3–1.3 s) only to check
  that BLAS is there. flexarm's kernels call no BLAS; the check is made without the
  import (SciPy installed is all it asks), and the first real BLAS use imports SciPy
  and checks its integer width as numba does.

This module is apart from :mod:`flexarm._jit` because the cache keys of the
kernels hash that module's source (how a kernel is built); how the cache is kept
does not change the machine code.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import importlib.util
import os
import sys
import time
import types
import weakref
from pathlib import Path
from typing import Any

__all__ = [
    "PRUNE_AFTER_DAYS",
    "cache_dir",
    "cache_root",
    "install_cache",
    "prune_cache",
]

#: Cache entries not loaded for this many days are deleted (:func:`prune_cache`).
PRUNE_AFTER_DAYS = 30.0
_PACKAGE = Path(__file__).resolve().parent
_PRUNE_MARK = ".last-pruned"
#: The files of flexarm._aot: built extension modules, build requests and notes of
#: failed builds.
_AOT_FILES = (".so", ".pyd", ".pkl", ".failed")


def cache_root(environ: dict[str, str] | None = None) -> Path | None:
    """The root of flexarm's compiled-kernel cache, or None for numba's own choice.

    Parameters
    ----------
    environ : mapping, optional
        The environment (default ``os.environ``): ``FLEXARM_CACHE_DIR`` (a path; ""
        for numba's choice), ``NUMBA_CACHE_DIR`` (honoured when set alone),
        ``XDG_CACHE_HOME``, ``LOCALAPPDATA``.

    Returns
    -------
    pathlib.Path or None
    """
    env = os.environ if environ is None else environ
    if "FLEXARM_CACHE_DIR" in env:
        own = env["FLEXARM_CACHE_DIR"]
        return Path(own).expanduser() if own else None
    if env.get("NUMBA_CACHE_DIR"):
        return None
    if sys.platform == "win32" and env.get("LOCALAPPDATA"):
        return Path(env["LOCALAPPDATA"]) / "flexarm" / "Cache"
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / "flexarm"
    base = env.get("XDG_CACHE_HOME") or ""
    return (Path(base) if os.path.isabs(base) else Path.home() / ".cache") / "flexarm"


def cache_dir(root: Path, numba_version: str) -> Path:
    """The cache directory of this flexarm, numba and Python version under ``root``."""
    from flexarm._version import __version__

    py = f"{sys.version_info[0]}{sys.version_info[1]}"
    return root / f"{__version__}-numba{numba_version}-py{py}"


def prune_cache(
    root: Path, *, max_age_days: float = PRUNE_AFTER_DAYS, now: float | None = None
) -> list[Path]:
    """Delete the cache files under ``root`` not used for ``max_age_days``.

    Only numba's files (``.nbi``, ``.nbc``) and the ahead-of-time modules of
    :mod:`flexarm._aot` (:data:`_AOT_FILES`) in the version directories of
    :func:`cache_dir` are considered. A file's modification time is its last use (a
    load refreshes it); directories left empty are removed. Errors (a file another
    process removes) are ignored.

    Parameters
    ----------
    root : pathlib.Path
        :func:`cache_root`.
    max_age_days : float
        Age [days] beyond which an unused entry goes.
    now : float, optional
        The current time [s since the epoch] (default ``time.time()``).

    Returns
    -------
    list of pathlib.Path
        The files deleted.
    """
    limit = (time.time() if now is None else now) - max_age_days * 86400.0
    removed: list[Path] = []
    try:  # only the version directories (cache_dir): never another tool's files
        versions = [d for d in root.iterdir() if d.is_dir() and "-numba" in d.name]
    except OSError:
        return removed
    for version in versions:
        for dirpath, _dirs, filenames in os.walk(version, topdown=False):
            for name in filenames:
                if not name.endswith((".nbi", ".nbc", *_AOT_FILES)):
                    continue
                path = Path(dirpath) / name
                with contextlib.suppress(OSError):
                    if path.stat().st_mtime < limit:
                        path.unlink()
                        removed.append(path)
            with contextlib.suppress(OSError):
                os.rmdir(dirpath)  # only if empty
    return removed


def _prune_daily(root: Path) -> None:
    """:func:`prune_cache` at most once a day (a marker file's time)."""
    mark = root / _PRUNE_MARK
    with contextlib.suppress(OSError):
        if time.time() - mark.stat().st_mtime < 86400.0:
            return
    with contextlib.suppress(OSError):
        root.mkdir(parents=True, exist_ok=True)
        mark.touch()
        prune_cache(root)


def _configure_numba() -> None:
    """Point numba's cache of flexarm's functions at :func:`cache_dir`, name data
    files after their keys, skip the SciPy import of the BLAS check (module
    docstring). Idempotent; a numba without these internals, or a home directory
    that cannot be found, leaves numba as it is (never a failed numba import)."""
    import numba

    if getattr(numba, "_flexarm_configured", False):
        return
    numba._flexarm_configured = True  # type: ignore[attr-defined]
    try:
        from numba.core import caching
        from numba.core.cpu import CPUContext

        root = cache_root()
    except (ImportError, RuntimeError, KeyError):  # pragma: no cover
        return  # another numba; Path.home() unknown
    if root is not None:
        _install_locator(caching, cache_dir(root, numba.__version__))
        _prune_daily(root)
    _install_index(caching, root)
    _install_lean_load(caching)
    _install_lean_env()
    _install_typeof_array()
    _install_lazy_bitcode()
    _install_blas_check(CPUContext)


def _install_locator(caching: Any, directory: Path) -> None:
    """numba's cache of functions defined in flexarm's source files in ``directory``."""
    base = getattr(caching, "_SourceFileBackedLocatorMixin", None)
    abstract = getattr(caching, "_CacheLocator", None)
    impl = getattr(caching, "CacheImpl", None)
    if base is None or abstract is None or impl is None:  # pragma: no cover
        return

    class FlexarmCacheLocator(base, abstract):  # type: ignore[misc, valid-type]
        """flexarm's functions: the content-stamped entries in the user cache."""

        def __init__(self, py_func: Any, py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(_entry_dir(py_file))

        def get_cache_path(self) -> str:
            return self._cache_path

        def ensure_cache_path(self) -> None:
            # numba's check (the directory made, a temporary file written) once per
            # directory, not once per function: a command builds some 50 functions
            if self._cache_path not in _WRITABLE:
                super().ensure_cache_path()
                _WRITABLE.add(self._cache_path)

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            if _entry_dir(py_file) is None:
                return None  # not flexarm's: numba's own locators
            return super().from_function(py_func, py_file)

    @functools.cache
    def _entry_dir(py_file: str) -> Path | None:
        """The cache directory of the functions of ``py_file``, None if not
        flexarm's (once per file: resolving a path costs a system call a part)."""
        try:
            path = Path(py_file).resolve()
            sub = path.parent.relative_to(_PACKAGE)
        except (ValueError, OSError):
            return None
        # one directory per content of the source file: checkouts with other
        # contents of a file keep their own entries (no index overwritten back
        # and forth), checkouts with the same content share them
        return directory.joinpath(*sub.parts, f"{path.stem}-{_content_hash(str(path))}")

    impl._locator_classes.insert(0, FlexarmCacheLocator)


#: The cache directories checked writable in this process.
_WRITABLE: set[str] = set()


@functools.cache
def _content_hash(path: str) -> str:
    """A short hash of the content of the source file ``path``."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]


def _install_index(caching: Any, root: Path | None) -> None:
    """Data files named after their index keys; those under ``root`` touched on use."""
    parent = getattr(caching, "IndexDataCacheFile", None)
    if parent is None or getattr(parent, "_flexarm", False):  # pragma: no cover
        return
    home = None if root is None else str(root.resolve())

    class FlexarmIndexDataCacheFile(parent):  # type: ignore[misc, valid-type]
        """numba's index and data files, a data file named after its key.

        Compatible both ways with numba's own: the index maps a key to its data
        file's name, whatever the name.
        """

        _flexarm = True

        def __init__(self, cache_path: str, filename_base: str, source_stamp: Any):
            super().__init__(cache_path, filename_base, source_stamp)
            self._base = filename_base
            self._ours = home is not None and os.path.abspath(cache_path).startswith(
                home
            )

        def save(self, key: Any, data: Any) -> None:
            import hashlib

            text = repr(key)
            if not self._ours or " at 0x" in text:
                # not flexarm's cache (the user's functions: numba's own naming),
                # or a key that is not the same in the next process
                return super().save(key, data)
            digest = hashlib.sha256(text.encode()).hexdigest()[:16]
            name = f"{self._base}.{digest}.nbc"
            self._save_data(name, data)  # before an index names it
            overloads = self._load_index()
            if overloads.get(key) != name:
                overloads[key] = name
                self._save_index(overloads)

        def _load_data(self, name: str) -> Any:
            tup = super()._load_data(name)
            if self._ours:  # the last use, for prune_cache
                with contextlib.suppress(OSError):
                    os.utime(self._data_path(name))
                    os.utime(self._index_path)
            return tup

    caching.IndexDataCacheFile = FlexarmIndexDataCacheFile


def _install_lean_load(caching: Any) -> None:
    """A cache load that initialises numba's runtime only (module docstring)."""
    cache: Any = getattr(caching, "Cache", None)
    original = getattr(cache, "load_overload", None)
    if original is None or getattr(original, "_flexarm", False):  # pragma: no cover
        return
    try:
        from numba.core import entrypoints
        from numba.core.dispatcher import Dispatcher
        from numba.core.runtime import rtsys
    except ImportError:  # pragma: no cover - another numba
        return
    init_hook: Any = getattr(Dispatcher, "_compilation_chain_init_hook", None)
    init_all: Any = getattr(entrypoints, "init_all", None)

    lean_runtime = _install_lazy_runtime(rtsys)

    def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        # what the machine code calls into
        (lean_runtime or rtsys.initialize)(target_context)
        token = _LAZY.set(bool(getattr(self._cache_file, "_ours", False)))
        try:
            with self._guard_against_spurious_io_errors():
                loaded = self._load_overload(sig, target_context)
        finally:
            _LAZY.reset(token)
        if loaded is None and init_all is not None:
            init_all()  # a compile follows: numba's extensions first, as numba does
        return loaded

    load_overload._flexarm = True  # type: ignore[attr-defined]
    cache.load_overload = load_overload
    if init_hook is None or init_all is None:  # pragma: no cover - another numba
        return

    def _compilation_chain_init_hook(self: Any) -> None:
        # a kernel of flexarm's cache (its arguments: arrays, numbers, tuples) waits
        # for a cache miss (load_overload); any other function as numba does (an
        # extension may type its arguments)
        cache_file = getattr(getattr(self, "_cache", None), "_cache_file", None)
        if not getattr(cache_file, "_ours", False):
            init_hook(self)

    Dispatcher._compilation_chain_init_hook = _compilation_chain_init_hook  # type: ignore[attr-defined]


def _install_lean_env() -> None:
    """Environments of numba's own functions rebuilt without importing their modules
    (module docstring)."""
    try:
        from numba.core import environment
    except ImportError:  # pragma: no cover - another numba
        return
    original: Any = getattr(environment, "_rebuild_env", None)
    env_cls: Any = getattr(environment, "Environment", None)
    if original is None or env_cls is None or getattr(original, "_flexarm", False):
        return  # pragma: no cover

    def _rebuild_env(modname: str, consts: Any, env_name: str) -> Any:
        if (
            _LAZY.get()
            and not consts
            and modname.startswith("numba.")
            and modname not in sys.modules
            and environment.lookup_environment(env_name) is None
        ):
            # nopython code never reads its environment's globals (only object
            # mode does, numba/core/pylowering.py): the module's name stands in
            env = env_cls({"__name__": modname})
            env.env_name = env_name
            env_cls._memo[env_name] = env
            return env
        return original(modname, consts, env_name)

    _rebuild_env._flexarm = True  # type: ignore[attr-defined]
    # pickled by name, as numba's own (an Environment's __reduce__ names it): a
    # saved entry loads in any process, with or without flexarm
    _rebuild_env.__module__ = environment.__name__
    _rebuild_env.__qualname__ = original.__qualname__
    environment._rebuild_env = _rebuild_env


def _install_typeof_array() -> None:
    """numba's type of a NumPy array without importing ``numpy.ma`` (module
    docstring)."""
    import numpy as np

    try:
        from numba.core.typing import typeof as nb_typeof
        from numba.np import numpy_support
    except ImportError:  # pragma: no cover - another numba
        return
    registry: Any = getattr(nb_typeof, "typeof_impl", None)
    if registry is None:  # pragma: no cover
        return
    original = registry.dispatch(np.ndarray)
    if getattr(original, "_flexarm", False):  # pragma: no cover
        return

    def _typeof_ndarray(val: Any, c: Any) -> Any:
        if type(val) is not np.ndarray:  # a subclass: maybe numpy.ma's
            return original(val, c)
        # a plain ndarray is no MaskedArray: numba's own steps after that check
        try:
            dtype = numpy_support.from_dtype(val.dtype)
        except nb_typeof.errors.NumbaNotImplementedError:  # numba's own message
            return original(val, c)
        layout = numpy_support.map_layout(val)
        return nb_typeof.types.Array(
            dtype, val.ndim, layout, readonly=not val.flags.writeable
        )

    _typeof_ndarray._flexarm = True  # type: ignore[attr-defined]
    registry.register(np.ndarray)(_typeof_ndarray)


def _install_lazy_runtime(rtsys: Any) -> Any:
    """An initialisation of numba's runtime for a cache load: the C helpers' symbols
    now, the runtime's own compiled library (numba compiles it at every start) only
    when a compile links it or a symbol lookup needs it (module docstring).

    Returns the initialiser ``init(target_context)``, or None for another numba.
    """
    try:
        from llvmlite import binding as ll
        from numba.core import config
        from numba.core.compiler_lock import global_compiler_lock
        from numba.core.runtime import _nrt_python, nrtdynmod  # type: ignore[attr-defined]
    except ImportError:  # pragma: no cover - another numba
        return None
    runtime_cls = type(rtsys)
    library: Any = getattr(runtime_cls, "library", None)
    compile_nrt: Any = getattr(nrtdynmod, "compile_nrt_functions", None)
    helpers = getattr(_nrt_python, "c_helpers", None)
    if not isinstance(library, property) or compile_nrt is None or helpers is None:
        return None  # pragma: no cover
    getter: Any = library.fget
    if getattr(getter, "_flexarm", False):  # pragma: no cover - installed
        return getattr(runtime_cls, "_flexarm_init", None)

    def lazy_library(self: Any) -> Any:
        context = self.__dict__.pop("_flexarm_context", None)
        if context is not None:  # initialised for a load: compile it now
            with global_compiler_lock:
                self._library = compile_nrt(context)
        return getter(self)

    def init(target_context: Any) -> None:
        if rtsys._init:
            return
        with global_compiler_lock:  # numba's initialize() without the compile
            if getattr(config, "NRT_STATS", False):
                _nrt_python.memsys_enable_stats()
            for py_name, address in helpers.items():
                ll.add_symbol(py_name if py_name.startswith("_") else "NRT_" + py_name,
                              address)  # fmt: skip
            rtsys._flexarm_context = target_context
            rtsys._init = True

    lazy_library._flexarm = True  # type: ignore[attr-defined]
    runtime_cls.library = property(lazy_library, doc=library.__doc__)
    runtime_cls._flexarm_init = staticmethod(init)
    return init


#: True while a function of flexarm's cache loads (its bitcode may wait).
_LAZY: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "flexarm_lazy_bitcode", default=False
)
#: The entry points of the function being rebuilt from the cache.
_ENTRY_POINTS: contextvars.ContextVar[tuple[str, ...]] = contextvars.ContextVar(
    "flexarm_entry_points", default=()
)
#: Libraries loaded without parsing their bitcode yet (weak references).
_PENDING: list[Any] = []


def _parse_bitcode(library: Any) -> None:
    """Parse a lazily loaded library's bitcode and register its symbols (what
    numba's load does at once)."""
    import llvmlite.binding as ll

    bitcode = library.__dict__.pop("_flexarm_bitcode", None)
    if bitcode is not None:
        library._shared_module = ll.parse_bitcode(bitcode)
        library._codegen._engine._load_defined_symbols(library._shared_module)


def _parse_pending() -> None:
    """:func:`_parse_bitcode` of every library still waiting."""
    while _PENDING:
        library = _PENDING.pop()()
        if library is not None:
            _parse_bitcode(library)


def _install_lazy_bitcode() -> None:
    """Loads from flexarm's cache parse their bitcode on demand (module docstring)."""
    try:
        from numba.core import codegen, compiler
    except ImportError:  # pragma: no cover - another numba
        return
    library_cls: Any = getattr(codegen, "CPUCodeLibrary", None)
    engine_cls: Any = getattr(codegen, "JitEngine", None)
    result_cls: Any = getattr(compiler, "CompileResult", None)
    needed = (
        (library_cls, "_unserialize"),
        (library_cls, "_get_module_for_linking"),
        (engine_cls, "is_symbol_defined"),
        (result_cls, "_rebuild"),
    )
    if any(not hasattr(cls, name) for cls, name in needed):  # pragma: no cover
        return
    if getattr(library_cls._unserialize, "_flexarm", False):  # pragma: no cover
        return
    unserialize = library_cls._unserialize.__func__
    rebuild = result_cls._rebuild.__func__
    linking = library_cls._get_module_for_linking
    defined = engine_cls.is_symbol_defined

    def _rebuild(
        cls: Any, target_context: Any, libdata: Any, fndesc: Any, *rest: Any
    ) -> Any:
        names: tuple[str, ...] = ()
        if _LAZY.get():
            names = tuple(
                n
                for n in (
                    getattr(fndesc, "llvm_func_name", None),
                    getattr(fndesc, "llvm_cpython_wrapper_name", None),
                )
                if n
            )
        token = _ENTRY_POINTS.set(names)
        try:
            return rebuild(cls, target_context, libdata, fndesc, *rest)
        finally:
            _ENTRY_POINTS.reset(token)

    def _unserialize(cls: Any, codegen: Any, state: Any) -> Any:
        name, kind, data = state
        names = _ENTRY_POINTS.get()
        if kind != "object" or not names:
            return unserialize(cls, codegen, state)
        object_code, shared_bitcode = data
        self = codegen.create_library(name)
        self.enable_object_caching()
        self._set_compiled_object(object_code)
        self._flexarm_bitcode = shared_bitcode
        self._finalize_final_module()
        # what the rebuild asks for at once; any other symbol parses the bitcode
        codegen._engine._defined_symbols.update(names)
        _PENDING.append(weakref.ref(self))
        return self

    def _get_module_for_linking(self: Any) -> Any:
        _parse_bitcode(self)
        return linking(self)

    def is_symbol_defined(self: Any, name: str) -> bool:
        if defined(self, name):
            return True
        if not _PENDING:
            return False
        _parse_pending()
        return bool(defined(self, name))

    _unserialize._flexarm = True  # type: ignore[attr-defined]
    result_cls._rebuild = classmethod(_rebuild)
    library_cls._unserialize = classmethod(_unserialize)
    library_cls._get_module_for_linking = _get_module_for_linking
    engine_cls.is_symbol_defined = is_symbol_defined


def _install_blas_check(cpu_context: type) -> None:
    """numba's BLAS check at its first compile or load without importing SciPy."""
    original = cpu_context.load_additional_registries  # type: ignore[attr-defined]
    if getattr(original, "_flexarm", False):  # pragma: no cover
        return

    def load_additional_registries(self: Any) -> Any:
        if "numba.np.arraymath" not in sys.modules:
            from numba.np import linalg

            real = linalg.ensure_blas

            def scipy_present() -> None:
                if importlib.util.find_spec("scipy") is None:
                    raise ImportError("scipy 0.16+ is required for linear algebra")

            linalg.ensure_blas = scipy_present
            try:
                from numba.np import arraymath
            finally:
                linalg.ensure_blas = real
            if getattr(arraymath, "ensure_blas", None) is scipy_present:
                arraymath.ensure_blas = real
        return original(self)

    load_additional_registries._flexarm = True  # type: ignore[attr-defined]
    cpu_context.load_additional_registries = load_additional_registries  # type: ignore[attr-defined]


class _AfterNumba:
    """numba's loader, then :func:`_configure_numba` (an import loader by its
    methods: ``importlib.abc``'s import would cost every command ~1 ms)."""

    def __init__(self, loader: Any) -> None:
        self._loader = loader

    def create_module(self, spec: Any) -> Any:
        return self._loader.create_module(spec)

    def exec_module(self, module: types.ModuleType) -> None:
        self._loader.exec_module(module)
        _configure_numba()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._loader, name)


class _NumbaFinder:
    """Finds numba as the other finders do, with :class:`_AfterNumba` as loader (a
    meta path finder by its ``find_spec``)."""

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname != "numba":
            return None
        with contextlib.suppress(ValueError):
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec("numba")
        if spec is not None and spec.loader is not None:
            spec.loader = _AfterNumba(spec.loader)  # type: ignore[assignment]
        return spec


def install_cache() -> None:
    """Configure numba for flexarm's cache (module docstring) when it is imported.

    numba's cache locator is chosen when a function is decorated, so this runs
    before any of flexarm's modules imports numba: now if numba is loaded, else
    right after its import (a one-shot import hook; numba is not imported here).
    """
    if "numba" in sys.modules:
        _configure_numba()
    elif not any(isinstance(f, _NumbaFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _NumbaFinder())
