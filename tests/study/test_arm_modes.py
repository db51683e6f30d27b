"""Whole-arm frequencies, held and free, against a finite-element second method."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from flexarm.exceptions import ParameterError
from flexarm.study.arm_modes import whole_arm_table
from flexarm.validation.arm_fe import arm_fe_model, arm_modes_fe

SIGMAS = (150.0, math.inf)


@pytest.fixture(scope="module")
def table(table1):
    return whole_arm_table(table1, SIGMAS, (2, 6), fe_elements=8)


def fe_frequencies(arm, sigma, shafts, n_elements=32):
    # Independent method: Hermite cubic beam elements (flexarm.validation.arm_fe).
    model = arm_fe_model(
        arm.with_stiffness(sigma), shafts=shafts, n_elements=n_elements
    )
    return arm_modes_fe(model, 2, vectors=False).frequencies_hz


@pytest.mark.parametrize("sigma", SIGMAS)
def test_held_matches_finite_elements(table, table1, sigma):
    a = SIGMAS.index(sigma)
    fe = fe_frequencies(table1, sigma, "held")
    np.testing.assert_allclose(table.held_hz[a, 1, :2], fe, rtol=1e-5)
    # two assumed modes already give the first frequency to 1e-5 (Rayleigh-Ritz)
    np.testing.assert_allclose(table.held_hz[a, 0, 0], fe[0], rtol=1e-5)
    assert table.held_zero[a, 1] == 0


@pytest.mark.parametrize("sigma", SIGMAS)
def test_free_converges_to_the_sigma_independent_hinged_arm(table, table1, sigma):
    # MODEL.md §5: free massless shafts carry no spring torque, so the FE answer is
    # the same for every sigma, and the assumed modes converge to it from above.
    a = SIGMAS.index(sigma)
    fe = fe_frequencies(table1, sigma, "free")
    fe_hinged = fe_frequencies(table1, 0.0, "free")
    np.testing.assert_allclose(fe, fe_hinged, rtol=1e-9)
    np.testing.assert_allclose(table.free_hz[a, 1, :2], fe, rtol=3e-3)
    assert np.all(table.free_hz[a, 0, :2] >= table.free_hz[a, 1, :2] - 1e-9)
    # two free shafts without gravity: two rigid-body (mechanism) modes
    assert table.free_zero[a, 0] == table.free_zero[a, 1] == 2


def test_free_spread_shrinks_with_modes_held_does_not(table):
    spread = table.spread("free")
    assert spread[1] < 0.1 * spread[0]
    held = table.spread("held")
    np.testing.assert_allclose(held[1], held[0], rtol=1e-3)
    assert held[1] > 10 * spread[1]


def test_csv(table, tmp_path):
    path = tmp_path / "w.csv"
    table.write_csv(path)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    # 2 cases x 2 stiffnesses x (2 mode counts + 1 FE row)
    assert len(rows) == 12
    fe = [r for r in rows if r["method"] == "finite_elements"]
    assert {r["size"] for r in fe} == {"8"}
    (held_inf,) = [
        r
        for r in rows
        if r["shafts"] == "held"
        and r["stiffness_Nm_per_rad"] == "inf"
        and r["method"] == "assumed_modes"
        and r["size"] == "6"
    ]
    np.testing.assert_allclose(float(held_inf["f1_Hz"]), table.held_hz[1, 1, 0])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"modes": ()}, "convergence_modes"), ({"fe_elements": -1}, "fe_elements")],
)
def test_bad_input(table1, kwargs, field):
    with pytest.raises(ParameterError, match=f"`{field}`"):
        whole_arm_table(table1, SIGMAS, **kwargs)
