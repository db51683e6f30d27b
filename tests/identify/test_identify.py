"""flexarm.identify: round trips, interval coverage, the FE arm as the measurement,
and the cases the data cannot determine (issue 12, item 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import binom, chi2

from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.dynamics.assemble import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_fe_model, arm_frequencies_fe_converged, arm_modes_fe
from flexarm.identify import (
    frequency_measurement,
    identify,
    parse_fit,
    read_frequencies,
    read_response,
    response_measurement,
)
from flexarm.io.key_paths import set_values
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.simulation.run import simulate

PATH = "joints.*.stiffness"


def held_frequencies(arm, sigma: float, n: int) -> np.ndarray:
    """The first ``n`` held whole-arm frequencies [Hz] at ``sigma`` (both joints)."""
    model = assemble_model(set_values(arm, {PATH: sigma}), damping="none")
    return whole_arm_modes(model, shafts="held").elastic_frequencies_hz[:n]


# ------------------------------------------------------------------ round trips
@pytest.mark.parametrize("sigma", [150.0, 300.0, 3000.0])
def test_frequency_round_trip_with_noise(sigma: float) -> None:
    arm = tekweme_two_link()
    true = held_frequencies(arm, sigma, 4)
    std = np.array([0.002, 0.005, 0.02, 0.05])
    noisy = true + np.random.default_rng(7).normal(0.0, std)
    res = identify(
        arm, PATH, frequencies=frequency_measurement([1, 2, 3, 4], noisy, std)
    )
    est = res[PATH]
    assert est.identifiable
    assert est.method == "jacobian"
    assert est.ci95[0] < sigma < est.ci95[1]
    assert est.ci95[0] < est.estimate < est.ci95[1]
    np.testing.assert_allclose(res.residuals, noisy - res.fitted, atol=1e-15)
    # the covariance is (J^T W J)^-1, not rescaled: chi-square cost of the std given
    np.testing.assert_allclose(res.cost, np.sum((res.residuals / std) ** 2), rtol=1e-12)


def _coverage(n_seeds: int, weighted: bool) -> float:
    """Share of seeds whose 95 % interval holds the true sigma = 300 N m/rad.

    Weighted: a cheap model (one assumed mode per link, the two held frequencies)
    with known, unequal std. Unweighted (noise estimated from the residual, Student
    t on m - p dof): four frequencies of equal, unknown std (two modes per link).
    """
    modes, n, std = (1, 2, np.array([0.01, 0.05])) if weighted else (2, 4, 0.01)
    arm = tekweme_two_link().with_modes(modes)
    sigma = 300.0
    true = held_frequencies(arm, sigma, n)
    std = np.broadcast_to(std, (n,))
    hits = 0
    for seed in range(n_seeds):
        noisy = true + np.random.default_rng(seed).normal(0.0, std)
        meas = frequency_measurement(range(1, n + 1), noisy, std if weighted else None)
        lo, hi = identify(arm, PATH, frequencies=meas)[PATH].ci95
        hits += lo <= sigma <= hi
    return hits / n_seeds


def test_interval_coverage_fast() -> None:
    # 40 seeds: P(coverage < 0.85 | true 95 %) = binom.cdf(33, 40, 0.95) ~ 1.4 %
    assert binom.cdf(33, 40, 0.95) < 0.02
    assert _coverage(40, weighted=True) >= 0.85


@pytest.mark.slow
@pytest.mark.parametrize("weighted", [True, False])
def test_interval_coverage_200_seeds(weighted: bool) -> None:
    # binomial 95 % band of 200 draws at p = 0.95: [0.915, 0.98]
    lo, hi = binom.ppf([0.005, 0.995], 200, 0.95) / 200
    cov = _coverage(200, weighted)
    assert lo <= cov <= hi, cov


def test_two_joint_stiffnesses_recovered() -> None:
    arm = tekweme_two_link()
    truth = {"joints.1.stiffness": 200.0, "joints.2.stiffness": 600.0}
    model = assemble_model(set_values(arm, truth), damping="none")
    true = whole_arm_modes(model, shafts="held").elastic_frequencies_hz
    std = 1e-3 * true
    noisy = true + np.random.default_rng(3).normal(0.0, std)
    res = identify(
        arm, list(truth), frequencies=frequency_measurement([1, 2, 3, 4], noisy, std)
    )
    for name, value in truth.items():
        lo, hi = res[name].ci95
        assert lo < value < hi, (name, res[name])
    assert res.dof == 2


def test_response_round_trip_stiffness_and_damping() -> None:
    arm = tekweme_two_link()
    sigma, zeta = 300.0, 0.02
    model = assemble_model(set_values(arm, {PATH: sigma}), damping=("modal", zeta))
    t = np.linspace(0.0, 1.0, 201)
    sol = simulate(model, 1.0, t_eval=t, scenario="paper", shafts="held")
    noisy = sol["tip_y"] + np.random.default_rng(11).normal(0.0, 2e-4, t.size)
    res = identify(
        arm,
        [PATH, "damping:modal"],
        response=response_measurement(t, noisy, "tip_y"),
        shafts="held",
    )
    s, z = res[PATH], res["damping:modal"]
    assert s.identifiable
    assert z.identifiable
    assert s.ci95[0] < sigma < s.ci95[1]
    assert z.ci95[0] < zeta < z.ci95[1]
    # without std the noise is estimated from the residual: near the 2e-4 m drawn
    assert 1.5e-4 < res.noise_std < 2.5e-4
    assert res.unit == "m"


# ------------------------------------------------------ the FE arm as measurement
def test_fe_frequencies_as_measurement() -> None:
    truth = 300.0
    # the second physics (flexarm.fe): converged held frequencies of the arm
    conv = arm_frequencies_fe_converged(
        tekweme_two_link(stiffness=truth), shafts="held", n_modes=4
    )
    f_fe = np.asarray(conv.extrapolated) / (2 * math.pi)
    arm = tekweme_two_link()
    no_std = identify(
        arm, PATH, frequencies=frequency_measurement([1, 2, 3, 4], f_fe), modes=6
    )
    est = no_std[PATH]
    # model error (the assumed modes' truncation) shows in the residual ...
    assert no_std.noise_std > 1e-3  # Hz, the FE data carry no noise
    # ... and, the covariance rescaled by cost / (m - p), widens the interval to
    # hold the truth
    assert est.ci95[0] < truth < est.ci95[1]
    # claiming a tiny std instead gives a falsely narrow interval, and says so
    tiny = identify(
        arm,
        PATH,
        frequencies=frequency_measurement([1, 2, 3, 4], f_fe, [1e-4] * 4),
        modes=6,
    )
    lo, hi = tiny[PATH].ci95
    assert not lo < truth < hi
    assert tiny.p_value < 1e-6
    assert tiny.fit_note
    np.testing.assert_allclose(tiny[PATH].estimate, est.estimate, rtol=1e-6)
    # two modes per link cannot represent mode 4: a residual of the order of Hz
    coarse = identify(arm, PATH, frequencies=frequency_measurement([1, 2, 3, 4], f_fe))
    assert coarse.noise_std > 0.5


# -------------------------------------------------------- what data cannot tell
def test_stiff_coupling_is_a_lower_bound() -> None:
    arm = tekweme_two_link()
    std = np.full(4, 0.005)
    noisy = held_frequencies(arm, 1e6, 4) + np.random.default_rng(5).normal(0, std)
    res = identify(
        arm, PATH, frequencies=frequency_measurement([1, 2, 3, 4], noisy, std)
    )
    est = res[PATH]
    assert not est.identifiable
    assert est.ci95[1] == math.inf
    assert est.estimate == est.ci95[0]
    assert est.estimate < 1e6
    assert "lower bound" in est.note
    assert res.to_json()["parameters"][PATH]["ci95"][1] == "inf"

    # independently: the chi-square at the bound exceeds the one at the clamp
    # (the flat end of the profile) by the 95 % point of chi-square(1), 3.84
    def chi(sigma: float) -> float:
        return float(np.sum(((held_frequencies(arm, sigma, 4) - noisy) / std) ** 2))

    best = min(res.cost, chi(math.inf))
    np.testing.assert_allclose(chi(est.estimate) - best, chi2.ppf(0.95, 1), rtol=1e-3)


def test_free_massless_shafts_not_identifiable() -> None:
    # the FE model (second physics): with free massless shafts the converged
    # frequencies do not depend on sigma (MODEL.md §5)
    fe = [
        arm_modes_fe(
            arm_fe_model(tekweme_two_link(stiffness=s), shafts="free", n_elements=16),
            4,
            vectors=False,
        ).frequencies_hz
        for s in (300.0, 3000.0)
    ]
    np.testing.assert_allclose(fe[0], fe[1], rtol=1e-9)
    res = identify(
        tekweme_two_link(),
        PATH,
        frequencies=frequency_measurement([1, 2, 3, 4], fe[0]),
        shafts="free",
        modes=6,
    )
    est = res[PATH]
    assert not est.identifiable
    assert est.estimate is None
    assert est.method == "physics"
    assert "MODEL.md §5" in est.note
    # with rotor inertia the spring carries torque again: sigma is fitted
    arm = set_values(tekweme_two_link(), {"joints.*.rotor_inertia": 1e-3})
    model = assemble_model(set_values(arm, {PATH: 300.0}), damping="none")
    f = whole_arm_modes(model, shafts="free").elastic_frequencies_hz[:4]
    fitted = identify(
        arm,
        PATH,
        frequencies=frequency_measurement([1, 2, 3, 4], f, 1e-3 * f),
        shafts="free",
    )
    assert fitted[PATH].identifiable
    np.testing.assert_allclose(fitted[PATH].estimate, 300.0, rtol=1e-4)


# ------------------------------------------------------------------ bad input
def test_bad_input(tmp_path) -> None:
    arm = tekweme_two_link()
    meas = frequency_measurement([1, 2], [1.03, 5.1])
    with pytest.raises(ParameterError, match="unknown key path"):
        identify(arm, "joints.3.stiffness", frequencies=meas)
    with pytest.raises(ParameterError, match="more parameters than data"):
        identify(
            arm, "joints.1.stiffness,joints.2.stiffness,payload.mass", frequencies=meas
        )
    with pytest.raises(ParameterError, match="damping"):
        identify(arm, [PATH, "damping:modal"], frequencies=meas)
    with pytest.raises(ParameterError, match=r"both set joints\.2\.stiffness"):
        parse_fit("joints.*.stiffness,joints.2.stiffness", arm)
    with pytest.raises(ParameterError, match="--modes"):
        identify(
            arm.with_modes(1),
            PATH,
            frequencies=frequency_measurement([1, 2, 3], [1.0, 5.0, 25.0]),
        )
    for text, match in [
        ("mode,freq\n1,1.0\n", "missing column"),
        ("mode,frequency_hz\n1,-1.0\n", "must be > 0"),
        ("mode,frequency_hz\n1,abc\n", "must be a number"),
        ("mode,frequency_hz\n1,1.0\n1,2.0\n", "repeats"),
        ("mode,frequency_hz,std_hz\n1,1.0,0\n", "std_hz"),
    ]:
        p = tmp_path / "m.csv"
        p.write_text(text)
        with pytest.raises(ParameterError, match=match):
            read_frequencies(p)
    p = tmp_path / "r.csv"
    p.write_text("t,tip_x,beta_2\n0,1,2\n0.1,1,2\n")
    with pytest.raises(ParameterError, match="--signal"):
        read_response(p)
    with pytest.raises(ParameterError, match="missing column 'tip_y'"):
        read_response(p, "tip_y")
    p.write_text("t,tip_y\n0.1,1\n0.1,2\n")
    with pytest.raises(ParameterError, match="increase"):
        read_response(p)


def test_progress_is_told_of_every_model_evaluation() -> None:
    arm = tekweme_two_link()
    true = held_frequencies(arm, 300.0, 3)
    calls: list[str] = []
    exact = frequency_measurement([1, 2, 3], true)
    res = identify(arm, PATH, frequencies=exact, progress=calls.append)
    # exact data: the fit returns the sigma they were made with
    assert res[PATH].estimate == pytest.approx(300.0, rel=1e-6)
    assert len(calls) >= 3
    assert calls == [f"model evaluation {k}" for k in range(1, len(calls) + 1)]
