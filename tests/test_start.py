"""Start-up (issue 11, goal 5): lazy command paths and the compiled-kernel cache.

References: the cache directory rules are the XDG Base Directory specification
(``$XDG_CACHE_HOME``, absolute paths only, default ``~/.cache``); the concurrency
fault is numba's own ``IndexDataCacheFile`` (numba/core/caching.py) run through the
interleaving two processes produce, against which the key-named data files are
checked; what a command imports is read from ``sys.modules`` of a fresh interpreter.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import flexarm
from flexarm import _kernel_cache as _jit
from flexarm.io.preset_arms import preset_path

ARM = str(preset_path("tekweme_two_link"))
HEAVY = ("numba", "scipy", "scipy.linalg", "scipy.integrate", "scipy.optimize")


def _imports(code: str, env: dict[str, str] | None = None) -> dict[str, object]:
    """Run ``code`` in a new interpreter; which modules it left imported."""
    probe = (
        f"{code}\nimport json, sys\n"
        f"print(json.dumps({{m: m in sys.modules for m in {HEAVY + CLI!r}}}))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, **(env or {})},
    )
    return json.loads(run.stdout.strip().splitlines()[-1])


CLI = tuple(f"flexarm.cli._{name}" for name in ("modes", "simulate", "reproduce"))


def _twice(code: str, cache: Path) -> list[list[str]]:
    """The words ``code`` prints in two new interpreters in turn, compiled kernels
    enabled and cached in ``cache`` (the first compiles, the second loads)."""
    env = {**os.environ, "FLEXARM_CACHE_DIR": str(cache), "FLEXARM_JIT": "1"}
    env.pop("NUMBA_CACHE_DIR", None)
    return [
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True,
            env=env,
        ).stdout.split()
        for _ in range(2)
    ]  # fmt: skip


def test_cache_root_follows_the_environment(tmp_path: Path) -> None:
    home = Path.home()
    assert _jit.cache_root({"FLEXARM_CACHE_DIR": str(tmp_path)}) == tmp_path
    # FLEXARM_CACHE_DIR wins over NUMBA_CACHE_DIR; empty: numba's own choice
    both = {"FLEXARM_CACHE_DIR": str(tmp_path), "NUMBA_CACHE_DIR": "/x"}
    assert _jit.cache_root(both) == tmp_path
    assert _jit.cache_root({"FLEXARM_CACHE_DIR": ""}) is None
    assert _jit.cache_root({"NUMBA_CACHE_DIR": str(tmp_path)}) is None
    if sys.platform.startswith("linux"):
        xdg = {"XDG_CACHE_HOME": str(tmp_path)}
        assert _jit.cache_root(xdg) == tmp_path / "flexarm"
        # XDG: a relative XDG_CACHE_HOME is invalid and ignored
        assert _jit.cache_root({"XDG_CACHE_HOME": "rel"}) == home / ".cache/flexarm"
        assert _jit.cache_root({}) == home / ".cache" / "flexarm"


def test_cache_dir_is_keyed_on_the_versions(tmp_path: Path) -> None:
    py = f"{sys.version_info[0]}{sys.version_info[1]}"
    got = _jit.cache_dir(tmp_path, "0.68.1")
    assert got == tmp_path / f"{flexarm.__version__}-numba0.68.1-py{py}"
    assert _jit.cache_dir(tmp_path, "0.69.0") != got


def test_prune_cache_removes_only_unused_entries(tmp_path: Path) -> None:
    now = time.time()
    day = 86400.0
    old_dir = tmp_path / "0.0.1-numba0.60.0-py311" / "modal"
    new_dir = tmp_path / "0.1.0-numba0.68.1-py311" / "modal"
    old_dir.mkdir(parents=True)
    new_dir.mkdir(parents=True)
    files = {
        old_dir / "roots._solve-139.py311.nbi": now - 40 * day,
        old_dir / "roots._solve-139.py311.1.nbc": now - 40 * day,
        new_dir / "roots._solve-139.py311.nbi": now - 1 * day,
        new_dir / "roots._solve-139.py311.ab12.nbc": now - 29 * day,
        new_dir / "stale.f-1.py311.cd34.nbc": now - 31 * day,
        new_dir / "notes.txt": now - 400 * day,  # not a cache file: kept
    }
    other = tmp_path / "other-tool" / "f.nbc"  # not a version directory: kept
    other.parent.mkdir()
    files_kept = {other: now - 400 * day}
    for path, mtime in {**files, **files_kept}.items():
        path.write_bytes(b"x")
        os.utime(path, (mtime, mtime))
    removed = _jit.prune_cache(tmp_path, max_age_days=30.0, now=now)
    unused = [p for p, t in files.items() if p.suffix != ".txt" and t < now - 30 * day]
    assert sorted(removed) == sorted(unused)
    assert other.exists()
    assert not old_dir.exists()  # emptied: gone
    assert not old_dir.parent.exists()
    assert {p.name for p in new_dir.iterdir()} == {
        "roots._solve-139.py311.nbi",
        "roots._solve-139.py311.ab12.nbc",
        "notes.txt",
    }


def _racing_saves(cls: type, path: Path, in_flexarm_cache: bool = False) -> object:
    """Two processes save overloads A and B of one function at the same time.

    Both read the (empty) index before either writes it; their index writes land in
    the order A, B and their data files after them, B's then A's (numba's save()
    writes the index, then the data). Returns what a third process loads for B.
    ``in_flexarm_cache``: the files are in flexarm's cache directory (tests must not
    write into the user's real one, so the instances are told so).
    """
    procs = {key: cls(str(path), "f-1.py311", "stamp") for key in "AB"}
    pending: list[tuple[str, str, object]] = []
    for key, proc in procs.items():
        if in_flexarm_cache:
            proc._ours = True
        proc._load_index = dict  # the view from before the other's index
        proc._save_data = lambda name, data, k=key: pending.append((k, name, data))
        proc.save((key,), f"code for {key}")
    for key, name, data in sorted(pending, key=lambda p: p[0] != "B"):
        cls._save_data(procs[key], name, data)
    return cls(str(path), "f-1.py311", "stamp").load(("B",))


def test_concurrent_overloads_never_load_each_others_code(tmp_path: Path) -> None:
    """The ``descr is NULL`` fault: machine code of one signature under another's."""
    import numba  # noqa: F401  (configures the cache, flexarm._kernel_cache)
    from numba.core import caching

    ours = caching.IndexDataCacheFile
    assert getattr(ours, "_flexarm", False)
    original = next(c for c in ours.__mro__ if c.__module__ == caching.__name__)
    (tmp_path / "numba").mkdir()
    (tmp_path / "flexarm").mkdir()
    # numba's numbered data files: B's index entry names A's machine code
    assert _racing_saves(original, tmp_path / "numba") == "code for A"
    # in flexarm's cache, named after the key: B's entry names B's code
    assert _racing_saves(ours, tmp_path / "flexarm", True) == "code for B"
    # any other function's cache keeps numba's own naming (the user's untouched)
    (tmp_path / "other").mkdir()
    assert _racing_saves(ours, tmp_path / "other") == "code for A"


