"""Whole-arm ratio map f(sigma)/f(inf) of the Table 1 arm (MODEL.md §4-6).

Independent references: separate runs of ``assemble_model`` + ``whole_arm_modes``
on Table 1 typed in (the `table1` fixture of conftest.py), one arm per sigma, not
through the Sweep; the finite-element model of the whole arm (flexarm.fe, a second
physics) for the held ratio; MODEL.md §5 for the free shafts (massless shafts: the
converged frequencies do not depend on sigma, so the ratio tends to 1 as modes are
added).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.dynamics.assemble import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import arm_fe_model, arm_modes_fe
from flexarm.io.netcdf import read_netcdf
from flexarm.study.maps import dimensionless_maps, whole_arm_ratio

SIGMAS = [0.0, 30.0, 300.0, 3000.0]


@pytest.fixture(scope="module")
def ratio_map(table1):
    return whole_arm_ratio(table1, SIGMAS)


def _separate(arm0, sigma: float, shafts: str, modes: int = 2) -> np.ndarray:
    arm = arm0.with_stiffness(sigma).with_modes(modes)
    res = whole_arm_modes(assemble_model(arm, damping="none"), shafts=shafts)
    return res.elastic_frequencies_hz


def test_ratio_equals_separate_runs(ratio_map, table1):
    assert ratio_map.sigma.tolist() == [*SIGMAS, math.inf]  # inf appended
    for d, shafts in enumerate(("held", "free")):
        ref_inf = _separate(table1, math.inf, shafts)
        np.testing.assert_allclose(ratio_map.frequency_ratio[d, -1], 1.0, rtol=0)
        for i, sigma in enumerate(SIGMAS):
            ref = _separate(table1, sigma, shafts) / ref_inf
            np.testing.assert_allclose(ratio_map.frequency_ratio[d, i], ref, rtol=1e-10)


def test_held_ratio_rises_to_one_and_agrees_with_finite_elements(ratio_map, table1):
    held = ratio_map.frequency_ratio[0, 1:, 0]  # sigma > 0, arm mode 1
    assert np.all(np.diff(held) > 0.0)
    assert 1.0 - held[-1] < 5e-3  # sigma = 3000 is nearly clamped
    fe = {
        s: arm_modes_fe(arm_fe_model(table1.with_stiffness(s), n_elements=24), 1)
        for s in (300.0, math.inf)
    }
    fe_ratio = fe[300.0].frequencies_hz[0] / fe[math.inf].frequencies_hz[0]
    # two assumed modes per link against 24 elements: the first mode to 0.5 %
    assert ratio_map.frequency_ratio[0, 2, 0] == pytest.approx(fe_ratio, rel=5e-3)


def test_free_ratio_tends_to_one_as_modes_are_added(table1):
    coarse = whole_arm_ratio(table1, [300.0], drives=["free"], modes=2)
    fine = whole_arm_ratio(table1, [300.0], drives=["free"], modes=6)
    dev_coarse = abs(coarse.frequency_ratio[0, 0, 0] - 1.0)
    dev_fine = abs(fine.frequency_ratio[0, 0, 0] - 1.0)
    assert dev_fine < 0.5 * dev_coarse
    assert fine.n_zero.tolist() == [[2, 2]]  # the mechanism modes, left out


def test_dataset_round_trip(ratio_map, table1, tmp_path):
    ds = ratio_map.to_dataset()
    assert ds["frequency_ratio"].dims == ("drive", "sigma", "arm_mode")
    assert ds["drive"].values.tolist() == ["held", "free"]
    assert ds["sigma"].dtype == np.float64
    assert np.isinf(ds["sigma"].values[-1])
    assert ds["sigma"].attrs["units"] == "N m/rad"
    assert ds["frequency_hz"].attrs["units"] == "Hz"
    back = read_netcdf(ratio_map.to_netcdf(tmp_path / "r.nc"))
    np.testing.assert_array_equal(
        back["frequency_ratio"].values, ratio_map.frequency_ratio
    )
    held = back["frequency_hz"].sel(drive="held", sigma=math.inf, arm_mode=1)
    assert float(held) == pytest.approx(
        _separate(table1, math.inf, "held")[0], rel=1e-12
    )


def test_dimensionless_maps_writes_its_files(tmp_path):
    result = dimensionless_maps(tmp_path / "out", modes=2, points=3, j=[0.0])
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == [
        "beta_l.nc",
        "beta_l.png",
        "whole_arm_ratio.nc",
        "whole_arm_ratio.png",
    ]
    summary = result.summary()
    # clamped-free 1 + cos cosh = 0 and pinned-free tan = tanh (Blevins table 8-1)
    assert summary["beta_l_limits_mu0_j0_c0"]["clamp"] == pytest.approx(
        [1.8751041, 4.6940911], abs=1e-7
    )
    assert summary["beta_l_limits_mu0_j0_c0"]["hinge"] == pytest.approx(
        [3.9266023, 7.0685827], abs=1e-7
    )


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"sigma": [300.0, 150.0]}, "sigma"),
        ({"sigma": [-1.0]}, "sigma"),
        ({"sigma": [math.nan]}, "sigma"),
        ({"drives": ["servo"]}, "drives"),
        ({"drives": "held"}, "drives"),
        ({"points": 1}, "points"),
        ({"modes": 0}, "modes"),
    ],
)
def test_bad_input(kwargs, field):
    with pytest.raises(ParameterError, match=rf"`{field}`"):
        whole_arm_ratio(**kwargs)


def test_the_maps_report_each_step(tmp_path):
    from flexarm.study.maps import dimensionless_maps

    steps: list[str] = []
    result = dimensionless_maps(
        tmp_path, modes=1, points=2, j=(0.0,), progress=steps.append
    )
    assert steps == [
        "link map beta l(s, mu, j, c)",
        "whole-arm ratio f(sigma)/f(inf)",
        "files and figures",
    ]
    assert all(p.exists() for p in result.files.values())
