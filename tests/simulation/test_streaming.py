"""Streamed output (simulate_to_csv, `flexarm simulate --out`): the same bytes as the
in-memory path, flat memory, output size refused up front, a full disk kept whole."""

from __future__ import annotations

import csv
import errno
import io
import json
import tracemalloc

import numpy as np
import pytest

from flexarm.cli import main
from flexarm.dynamics import assemble_model
from flexarm.exceptions import ParameterError, SimulationError
from flexarm.io.preset_arms import preset_path, tekweme_two_link
from flexarm.simulation import (
    limits,
    metadata_path,
    paper_initial_state,
    simulate,
    simulate_to_csv,
    solution,
)
from flexarm.simulation.solution import column_count

ARM = str(preset_path("tekweme_two_link"))


@pytest.fixture(scope="module")
def undamped():
    # Table 1 arm (MODEL.md §5), sigma = 300 N m/rad, no damping
    return assemble_model(tekweme_two_link(stiffness=300.0), damping="none")


@pytest.fixture(scope="module")
def settling():
    # heavily damped: the arm settles and Radau's steps span many output samples
    return assemble_model(tekweme_two_link(stiffness=150.0), damping="modal:0.3")


CASES = {
    # held shafts, DOP853 (7th-order dense output)
    "held-dop853": ("undamped", 1.0, 1000.0, {"shafts": "held", "method": "dop853"}),
    # free shafts, Radau with steps of seconds (its collocation polynomial)
    "settled-radau": ("settling", 40.0, 50.0, {"method": "radau"}),
    # a torque that jumps at 0.25 s (a stop) on free shafts, not a whole period count
    "step-torque": (
        "undamped", 0.7031, 300.0, {"torque": "step:0.25:0.05,0", "method": "dop853"}
    ),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("block", [1, 7, 256])
def test_streamed_csv_equals_the_in_memory_one(case, block, request, tmp_path):
    # Second method: the in-memory run of the same arguments, written by
    # Solution.to_csv; the streamed file and sidecar must be the same bytes.
    fixture, duration, rate, kw = CASES[case]
    model = request.getfixturevalue(fixture)
    q0, qd0 = paper_initial_state(model)
    mem, streamed = tmp_path / "mem.csv", tmp_path / "stream.csv"
    sol = simulate(model, duration, q0=q0, qd0=qd0, sample_rate=rate, out=mem, **kw)
    run = simulate_to_csv(
        model, duration, streamed, q0=q0, qd0=qd0, sample_rate=rate,
        block_samples=block, **kw,
    )  # fmt: skip
    assert streamed.read_bytes() == mem.read_bytes()
    assert metadata_path(streamed).read_bytes() == metadata_path(mem).read_bytes()
    assert run.n_samples == sol.t.size
    assert run.t_end == sol.t[-1]
    assert (run.nfev, run.n_steps, run.method) == (sol.nfev, sol.n_steps, sol.method)
    # the summary is the in-memory one but for the wall time
    drop = [2]
    lines = [x for i, x in enumerate(sol.summary().splitlines()) if i not in drop]
    assert [x for i, x in enumerate(run.summary().splitlines()) if i not in drop] == (
        lines
    )


def test_cli_out_streams_the_same_file_as_the_in_memory_plot_path(tmp_path, capsys):
    # `--out` alone streams; `--out --plot` runs in memory: the CSVs agree byte for byte
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    argv = [
        "simulate", ARM, "--duration", "0.6", "--scenario", "paper", "--shafts",
        "held", "--damping", "none", "--sample-rate", "400",
    ]  # fmt: skip
    assert main([*argv, "--out", str(a)]) == 0
    streamed = capsys.readouterr().out
    assert main([*argv, "--out", str(b), "--plot", str(tmp_path / "b.png")]) == 0
    in_memory = capsys.readouterr().out
    assert a.read_bytes() == b.read_bytes()
    assert streamed.splitlines()[3] == in_memory.splitlines()[3]  # "ok: ... samples"


def test_streamed_memory_stays_flat_as_the_run_grows(undamped, tmp_path):
    # tracemalloc (numpy's allocations included): peak of a 10x longer run streamed
    # in blocks of 200 samples stays within 1.3x, while the in-memory run's grows
    def peak(fn) -> int:
        tracemalloc.start()
        fn()
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    q0, qd0 = paper_initial_state(undamped)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "sample_rate": 1000.0}
    out = tmp_path / "run.csv"
    simulate_to_csv(undamped, 0.1, out, block_samples=200, **kw)  # warm-up
    short = peak(lambda: simulate_to_csv(undamped, 1.0, out, block_samples=200, **kw))
    long = peak(lambda: simulate_to_csv(undamped, 10.0, out, block_samples=200, **kw))
    mem_short = peak(lambda: simulate(undamped, 1.0, **kw).columns())
    mem_long = peak(lambda: simulate(undamped, 10.0, **kw).columns())
    assert long < 1.3 * short
    assert mem_long > 5 * mem_short  # the in-memory path holds all 10 001 samples
    assert long < mem_long / 5