def test_flexarm_kernels_are_cached_in_the_cache_dir_and_reloaded(
    tmp_path: Path,
) -> None:
    code = (
        "import numpy as np\n"
        "from flexarm.modal.count import _negative_pivots as k\n"
        "d = np.array([[2.0, 0, 0], [0, -1.0, 0], [0, 0, 3.0]])\n"
        "n = k(d, 3, -1)\n"
        "s = k.compiled.stats\n"
        "print(n, len(s.cache_hits), len(s.cache_misses))\n"
    )
    in_tree = Path(flexarm.__file__).parent / "modal" / "__pycache__"

    def tree() -> dict[str, float]:  # numba's files beside the source, if any
        found = in_tree.glob("count._negative_pivots*") if in_tree.is_dir() else ()
        return {p.name: p.stat().st_mtime for p in found}

    before = tree()
    runs = _twice(code, tmp_path)
    # one negative eigenvalue of diag(2, -1, 3); compiled, then loaded from the cache
    assert runs[0] == ["1", "0", "1"]
    assert runs[1] == ["1", "1", "0"]
    key = _jit.cache_dir(tmp_path, __import__("numba").__version__)
    names = [p.name for p in (key / "modal").rglob("*") if p.is_file()]
    # in a directory named after the source file's content
    (home,) = {p.parent for p in (key / "modal").rglob("count._negative_pivots*")}
    assert home.name.startswith("count-")
    assert any(n.startswith("count._negative_pivots") and n.endswith(".nbi")
               for n in names)  # fmt: skip
    assert tree() == before  # nothing written beside the source


def test_numba_compiles_and_loads_without_scipy_linalg(tmp_path: Path) -> None:
    code = (
        "import numpy as np, flexarm, numba\n"
        "from flexarm.modal.count import _negative_pivots as k\n"
        "assert k(np.eye(3), 3, 1) == 0\n"
    )
    got = _imports(code, {"FLEXARM_CACHE_DIR": str(tmp_path)})
    assert got["numba"] is True
    assert got["scipy.linalg"] is False
    # BLAS is still there for code that uses it (numba's check imports SciPy then)
    dot = (
        "import numpy as np, flexarm, numba\n"
        "f = numba.njit(lambda a, b: np.dot(a, b))\n"
        "assert f(np.arange(3.0), np.arange(3.0)) == 5.0\n"
    )
    assert _imports(dot, {"FLEXARM_CACHE_DIR": str(tmp_path)})["scipy.linalg"]


