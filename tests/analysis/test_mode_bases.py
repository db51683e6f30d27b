"""Whole-arm frequencies in the hub basis against the finite-element arm.

The hub basis (``basis="hub"``) puts joint i's hub inertia ``J_h`` into link i's base
condition, ``EI phi''(0) = (sigma - w^2 J_h) phi'(0)`` (docs/modal.md, "Mode bases").
Reference: the whole-arm FE model :mod:`flexarm.fe.arm` (Hermite cubics, the same
T and V of MODEL.md §4 with ``J_h`` on the bracket rotation), on 16 and 32 elements
per link, Richardson-extrapolated (``h^4``; its error is ~1e-9 here, the floor of
the 12-mode column in docs/validation.md "Mode bases").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm.analysis import whole_arm_modes
from flexarm.analysis.linearization import linearize
from flexarm.dynamics import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_frequencies_fe_converged
from flexarm.io.preset_arms import tekweme_two_link
from support.arms import one_link_model

SIGMAS = [0.0, 150.0, 300.0, 3000.0, math.inf]
N_FE = 6


@pytest.fixture(scope="module")
def fe_held():
    """FE whole-arm frequencies [Hz] of the Table 1 arm, shafts held, per sigma."""
    out = {}
    for sigma in SIGMAS:
        conv = arm_frequencies_fe_converged(
            tekweme_two_link(stiffness=sigma),
            shafts="held",
            n_elements=(16, 32),
            n_modes=N_FE,
        )
        out[sigma] = conv.extrapolated / (2.0 * math.pi)
    return out


def _errors(sigma: float, modes: int, basis: str, fe: np.ndarray) -> np.ndarray:
    arm = tekweme_two_link(stiffness=sigma).with_modes(modes)
    model = assemble_model(arm, damping="none", basis=basis)
    assert model.basis == basis
    f = whole_arm_modes(model, "held").elastic_frequencies_hz[:N_FE]
    return np.abs(f / fe[: f.size] - 1.0)


@pytest.mark.parametrize("sigma", SIGMAS)
@pytest.mark.parametrize("modes", [2, 6])
def test_hub_basis_is_not_worse_for_held_shafts(fe_held, sigma, modes):
    # the largest error over the modes below the highest retained one (2 m - 1 of
    # them, at most the 6 FE modes): the hub basis's is not larger than the paper's
    # (equal at sigma = inf, where J_h has no effect: phi'(0) = 0)
    k = min(2 * modes - 1, N_FE)
    paper = _errors(sigma, modes, "paper", fe_held[sigma])[:k]
    hub = _errors(sigma, modes, "hub", fe_held[sigma])[:k]
    assert hub.max() <= paper.max() * (1.0 + 1e-9)
    if modes == 6:
        # every one of the first 5 held modes within 1e-4 of the FE arm
        assert hub[:5].max() < 1e-4


def test_mode_5_at_sigma_150_converges(fe_held):
    # issue 13: held, sigma = 150, mode 5 is 71.93 Hz in the FE arm and 74.98 Hz
    # with 6 paper modes per link (4.2 % high, converging ~1/m)
    fe = fe_held[150.0]
    assert fe[4] == pytest.approx(71.93, abs=0.01)
    paper = {m: _errors(150.0, m, "paper", fe)[4] for m in (4, 8)}
    hub = {m: _errors(150.0, m, "hub", fe)[4] for m in (4, 6, 8)}
    assert _errors(150.0, 6, "paper", fe)[4] > 0.04
    assert hub[6] < 1e-4
    rate_paper = math.log(paper[4] / paper[8]) / math.log(2.0)
    rate_hub = math.log(hub[4] / hub[8]) / math.log(2.0)
    assert rate_paper < 1.0  # measured 0.66
    assert rate_hub > 6.0  # measured 7.8


@pytest.mark.parametrize("sigma", [40.0, 150.0])
def test_one_link_held_hub_basis_is_exact(sigma):
    # with one link held and the hub in the base condition, the hub modes are the
    # exact eigenmodes of the held arm: M_dd = P I (with J_h phi'(0)^2, (16)) and
    # K = P diag(w^2), so the whole-arm frequencies equal the link's (the paper
    # basis, without J_h, is above them: tests/analysis/test_whole_arm.py)
    model = one_link_model(sigma, 4, "hub")
    held = whole_arm_modes(model, "held").frequencies_hz
    np.testing.assert_allclose(held, model.modes[0].frequencies_hz, rtol=1e-11)
    paper = whole_arm_modes(one_link_model(sigma, 4, "paper"), "held").frequencies_hz
    assert np.all(held < paper)


def test_basis_is_recorded_and_checked():
    model = one_link_model(150.0, 2, "hub")
    lin = linearize(model, shafts="held")
    assert lin.basis == "hub"
    assert lin.as_dict()["basis"] == "hub"
    assert assemble_model(model.arm, model.modes).basis == "hub"  # from the modes
    assert one_link_model(150.0, 2, "paper").basis == "paper"
    with pytest.raises(ParameterError, match="basis"):
        assemble_model(model.arm, basis="moment-free")
    with pytest.raises(ParameterError, match="basis"):
        assemble_model(model.arm, model.modes, basis="hub")