def test_column_count_is_the_width_of_the_table(undamped):
    for kw in ({"shafts": "free"}, {"shafts": "held"},
               {"shafts": "servo", "kp": 40.0, "kd": 4.0}):  # fmt: skip
        sol = simulate(undamped, 0.01, **kw)
        held = kw["shafts"] == "held"
        assert column_count(2, undamped.n_q, held) == len(sol.columns())


def test_sample_bound_of_memory_is_not_a_bound_of_streaming(
    undamped, monkeypatch, tmp_path
):
    import flexarm._validate as v

    monkeypatch.setattr(v, "MAX_SAMPLES", 500)
    with pytest.raises(ParameterError, match="at most 500 output samples"):
        simulate(undamped, 1.0, sample_rate=1000.0)
    run = simulate_to_csv(undamped, 1.0, tmp_path / "r.csv", sample_rate=1000.0)
    assert run.n_samples == 1001
    with open(tmp_path / "r.csv", newline="") as fh:
        assert sum(1 for _ in csv.reader(fh)) == 1002  # header + 1001 rows


def test_an_output_larger_than_the_free_disk_is_refused_before_the_run(
    monkeypatch, tmp_path, capsys
):
    # 10 s at 1 kHz of the 2 x 2 arm, free shafts: 10 001 rows x 25 columns x 12
    # bytes = 3.0 MB; with 1 MB free the rate may be at most (1e6 / 300 - 1) / 10 Hz
    monkeypatch.setattr(limits, "free_disk", lambda path: 1_000_000)
    out = tmp_path / "run.csv"
    argv = ["simulate", ARM, "--duration", "10", "--sample-rate", "1000", "--out",
            str(out)]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("flexarm: error: ")
    assert "`--sample-rate` must be at most 333.2 Hz" in err  # (1e6/300 - 1)/10
    assert "`--out`" in err
    assert "got 1000" in err
    assert not out.exists()


def test_huge_runs_are_refused_with_and_without_out(tmp_path, capsys):
    # issue 11: 1e9 s at 1 MHz = 1e15 samples: petabytes of CSV, far beyond memory
    base = ["simulate", ARM, "--duration", "1e9", "--sample-rate", "1e6"]
    for extra in ([], ["--out", str(tmp_path / "x.csv")]):
        assert main(base + extra) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1
        assert "`--sample-rate` must be at most" in err
    assert "`--out` in" in err
    assert "are free there" in err
    assert not (tmp_path / "x.csv").exists()


def test_more_than_the_available_memory_is_refused(undamped, monkeypatch):
    # 1001 samples x 8 (2 + 4 n_q + 2 n + columns) bytes; 100 kB available;
    # 2 links x 2 modes: n_q = 6, 25 columns with free shafts
    monkeypatch.setattr(limits, "available_memory", lambda: 100_000)
    per = 8 * (2 + 4 * 6 + 2 * 2 + 25)
    most = (100_000 / per - 1) / 1.0
    with pytest.raises(ParameterError, match=rf"at most {most:.4g} Hz .*in memory"):
        simulate(undamped, 1.0, sample_rate=1000.0)


