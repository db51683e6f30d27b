"""Kernels built ahead of time (flexarm._aot, issue 11 goal 5).

A warm command loads an extension module that ``numba.pycc`` built from the very
function the JIT compiled, and imports no numba; its results are the JIT's bit for
bit. What is checked against what: the argument-type keys against numba's own
``typeof``; a built module's results against the JIT dispatcher's in the same
process, and simulations against the JIT's run in another process; what a process
imported from its ``sys.modules``. Building needs a C compiler and ``numba.pycc``:
those tests are skipped without them, and the fallbacks (no compiler, no pycc, a
corrupt or stale module) are tested by emulating the missing piece.
"""

from __future__ import annotations

import collections
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flexarm import _aot, _kernel_cache

SRC = Path(_aot.__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
RECIPE = ("support.aot_entries", "weighted_sum")


def _can_build() -> bool:
    return _aot._compiler() and importlib.util.find_spec("numba.pycc") is not None


needs_build = pytest.mark.skipif(not _can_build(), reason="no C compiler or pycc")


@pytest.fixture
def aot_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """ahead-of-time modules on, in an empty cache; no background build."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("FLEXARM_CACHE_DIR", str(cache))
    monkeypatch.setenv("FLEXARM_AOT", "1")
    monkeypatch.setattr(_aot, "_SPAWNED", [True])  # as if started: none at exit
    return cache


def _env(cache: Path) -> dict[str, str]:
    env = {**os.environ, "FLEXARM_CACHE_DIR": str(cache), "FLEXARM_AOT": "1"}
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), str(TESTS)])
    env.pop("NUMBA_CACHE_DIR", None)
    return env


def _args() -> tuple[np.ndarray, np.ndarray, float]:
    return np.linspace(0.1, 1.7, 9), np.cos(np.arange(9.0)), 1.0 / 3.0


Pair = collections.namedtuple("Pair", "a b")


def test_type_keys_tell_apart_what_numba_types_apart() -> None:
    import numba

    base = np.arange(12.0).reshape(3, 4)
    frozen = np.ones(3)
    frozen.flags.writeable = False
    values = [
        1, True, 2.5, 1j, np.float64(1.0), np.int64(3), np.bool_(True),
        np.ones(3), np.ones(3, np.int64), np.ones(3, bool), frozen, base,
        np.asfortranarray(base), base[:, ::2], base[::2], np.ones((2, 2, 2)),
        np.ones(4, np.complex128), (), (1, 2.0), (np.ones(2), np.ones(2)),
        Pair(np.ones(2), np.ones(2)), (Pair(1, 2), np.ones(2)),
    ]  # fmt: skip
    keys = [_aot.type_key([v]) for v in values]
    types = [numba.typeof(v) for v in values]
    assert None not in keys
    for i in range(len(values)):
        for j in range(len(values)):
            # one key, one numba type (a key may be finer: np.float64 and float)
            if keys[i] == keys[j]:
                assert types[i] == types[j], (i, j)
    assert len(set(keys)) >= len(set(types))
    # same types, other values: the same key
    assert _aot.type_key(_args()) == _aot.type_key((np.zeros(9), np.ones(9), 2.0))
    # what it cannot type goes to the JIT
    assert _aot.type_key([object()]) is None
    assert _aot.type_key([2**64]) is None
    assert _aot.type_key([[1.0]]) is None


def test_the_simulate_path_imports_no_numba() -> None:
    code = (
        "import sys\n"
        "import flexarm.cli._simulate, flexarm.simulation.method\n"
        "import flexarm.simulation.radau, flexarm.simulation.dop853\n"
        "import flexarm.simulation._arm_rhs, flexarm.simulation.modal\n"
        "import flexarm.dynamics._entry, flexarm.simulation.batch, flexarm._aot\n"
        "print(sorted(m for m in ('numba', 'llvmlite') if m in sys.modules))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True,
        env=env,
    )  # fmt: skip
    assert run.stdout.split()[-1] == "[]"


def test_looking_up_numba_keeps_the_cache_configuration_hook() -> None:
    # numba's version is read without importing it; numba imported afterwards is
    # still configured for flexarm's cache (flexarm._kernel_cache's import hook)
    code = (
        "import flexarm, flexarm._aot as a\n"
        "print(a._numba_version())\n"
        "import numba\n"
        "print(numba.__version__, getattr(numba, '_flexarm_configured', False))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
    )  # fmt: skip
    looked_up, version, configured = run.stdout.split()
    assert looked_up == version
    assert configured == "True"


def test_off_when_disabled_or_left_to_numba(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FLEXARM_CACHE_DIR", "/tmp/x")
    monkeypatch.setenv("FLEXARM_AOT", "0")
    assert not _aot.enabled()
    assert _aot.aot_dir() is None
    monkeypatch.setenv("FLEXARM_AOT", "1")
    assert _aot.enabled()
    assert _aot.aot_dir() is not None
    monkeypatch.setenv("FLEXARM_CACHE_DIR", "")
    assert not _aot.enabled()
    assert _aot.aot_dir() is None


def test_only_modules_importable_by_their_name_are_nameable() -> None:
    import types

    from flexarm.dynamics import _entry

    assert _aot.nameable(_entry)
    made = types.ModuleType("flexarm.dynamics._entry")  # same name, not the module
    assert not _aot.nameable(made)
    assert not _aot.nameable(types.ModuleType("flexarm_made_at_run_time"))


def test_a_lock_left_by_a_gone_process_is_taken_over(tmp_path: Path) -> None:
    lock = tmp_path / "build.lock"
    child = [sys.executable, "-c", "import os; print(os.getpid())"]
    gone = subprocess.run(child, capture_output=True, text=True, check=True).stdout
    lock.write_text(gone.strip())
    assert _aot._lock_left(lock, lock.stat().st_mtime)
    lock.write_text(str(os.getpid()))  # alive: wait for it
    assert not _aot._lock_left(lock, lock.stat().st_mtime)
    lock.write_text("")  # just made
    assert not _aot._lock_left(lock, lock.stat().st_mtime)
    assert _aot._lock_left(lock, lock.stat().st_mtime + _aot._STALE_LOCK + 1.0)
    lock.write_text(gone.strip())
    with _aot._build_lock(tmp_path):  # does not wait for the gone process
        assert lock.read_text() == str(os.getpid())
    assert not lock.exists()


def test_the_build_log_starts_afresh_once_large(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    started = []
    monkeypatch.setattr(subprocess, "Popen", lambda *a, **k: started.append(k))
    log = tmp_path / "build.log"
    log.write_bytes(b"x" * 10)
    _aot._spawn_builder(tmp_path)
    assert log.stat().st_size == 10  # appended to
    log.write_bytes(b"x" * (_aot._LOG_LIMIT + 1))
    _aot._spawn_builder(tmp_path)
    assert log.stat().st_size == 0  # past the limit: a new log
    assert len(started) == 2


@needs_build
def test_a_built_entry_gives_the_jits_results_without_numba(aot_cache: Path) -> None:
    args = _args()
    jit = _aot.Entry(RECIPE)
    expected = jit(*args)  # the JIT, and a request for a build
    assert jit._dispatcher is not None
    requests = list((_aot.aot_dir() / "requests").glob("*.pkl"))  # type: ignore[operator]
    assert len(requests) == 1
    built = _aot.build_pending()
    assert len(built) == 1
    assert built[0].is_file()
    assert not list((_aot.aot_dir() / "requests").glob("*.pkl"))  # type: ignore[operator]
    entry = _aot.Entry(RECIPE)
    assert entry(*args) == expected  # bit for bit
    assert entry._dispatcher is None  # the JIT was not asked
    assert entry(np.zeros(9), np.ones(9), 2.0) == 0.0
    # other argument types: the JIT (a module per types)
    single = args[0].astype(np.float32)
    assert entry(single, args[1], 1.0) == jit(single, args[1], 1.0)
    assert entry._dispatcher is not None
    # a new process: the built module, no numba
    code = (
        "import sys, numpy as np\n"
        "from flexarm._aot import Entry\n"
        f"e = Entry({RECIPE!r})\n"
        "print(repr(e(np.linspace(0.1, 1.7, 9), np.cos(np.arange(9.0)), 1.0 / 3.0)))\n"
        "print('numba' in sys.modules, 'llvmlite' in sys.modules)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True,
        env=_env(aot_cache),
    )  # fmt: skip
    value, numba_in, llvm_in = run.stdout.split()
    assert float(value) == expected
    assert (numba_in, llvm_in) == ("False", "False")


@needs_build
def test_a_stale_module_is_not_used_and_is_pruned(
    aot_cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    args = _args()
    monkeypatch.setattr(_aot, "_FINGERPRINT", ["sources before an edit"])
    expected = _aot.Entry(RECIPE)(*args)
    (old,) = _aot.build_pending()
    assert _aot.Entry(RECIPE)(*args) == expected
    monkeypatch.setattr(_aot, "_FINGERPRINT", ["sources after the edit"])
    entry = _aot.Entry(RECIPE)
    assert entry(*args) == expected
    assert entry._dispatcher is not None  # the JIT, not the old module
    assert old.is_file()  # left for the pruning
    month = 31 * 86400.0
    removed = _kernel_cache.prune_cache(aot_cache, now=old.stat().st_mtime + month)
    assert old in removed
    assert not old.exists()


def test_a_corrupt_module_is_ignored(aot_cache: Path) -> None:
    args = _args()
    key = _aot.type_key(args)
    assert key is not None
    directory = _aot.aot_dir()
    assert directory is not None
    directory.mkdir(parents=True)
    path = directory / f"{_aot._name(RECIPE, key)}{_aot._SUFFIX}"
    path.write_bytes(b"\x7fELF not a module")
    entry = _aot.Entry(RECIPE)
    assert entry(*args) == entry.dispatcher(*args)  # the JIT's
    assert not path.exists()  # deleted: to be built again


def test_without_a_compiler_nothing_is_asked(
    aot_cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(_aot, "_compiler", lambda: False)
    entry = _aot.Entry(RECIPE)
    args = _args()
    assert entry(*args) == entry.dispatcher(*args)
    assert not (aot_cache.exists() and list(aot_cache.rglob("*.pkl")))
    assert _aot.build_pending() == []


def test_without_pycc_a_build_fails_softly(
    aot_cache: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(_aot, "_compiler", lambda: True)
    args = _args()
    expected = _aot.Entry(RECIPE)(*args)
    monkeypatch.setitem(sys.modules, "numba.pycc", None)  # not installed
    assert _aot.build_pending() == []
    directory = _aot.aot_dir()
    assert directory is not None
    (failed,) = directory.glob("*.failed")
    assert "numba.pycc" in failed.read_text()
    # the JIT serves the entry, and no build is asked again
    entry = _aot.Entry(RECIPE)
    assert entry(*args) == expected
    assert not list((directory / "requests").glob("*.pkl"))


def _simulations(out: Path) -> str:
    """A script: the twelve runs (undamped, damped; held, free; DOP853, Radau,
    modal), their samples into ``out`` (npz), with the joint positions of a run
    with the consistent kinematics, and whether it imported numba (the
    link modes as Python: compiled, they would import it)."""
    return (
        "import sys, numpy as np\n"
        "from flexarm._jit import interpreted\n"
        "from flexarm.dynamics import assemble_model\n"
        "from flexarm.io.preset_arms import tekweme_two_link\n"
        "from flexarm.simulation import simulate\n"
        "res = {}\n"
        "for damping in ('none', 'paper'):\n"
        "    arm = tekweme_two_link(stiffness=150.0)\n"
        "    with interpreted():  # the link modes as Python, as the commands\n"
        "        model = assemble_model(arm, damping=damping)\n"
        "    for shafts in ('held', 'free'):\n"
        "        for method in ('dop853', 'radau', 'modal'):\n"
        "            sol = simulate(model, 0.5, shafts=shafts, method=method,\n"
        "                           scenario='paper', sample_rate=200.0)\n"
        "            key = f'{damping}-{shafts}-{method}'\n"
        "            res[key] = np.column_stack([sol.t, sol.q.T, sol.qd.T,\n"
        "                                        sol.kinetic_energy])\n"
        "with interpreted():\n"
        "    model = assemble_model(arm, kinematics='consistent')\n"
        "sol = simulate(model, 0.2, scenario='paper', sample_rate=200.0)\n"
        "res['consistent-positions'] = sol.joint_positions.reshape(-1)\n"
        f"np.savez({str(out)!r}, **res)\n"
        "print(sorted(m for m in ('numba', 'llvmlite') if m in sys.modules))\n"
    )


@pytest.mark.slow  # compiles the integrators (JIT) and builds their modules: minutes
@needs_build
def test_simulations_with_built_modules_are_the_jits_bit_for_bit(
    tmp_path: Path,
) -> None:
    cache = tmp_path / "cache"
    env = _env(cache)

    def run(code: str) -> str:
        done = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True,
            env=env,
        )  # fmt: skip
        return done.stdout.split("\n")[-2]

    assert run(_simulations(tmp_path / "jit.npz")) == "['llvmlite', 'numba']"
    subprocess.run(
        [sys.executable, "-m", "flexarm._aot"], check=True, env=env,
        capture_output=True,
    )  # fmt: skip
    directory = next(cache.glob("*-numba*/aot"))
    assert not list(directory.glob("*.failed"))
    assert run(_simulations(tmp_path / "aot.npz")) == "[]"
    jit = np.load(tmp_path / "jit.npz")
    aot = np.load(tmp_path / "aot.npz")
    assert sorted(jit.files) == sorted(aot.files)
    assert len(jit.files) == 13  # twelve runs and the consistent positions
    for name in jit.files:
        assert jit[name].shape == aot[name].shape
        assert jit[name].shape[0] > 10
        assert np.array_equal(jit[name], aot[name]), name
    # the command too: no numba, the same file as the JIT's
    arm = str(SRC.parent / "examples" / "tekweme_two_link.toml")
    argv = [
        "-m", "flexarm", "simulate", arm, "--duration", "2", "--sample-rate", "10",
        "--scenario", "paper", "--shafts", "held",
    ]  # fmt: skip
    for name, aot_on in (("jit", "0"), ("aot", "1")):
        code = (
            "import sys, runpy\n"
            f"sys.argv = ['flexarm', *{argv[2:]!r}, '--out', "
            f"{str(tmp_path / name) + '.csv'!r}]\n"
            "try:\n    runpy.run_module('flexarm', run_name='__main__')\n"
            "except SystemExit:\n    pass\n"
            "print(json.dumps('numba' in sys.modules))\n"
        ).replace("import sys, runpy", "import json, sys, runpy")
        env["FLEXARM_AOT"] = aot_on
        assert run(code) == json.dumps(aot_on == "0")
    assert (tmp_path / "jit.csv").read_bytes() == (tmp_path / "aot.csv").read_bytes()
