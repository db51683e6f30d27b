"""Shipped presets: Tekweme Table 1 and De Luca & Siciliano (1991)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from flexarm.io import load_arm
from flexarm.modal.tip_loads import tip_loads
from flexarm.models import (
    de_luca_siciliano_two_link,
    preset_names,
    preset_path,
    tekweme_two_link,
)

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
