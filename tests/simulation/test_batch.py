"""simulate_many: each case of a batch is the single simulate run of that case."""

from __future__ import annotations

import numpy as np
import pytest

from flexarm.dynamics import assemble_model
from flexarm.exceptions import ParameterError, SimulationError
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.simulation import (
    SimulationCase,
    paper_initial_state,
    simulate,
    simulate_many,
)


@pytest.fixture(scope="module")
def model():
    # Table 1 arm (MODEL.md §5), sigma = 300 N m/rad, paper damping
    return assemble_model(tekweme_two_link(stiffness=300.0), damping="paper")


def _same(a, b) -> None:
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.qd, b.qd)
    np.testing.assert_array_equal(a.u, b.u)
    assert (a.nfev, a.n_steps, a.method, a.status) == (
        b.nfev, b.n_steps, b.method, b.status,
    )  # fmt: skip


def test_each_batch_result_is_the_single_run_of_its_case(model):
    # Second method: simulate() of every case alone, in this thread; the batch (two
    # threads) must give the same samples bit for bit
    q0, qd0 = paper_initial_state(model)
    common = {"duration": 0.5, "sample_rate": 200.0, "shafts": "held"}
    cases = [
        SimulationCase(q0=q0, qd0=qd0),
        SimulationCase(q0=0.5 * q0, qd0=qd0, label="half"),
        SimulationCase(shafts="free", torque="step:0.1:0.2,0"),
        SimulationCase(shafts="servo", kp=[40.0, 5.0], kd=[4.0, 0.5], duration=0.3),
        SimulationCase(q0=q0, qd0=qd0, options={"method": "dop853", "rtol": 1e-6}),
        {"scenario": "paper", "shafts": "free"},  # a mapping is a case too
    ]
    batch = simulate_many(model, cases, workers=2, **common)
    assert len(batch) == len(cases)
    for case, got in zip(cases, batch, strict=True):
        c = case if isinstance(case, SimulationCase) else SimulationCase(**case)
        kw = {**common, **c.keywords()}
        _same(got, simulate(model, kw.pop("duration"), **kw))


def test_a_stiffness_case_runs_the_reassembled_arm(model):
    # Independent assembly: the arm with sigma = 150 (and per joint 150, 3000)
    q0 = np.zeros(model.n_q)
    q0[0] = 0.1
    cases = [SimulationCase(stiffness=150.0), SimulationCase(stiffness=(150.0, 3000.0))]
    got = simulate_many(model, cases, duration=0.3, q0=q0, sample_rate=100.0)
    arms = [
        tekweme_two_link(stiffness=150.0),
        tekweme_two_link(stiffness=150.0).with_joint(1, stiffness=3000.0),
    ]
    for arm, sol in zip(arms, got, strict=True):
        ref = assemble_model(arm, damping="paper")
        np.testing.assert_array_equal(sol.model.joint_stiffness, ref.joint_stiffness)
        _same(sol, simulate(ref, 0.3, q0=q0, sample_rate=100.0))


def test_a_metric_replaces_the_solutions(model):
    # (largest |y_2(l_2)|, initial y_1(l_1)) of each run, as a sweep would collect it
    scales = (1.0, 2.0)
    cases = [SimulationCase(q0=s * paper_initial_state(model)[0]) for s in scales]

    def metric(sol):
        return float(np.abs(sol.tip_deflection).max()), float(sol["y_1_tip"][0])

    got = simulate_many(model, cases, duration=0.4, metric=metric)
    for case, value, s in zip(cases, got, scales, strict=True):
        assert value == metric(simulate(model, 0.4, **case.keywords()))
        # MODEL.md §5: the paper's state bends link 1 to a 0.01 m tip deflection
        assert value[1] == pytest.approx(0.01 * s, rel=1e-9)


def test_bad_cases_name_the_case(model):
    with pytest.raises(ParameterError, match=r"^case 1: .*`duration`"):
        simulate_many(model, [{"duration": 0.1}, {}])
    with pytest.raises(ParameterError, match=r"^late: .*`shafts`"):
        simulate_many(model, [SimulationCase(shafts="sideways", label="late")],
                      duration=0.1)  # fmt: skip
    with pytest.raises(ParameterError, match="unknown field"):
        simulate_many(model, [{"duration": 0.1, "sigma": 3}])
    with pytest.raises(ParameterError, match="`out` is not for simulate_many"):
        simulate_many(model, [{}], duration=0.1, out="x.csv")


def test_a_failed_case_raises_or_is_returned(model):
    # a step budget of 5 steps cannot reach 0.5 s
    cases = [SimulationCase(), SimulationCase(options={"max_steps": 5}, label="short")]
    with pytest.raises(SimulationError, match=r"^short: .*step budget of 5") as info:
        simulate_many(model, cases, duration=0.5, scenario="paper", workers=2)
    assert not info.value.partial.success
    ok, failed = simulate_many(
        model, cases, duration=0.5, scenario="paper", raise_on_failure=False
    )
    assert ok.success
    assert not failed.success
    assert failed.t[-1] < 0.5


def test_the_compiled_integration_releases_the_gil():
    # What lets simulate_many use threads: while one thread integrates (a single
    # compiled call of a few tenths of a second), another keeps running Python. With
    # the GIL held, the other thread would stall for the whole integration.
    import threading
    import time

    undamped = assemble_model(tekweme_two_link(stiffness=300.0), damping="none")
    q0, qd0 = paper_initial_state(undamped)
    kw = {"q0": q0, "qd0": qd0, "shafts": "held", "method": "dop853"}
    simulate(undamped, 0.01, **kw)  # load the integrator
    done = threading.Event()
    walls = []

    def work():
        walls.append(simulate(undamped, 5.0, sample_rate=10.0, **kw).wall_time)
        done.set()

    stamps = []
    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        stamps.append(time.perf_counter())
    worker.join()
    gaps = np.diff(stamps)
    assert walls[0] > 0.05  # long enough to tell
    assert gaps.max() < 0.5 * walls[0]