def test_a_command_imports_only_its_subcommand() -> None:
    code = (
        "import io, contextlib\n"
        "from flexarm.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main(['modes', {ARM!r}]) == 0\n"
    )
    got = _imports(code)
    assert got["flexarm.cli._modes"] is True
    assert got["flexarm.cli._simulate"] is False
    assert got["flexarm.cli._reproduce"] is False
    assert not any(got[m] for m in HEAVY)


@pytest.mark.slow
def test_flexarm_simulate_imports_no_scipy_submodule(tmp_path: Path) -> None:
    out = tmp_path / "run.csv"
    code = (
        "import io, contextlib\n"
        "from flexarm.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    assert main(['simulate', {ARM!r}, '--duration', '1', '--sample-rate',"
        f" '10', '--out', {str(out)!r}]) == 0\n"
    )
    got = _imports(code)
    assert got["numba"] is True
    assert not any(
        got[m] for m in ("scipy.linalg", "scipy.integrate", "scipy.optimize")
    )


def test_a_cached_kernel_links_into_a_later_compile(tmp_path: Path) -> None:
    """A kernel loaded from flexarm's cache (without numba's registries and
    without parsing its linkable bitcode, flexarm._kernel_cache) still links into a
    function compiled afterwards, and is counted as a cache hit.

    Reference: Sylvester's law of inertia, the negative eigenvalues of a diagonal
    matrix are its negative entries.
    """
    code = (
        "import numpy as np, numba\n"
        "from flexarm.modal.count import _negative_pivots as k\n"
        "d = np.diag([2.0, -1.0, -3.0])\n"
        "n = k(d, 3, 0)\n"
        "g = k.compiled\n"
        "f = numba.njit(lambda a: g(a, 3, 0) + 10)\n"  # links g's library
        "s = g.stats\n"
        "m = f(np.diag([-2.0, -1.0, 3.0]))\n"
        "print(n, m, len(s.cache_hits), len(s.cache_misses))\n"
    )
    runs = _twice(code, tmp_path)
    # k's overloads (called from Python, and from f with constant arguments) are
    # compiled, then loaded and linked into f's new compile
    assert runs[0] == ["2", "12", "0", "2"]
    assert runs[1] == ["2", "12", "2", "0"]


def test_choose_method_mass_matrix_is_the_models() -> None:
    """The mass matrix ``choose_method`` polarises from the kinetic energy equals
    the model's own mass-matrix kernel (``ArmModel.mass_matrix``) to rounding."""
    import numpy as np

    from flexarm.simulation.method import _mass_matrix

    model = flexarm.assemble_model(flexarm.load_arm(ARM))
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = 0.3 * rng.standard_normal(model.n_q)
        want = model.mass_matrix(q)
        got = _mass_matrix(model, q)
        assert np.allclose(got, want, rtol=0.0, atol=1e-14 * np.abs(want).max())
        assert np.array_equal(got, got.T)


def test_a_cache_load_skips_numbas_other_start_up_and_a_compile_still_works(
    tmp_path: Path,
) -> None:
    """A load from flexarm's cache imports neither ``numpy.ma`` nor the modules of
    numba's own functions in the library, scans no entry points and compiles no
    runtime library (flexarm._kernel_cache); a compile afterwards (a user's function
    allocating an array, which links the runtime) and numba's refusal of a masked
    array work as in plain numba.

    References: Sylvester's law of inertia (the negative eigenvalues of a diagonal
    matrix are its negative entries); ``zeros(3) + (0 + 1 + 2)`` is ``[3, 3, 3]``.
    """
    code = (
        "import sys, numpy as np, numba\n"
        "from numba.core import entrypoints\n"
        "from numba.core.runtime import rtsys\n"
        "from flexarm.modal.count import _negative_pivots as k\n"
        "n = k(np.diag([2.0, -1.0, -3.0]), 3, 0)\n"
        "lean = [m in sys.modules for m in ('numpy.ma', 'numba.np.arrayobj')]\n"
        "lean += [entrypoints._already_initialized,\n"
        "         rtsys.__dict__.get('_library') is not None]\n"
        "f = numba.njit(lambda a: np.zeros(3) + a.sum())\n"
        "z = f(np.arange(3.0)).tolist()\n"
        "try:\n"
        "    numba.typeof(np.ma.masked_array([1.0]))\n"
        "    masked = 'typed'\n"
        "except numba.core.errors.NumbaTypeError:\n"
        "    masked = 'refused'\n"
        "print(n, len(k.compiled.stats.cache_hits), *lean, *z, masked,\n"
        "      entrypoints._already_initialized)\n"
    )
    runs = _twice(code, tmp_path)
    assert runs[0][:2] == ["2", "0"]  # compiled
    # loaded: none of numba's other start-up work; the compile after it works
    assert runs[1] == ["2", "1", "False", "False", "False", "False",
                       "3.0", "3.0", "3.0", "refused", "True"]  # fmt: skip
