"""run_sweep: values equal single runs, NetCDF and CSV, resume, Dask equals local."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import flexarm.sweep.run as sweep_run
from flexarm.analysis.linearization import linearize
from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.control import move
from flexarm.dynamics.assemble import assemble_model
from flexarm.exceptions import ParameterError
from flexarm.io.key_paths import set_values
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.modal.analysis import modal_analysis
from flexarm.simulation import simulate
from flexarm.sweep import run_sweep

xr = pytest.importorskip("xarray")

MODAL = "link_frequencies,whole_arm_held,whole_arm_free"
PARAMS = {"joints.*.stiffness": "list:0,300,inf", "payload.mass": "lin:0:0.2:3"}


@pytest.fixture(scope="module")
def arm():
    return tekweme_two_link()


@pytest.fixture(scope="module")
def modal(arm):
    return run_sweep(arm, PARAMS, MODAL, workers=1)


def test_modal_values_equal_single_runs(arm, modal):
    assert modal["link_frequencies_hz"].dims == (
        "joints.*.stiffness", "payload.mass", "link", "link_mode"
    )  # fmt: skip
    assert modal["joints.*.stiffness"].dtype == np.float64
    assert modal["joints.*.stiffness"].values[-1] == math.inf
    assert modal["joints.*.stiffness"].attrs["units"] == "N m/rad"
    assert list(modal["link"].values) == [1, 2]
    for sigma in (0.0, 300.0, math.inf):
        for mass in (0.0, 0.2):
            one = set_values(arm, {"joints.*.stiffness": sigma, "payload.mass": mass})
            modes = modal_analysis(one)
            model = assemble_model(one, modes)
            at = modal.sel({"joints.*.stiffness": sigma, "payload.mass": mass})
            for i, lm in enumerate(modes):  # the same code runs: exactly equal
                np.testing.assert_array_equal(
                    at["link_frequencies_hz"].values[i], lm.frequencies_hz
                )
            for shafts in ("held", "free"):
                f = whole_arm_modes(model, shafts=shafts).elastic_frequencies_hz
                got = at[f"whole_arm_{shafts}_hz"].values
                np.testing.assert_array_equal(got[: f.size], f)
                assert np.all(np.isnan(got[f.size :]))
    # Table 2 of the paper as flexarm reproduces it (README): sigma = 300, f11
    at = modal.sel({"joints.*.stiffness": 300.0, "payload.mass": 0.0})
    if arm.payload.mass == 0.0:
        assert at["link_frequencies_hz"].values[0, 0] == pytest.approx(1.0647, abs=5e-5)


def test_table2_value_from_the_sweep(arm):
    # README / Table 2 (sigma = 300 row): f11, f12 = 1.0647, 7.3796 Hz
    ds = run_sweep(
        arm, {"joints.*.stiffness": "list:300"}, "link_frequencies", workers=1
    )
    np.testing.assert_allclose(
        ds["link_frequencies_hz"].values[0, 0], [1.0647, 7.3796], atol=5e-5
    )


def test_mode_counts_differ_nan_padded(arm):
    ds = run_sweep(arm, {"links.1.modes": "list:1,3"}, "link_frequencies", workers=1)
    assert ds.sizes["link_mode"] == 3
    f = ds["link_frequencies_hz"].values
    direct = modal_analysis(set_values(arm, {"links.1.modes": 3}))[0].frequencies_hz
    np.testing.assert_array_equal(f[1, 0], direct)
    assert np.isnan(f[0, 0, 1:]).all()
    assert not np.isnan(f[0, 0, 0])


def test_simulation_and_move_metrics_equal_single_runs(arm):
    params = {
        "joints.*.stiffness": "list:150,inf",
        "shaper": "list:none,zv",
        "move.target.*": 0.5,
        "move.time": 1.0,
        "servo.kp.*": 40.0,
        "servo.kd.*": 4.0,
    }
    ds = run_sweep(arm, params, "release,move,whole_arm_servo", workers=1)
    assert ds["shaper"].values.tolist() == ["none", "zv"]
    assert ds.attrs["fixed: move.time"] == 1.0
    for sigma in (150.0, math.inf):
        one = set_values(arm, {"joints.*.stiffness": sigma})
        model = assemble_model(one)
        sol = simulate(
            model, 2.0, scenario="paper", shafts="held", raise_on_failure=False
        )
        at = ds.sel({"joints.*.stiffness": sigma})
        y = sol.tip_deflection
        assert at["peak_tip_deflection_m"].values[0] == np.max(np.abs(y))
        assert at["final_tip_deflection_m"].values[1] == y[-1]
        assert at["release_success"].values.tolist() == [1, 1]
        f, zeta = linearize(
            model, shafts="servo", kp=[40, 40], kd=[4, 4]
        ).oscillatory_modes()
        np.testing.assert_array_equal(at["whole_arm_servo_hz"].values[0, : f.size], f)
        np.testing.assert_array_equal(
            at["whole_arm_servo_zeta"].values[0, : f.size], zeta
        )
        for k, shaper in enumerate(("none", "zv")):
            res = move(model, target=[0.5, 0.5], move_time=1.0, shaper=shaper)
            d = res.to_json_dict()  # the JSON names of `flexarm move --json`
            assert at["residual_vibration_m"].values[k] == d["residual_vibration_m"]
            settle = d["settling_time_s"]
            got = at["settling_time_s"].values[k]
            assert (math.isnan(got) and settle is None) or got == settle
            np.testing.assert_array_equal(
                at["peak_torque_nm"].values[k], d["peak_torque_nm"]
            )
            assert at["move_end_s"].values[k] == d["move_end_s"]
    # shaping lowers the residual vibration (MODEL.md §7; ZV on the design mode)
    r = ds["residual_vibration_m"].values
    assert np.all(r[:, 1] < 0.1 * r[:, 0])


def test_netcdf_and_csv_round_trip(arm, tmp_path, modal):
    out, table = tmp_path / "s.nc", tmp_path / "s.csv"
    ds = run_sweep(arm, PARAMS, MODAL, workers=1, out=out, csv=table)
    with xr.open_dataset(out, engine="h5netcdf") as f:
        back = f.load()
    xr.testing.assert_identical(back, ds)
    assert back["joints.*.stiffness"].values[-1] == math.inf
    assert not sweep_run.partial_dir(out).exists()
    with table.open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    head = list(rows[0])
    assert head == ["point", "joints.*.stiffness", "payload.mass", "variable", "link",
                    "mode", "joint", "value", "unit"]  # fmt: skip
    n_values = int(sum(np.isfinite(ds[v].values).sum() for v in ds.data_vars))
    assert len(rows) == n_values
    last = [
        r for r in rows if r["point"] == "9" and r["variable"] == "link_frequencies_hz"
    ]
    assert last[0]["joints.*.stiffness"] == "inf"
    assert last[0]["payload.mass"] == "0.2"
    assert float(last[3]["value"]) == ds["link_frequencies_hz"].values[2, 2, 1, 1]


def test_zip_shares_one_point_dimension(arm):
    ds = run_sweep(
        arm, {"joints.1.stiffness": "list:10,1000", "payload.mass": "list:0,0.3"},
        "link_frequencies", zip=True, workers=1,
    )  # fmt: skip
    assert ds["link_frequencies_hz"].dims == ("point", "link", "link_mode")
    assert ds["payload.mass"].dims == ("point",)
    assert list(ds["point"].values) == [1, 2]
    one = set_values(arm, {"joints.1.stiffness": 1000.0, "payload.mass": 0.3})
    np.testing.assert_array_equal(
        ds["link_frequencies_hz"].values[1, 1], modal_analysis(one)[1].frequencies_hz
    )


class _Stop(Exception):
    pass


def test_resumed_equals_uninterrupted(arm, tmp_path, monkeypatch, modal):
    out = tmp_path / "r.nc"
    done = []

    def stop_after_two(k):
        done.append(k)
        if len(done) == 2:
            raise _Stop

    monkeypatch.setattr(sweep_run, "_after_chunk", stop_after_two)
    with pytest.raises(_Stop):
        run_sweep(arm, PARAMS, MODAL, workers=1, out=out, chunk_size=2)
    assert not out.exists()
    assert sweep_run.points_kept(out) == (4, 9)
    # another spec with the same --out is refused, the kept points stay
    with pytest.raises(ParameterError, match="different sweep"):
        run_sweep(arm, {**PARAMS, "payload.mass": "lin:0:0.3:3"}, MODAL, out=out)
    monkeypatch.setattr(sweep_run, "_after_chunk", done.append)
    ds = run_sweep(arm, PARAMS, MODAL, workers=1, out=out)
    assert done[2:] == [2, 3, 4]  # only the missing chunks ran (kept chunk size 2)
    xr.testing.assert_identical(ds, modal)
    with xr.open_dataset(out, engine="h5netcdf") as f:
        xr.testing.assert_identical(f.load(), modal)
    assert not sweep_run.partial_dir(out).exists()


def test_two_local_workers_equal_one(arm, modal):
    ds = run_sweep(arm, PARAMS, MODAL, workers=2, chunk_size=2)
    xr.testing.assert_identical(ds, modal)


def test_dask_equals_local(arm, modal):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        ds = run_sweep(arm, PARAMS, MODAL, client=client, chunk_size=2)
    xr.testing.assert_identical(ds, modal)


def test_unreachable_scheduler(arm):
    pytest.importorskip("distributed")
    with pytest.raises(ParameterError, match="cannot reach the Dask scheduler"):
        run_sweep(arm, PARAMS, MODAL, scheduler="tcp://127.0.0.1:9")