class _SmallDisk:
    """A raw file that takes ``capacity`` bytes, then fails like a full disk."""

    def __init__(self, path, capacity: int) -> None:
        self._fh = open(path, "wb", buffering=0)
        self.left = capacity

    def write(self, data) -> int:
        if self.left <= 0:
            raise OSError(errno.ENOSPC, "No space left on device")
        k = min(len(data), self.left)
        self._fh.write(bytes(data[:k]))
        self.left -= k
        return k

    def truncate(self, size: int) -> int:
        return self._fh.truncate(size)

    @property
    def closed(self) -> bool:
        return self._fh.closed

    def close(self) -> None:
        self._fh.close()


def test_a_full_disk_keeps_the_whole_rows_and_exits_1(undamped, monkeypatch, tmp_path):
    q0, qd0 = paper_initial_state(undamped)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "sample_rate": 1000.0}
    full = tmp_path / "full.csv"
    simulate(undamped, 0.5, out=full, **kw)
    rows = full.read_bytes().split(b"\r\n")
    capacity = 40_000  # a full disk part-way through a row
    monkeypatch.setattr(solution, "_open_raw", lambda p: _SmallDisk(p, capacity))
    out = tmp_path / "out.csv"
    with pytest.raises(SimulationError, match="disk filled up") as info:
        simulate_to_csv(undamped, 0.5, out, block_samples=64, **kw)
    kept = out.read_bytes()
    n_whole = kept.count(b"\r\n") - 1  # data rows after the header
    assert kept == b"\r\n".join(rows[: n_whole + 1]) + b"\r\n"  # a prefix, whole rows
    assert len(kept) <= capacity < len(kept) + len(rows[n_whole + 1]) + 2
    assert f"{n_whole} samples up to t = {(n_whole - 1) / 1000:.6g} s" in str(
        info.value
    )
    meta = json.loads(metadata_path(out).read_text())
    assert meta["success"] is False
    assert "disk" in meta["message"]
    # the command: one line, exit 1
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    argv = ["simulate", ARM, "--duration", "0.5", "--scenario", "paper", "--shafts",
            "held", "--sample-rate", "1000", "--out", str(out)]  # fmt: skip
    assert main(argv) == 1
    assert err.getvalue().count("\n") == 1
    assert "disk filled up" in err.getvalue()
    # the in-memory path: the Solution is kept in err.partial
    with pytest.raises(SimulationError, match="could not write") as info2:
        simulate(undamped, 0.5, out=out, **kw)
    assert np.array_equal(info2.value.partial.t, np.arange(501) / 1000.0)


@pytest.mark.parametrize("block", [7, 100])
def test_a_failed_streamed_run_writes_the_in_memory_partial_file(
    undamped, block, tmp_path
):
    # Second method: the partial Solution of the same failed run (a step budget of
    # 40 steps ends it early), written by to_csv
    q0, qd0 = paper_initial_state(undamped)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "sample_rate": 2000.0,
          "method": "dop853", "max_steps": 40, "raise_on_failure": False}  # fmt: skip
    mem, streamed = tmp_path / "mem.csv", tmp_path / "stream.csv"
    sol = simulate(undamped, 1.0, out=mem, **kw)
    run = simulate_to_csv(undamped, 1.0, streamed, block_samples=block, **kw)
    assert not sol.success
    assert not run.success
    assert 0 < run.n_samples == sol.t.size < 2001
    assert streamed.read_bytes() == mem.read_bytes()
    assert metadata_path(streamed).read_bytes() == metadata_path(mem).read_bytes()
    with pytest.raises(SimulationError, match="step budget of 40 steps"):
        simulate_to_csv(undamped, 1.0, streamed, **{**kw, "raise_on_failure": True})
