"""Shipped presets: Tekweme Table 1 and De Luca & Siciliano (1991)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexarm.io import load_arm
from flexarm.io.preset_arms import (
    de_luca_siciliano_two_link,
    preset_names,
    preset_path,
    tekweme_two_link,
)
from flexarm.modal.loads import tip_loads

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# De Luca & Siciliano (1991), section V: link frequencies with MD left out [Hz].
DLS_PUBLISHED = {1: (0.48, 1.80), 2: (2.18, 15.91)}

# Tekweme, Table 2: f11 f12 f21 f22 [Hz] for each sigma [N m/rad].
TABLE2 = {
    150.0: (0.9303, 6.0177, 3.3229, 31.5773),
    300.0: (0.9612, 6.1706, 3.4742, 32.8893),
    3000.0: (0.9910, 6.3466, 3.6320, 34.4734),
    math.inf: (0.9963, 6.3712, 3.6471, 34.7430),
}


def test_preset_names() -> None:
    assert preset_names() == ("de_luca_siciliano_two_link", "tekweme_two_link")
    assert Path(preset_path("tekweme_two_link")).is_file()


@pytest.mark.parametrize(
    ("example", "factory"),
    [
        ("tekweme_two_link.toml", tekweme_two_link),
        ("de_luca_siciliano.toml", de_luca_siciliano_two_link),
    ],
)
def test_example_files_equal_presets(example: str, factory) -> None:
    assert load_arm(EXAMPLES / example) == factory()


def test_factory_overrides() -> None:
    arm = tekweme_two_link(stiffness="inf", modes=3)
    assert all(j.clamped for j in arm.joints)
    assert arm.modes_per_link == (3, 3)
    assert [j.stiffness for j in tekweme_two_link(300).joints] == [300.0, 300.0]
    assert [j.stiffness for j in de_luca_siciliano_two_link().joints] == [math.inf] * 2


def test_de_luca_siciliano_parameters_and_tip_loads() -> None:
    # Source: De Luca & Siciliano (1991): rho = 0.2 kg/m, l = 0.5 m, EI = 1 N m^2,
    # m_h2 = 1 kg, m_p = 0.1 kg, J_h1 = J_h2 = 0.1 kg m^2, J_p = 5e-4 kg m^2.
    arm = de_luca_siciliano_two_link()
    for link in arm.links:
        assert (link.length, link.linear_density, link.flexural_rigidity) == (
            0.5,
            0.2,
            1.0,
        )
    assert [j.hub_inertia for j in arm.joints] == [0.1, 0.1]
    assert arm.joints[1].hub_mass == 1.0
    assert (arm.payload.mass, arm.payload.inertia) == (0.1, 5e-4)
    t1, t2 = tip_loads(arm)
    # hand-computed from the paper's expressions under (12)
    np.testing.assert_allclose(t1.mass, 0.1 + 1.0 + 0.1, rtol=1e-14)
    np.testing.assert_allclose(t1.inertia, 0.2 * 0.5**3 / 3 + 0.1 + 5e-4 + 0.1 * 0.25)
    np.testing.assert_allclose(t1.coupling, 0.1 * 0.25 + 0.1 * 0.5)
    np.testing.assert_allclose([t2.mass, t2.inertia, t2.coupling], [0.1, 5e-4, 0.0])


# ------------------------------------------------------ frequencies (solver)
def _fe_hz(link, sigma: float, tip, n_modes: int = 2) -> np.ndarray:
    """Second method: Hermite cubic finite elements (flexarm.fe.beam)."""
    from flexarm.fe.beam import link_frequencies_fe

    omega = link_frequencies_fe(link, sigma, tip, n_elements=48, n_modes=n_modes)
    return omega / (2 * math.pi)


def test_de_luca_siciliano_published_frequencies_without_md() -> None:
    # Source: De Luca & Siciliano (1991): f11, f12 = 0.48, 1.80 Hz; f21, f22 = 2.18,
    # 15.91 Hz, computed there without the MD term. Printed digits: half a unit.
    from flexarm.modal.analysis import modal_analysis

    m1, m2 = modal_analysis(de_luca_siciliano_two_link(), coupling=False)
    np.testing.assert_allclose(m1.frequencies_hz, DLS_PUBLISHED[1], atol=0.005)
    np.testing.assert_allclose(m2.frequencies_hz, DLS_PUBLISHED[2], atol=0.005)


def test_de_luca_siciliano_with_md_moves_link1_only() -> None:
    # With MD = m_2 l_2 / 2 + m_p l_2 = 0.075 kg m at theta_2 = 0 (MODEL.md §2) the
    # link-1 frequencies move away from the published ones (measured: 0.4410 and
    # 1.9859 Hz, -8 % and +10 %); checked against finite elements. Link 2 has MD = 0.
    from flexarm.modal.analysis import modal_analysis

    arm = de_luca_siciliano_two_link()
    m1, m2 = modal_analysis(arm)
    assert m1.tip.coupling == pytest.approx(0.075)
    f11, f12 = m1.frequencies_hz
    assert f11 < 0.95 * DLS_PUBLISHED[1][0]
    assert f12 > 1.05 * DLS_PUBLISHED[1][1]
    np.testing.assert_allclose(
        m1.frequencies_hz, _fe_hz(arm.links[0], math.inf, m1.tip), rtol=1e-5
    )
    np.testing.assert_allclose(m2.frequencies_hz, DLS_PUBLISHED[2], atol=0.005)


def _table1_frequencies(sigma: float) -> np.ndarray:
    from flexarm.modal.analysis import modal_analysis

    m1, m2 = modal_analysis(tekweme_two_link(stiffness=sigma))
    return np.concatenate([m1.frequencies_hz, m2.frequencies_hz])


@pytest.mark.parametrize("sigma", list(TABLE2))
def test_table1_frequencies_match_finite_elements(sigma: float) -> None:
    # Second method: the same link problems by Hermite cubic finite elements.
    from flexarm.modal.analysis import modal_analysis

    arm = tekweme_two_link(stiffness=sigma)
    for link, lm in zip(arm.links, modal_analysis(arm), strict=True):
        np.testing.assert_allclose(
            lm.frequencies_hz, _fe_hz(link, sigma, lm.tip), rtol=1e-5
        )


def test_table1_trend_and_ratios_match_table2() -> None:
    # Source: the paper's Table 2. MODEL.md §6: Table 2 was computed with parameters
    # not all printed, so the absolute values differ (measured: f11 +10.3..11.1 %,
    # f12 +19.3..19.6 %, f21 +3.8..3.9 %, f22 +1.0..1.2 %); the checkable content is the
    # trend in sigma and the ratios f(sigma) / f(inf) (measured within 0.7 %).
    ours = np.array([_table1_frequencies(s) for s in TABLE2])
    paper = np.array(list(TABLE2.values()))
    assert np.all(np.diff(ours, axis=0) > 0)  # rise with sigma towards clamped
    np.testing.assert_allclose(ours / ours[-1], paper / paper[-1], rtol=0.01)
    deviation = ours / paper - 1.0
    np.testing.assert_allclose(deviation[:, 0], 0.107, atol=0.005)
    np.testing.assert_allclose(deviation[:, 1], 0.194, atol=0.005)
    np.testing.assert_allclose(deviation[:, 2], 0.039, atol=0.002)
    np.testing.assert_allclose(deviation[:, 3], 0.011, atol=0.002)
