"""`flexarm maps` (cli/_maps.py).

References: the textbook beams of tests/modal/test_beta_l_map.py, solved here again
by brentq (clamped-free ``1 + cos cosh = 0``, pinned-free ``tan = tanh``, Blevins
1979 table 8-1); a separate ``whole_arm_modes`` run of the Table 1 preset.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.cli import SUBCOMMANDS, main
from flexarm.dynamics.assemble import assemble_model
from flexarm.io.netcdf import read_netcdf
from flexarm.io.preset_arms import tekweme_two_link


def test_registered() -> None:
    assert "maps" in SUBCOMMANDS


def test_writes_the_maps(tmp_path, capsys) -> None:
    out = tmp_path / "maps"
    argv = ["maps", "--out", str(out), "--modes", "2", "--points", "3", "--json"]
    assert main([*argv, "--j", "0", "--c", "0"]) == 0
    text, err = capsys.readouterr()
    assert err == ""
    lines = text.strip().splitlines()
    assert len(lines) == 1
    summary = json.loads(lines[0])
    assert set(summary["files"]) == {
        "beta_l",
        "whole_arm_ratio",
        "beta_l_figure",
        "ratio_figure",
    }
    for name in (
        "beta_l.nc",
        "whole_arm_ratio.nc",
        "beta_l.png",
        "whole_arm_ratio.png",
    ):
        assert (out / name).stat().st_size > 1000

    link = read_netcdf(out / "beta_l.nc")
    assert link["beta_l"].dims == ("s", "mu", "j", "c", "mode")
    assert link["s"].values[0] == 0.0
    assert np.isinf(link["s"].values[-1])
    clamped = brentq(lambda x: 1 + math.cos(x) * math.cosh(x), 1.8, 1.9, xtol=1e-15)
    pinned = brentq(lambda x: math.tan(x) - math.tanh(x), 3.8, 4.0, xtol=1e-15)
    first = link["beta_l"].sel(mu=0.0, j=0.0, c=0.0, mode=1)
    assert float(first.sel(s=math.inf)) == pytest.approx(clamped, rel=1e-12)
    assert float(first.sel(s=0.0)) == pytest.approx(pinned, rel=1e-12)

    arm = read_netcdf(out / "whole_arm_ratio.nc")
    assert arm["frequency_ratio"].dims == ("drive", "sigma", "arm_mode")
    assert arm.attrs["modes_per_link"].tolist() == [2, 2]
    sigma = float(arm["sigma"].values[2])  # an inner grid point
    ref = {}
    for s in (sigma, math.inf):
        model = assemble_model(tekweme_two_link(stiffness=s, modes=2), damping="none")
        ref[s] = whole_arm_modes(model, shafts="held").elastic_frequencies_hz
    np.testing.assert_allclose(
        arm["frequency_ratio"].sel(drive="held", sigma=sigma).values,
        ref[sigma] / ref[math.inf],
        rtol=1e-10,
    )


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--points", "1"], "`--points`"),
        (["--points", "x"], "`--points`"),
        (["--modes", "0"], "`--modes`"),
        (["--j", "-1"], "`--j`"),
        (["--j", "0.5,0.1"], "`j`"),
        (["--c", "nan"], "`--c`"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, argv, needle) -> None:
    assert main(["maps", "--out", str(tmp_path / "o"), *argv]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("flexarm: error: ")
    assert needle in err
    assert not (tmp_path / "o").exists()


def test_missing_xarray_names_the_extra(tmp_path, capsys, monkeypatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "xarray", None)  # import xarray -> error
    assert main(["maps", "--out", str(tmp_path / "o")]) == 2
    _, err = capsys.readouterr()
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("flexarm: error: ")
    assert 'pip install "flexarm[sweep]"' in err
