"""`flexarm sweep`: files written, the figure, and bad input in one line with exit 2."""

from __future__ import annotations

import numpy as np
import pytest

import flexarm._optional as optional
from flexarm.cli import main
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.modal.analysis import modal_analysis

xr = pytest.importorskip("xarray")


@pytest.fixture
def arm_file(tmp_path):
    from flexarm.io.arm_file import dump_arm

    path = tmp_path / "arm.toml"
    dump_arm(tekweme_two_link(), path)
    return path


def test_sweep_writes_netcdf_csv_and_plot(arm_file, tmp_path, capsys):
    out = tmp_path / "s.nc"
    code = main([
        "sweep", str(arm_file), "--param", "joints.1.stiffness=log:1:1e4:3",
        "--param", "payload.mass=lin:0:0.5:2", "--outputs", "link_frequencies",
        "--workers", "1", "--out", str(out), "--csv", str(tmp_path / "s.csv"),
        "--plot", str(tmp_path / "s.png"),
    ])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        f = ds["link_frequencies_hz"].sel(
            {"joints.1.stiffness": 1e4, "payload.mass": 0.5}
        )
        from flexarm.io.key_paths import set_values

        one = set_values(
            tekweme_two_link(), {"joints.1.stiffness": 1e4, "payload.mass": 0.5}
        )
        np.testing.assert_array_equal(
            f.values[0], modal_analysis(one)[0].frequencies_hz
        )
    assert (tmp_path / "s.png").stat().st_size > 1000
    assert (
        (tmp_path / "s.csv")
        .read_text()
        .startswith(
            "point,joints.1.stiffness,payload.mass,variable,link,mode,joint,value,unit\n"
        )
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--param", "joints.3.stiffness=list:1"], "unknown key path 'joints.3"),
        (["--param", "joints.1.stiffness=log:1:1e5"], "does not parse"),
        (["--param", "joints.1.stiffness=lin:0:1:0"], "must be an integer >= 1"),
        (["--param", "joints.1.stiffness=log:-1:10:4"], "A > 0"),
        (["--param", "joints.1.stiffness"], "PATH=SPEC"),
        (["--param", "joints.1.stiffness=list:1,2", "--param",
          "payload.mass=list:0,1,2", "--zip"], "same number of values"),
        (["--param", "payload.mass=list:0,1", "--outputs", "nope"], "unknown output"),
        (["--param", "payload.mass=list:0,1", "--scheduler", "tcp://127.0.0.1:9"],
         "cannot reach the Dask scheduler"),
        (["--param", "payload.mass=list:0,1", "--workers", "0"], "`--workers`"),
    ],
)  # fmt: skip
def test_bad_input_one_line_exit_2(arm_file, tmp_path, capsys, args, message):
    code = main(["sweep", str(arm_file), *args, "--out", str(tmp_path / "x.nc")])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("flexarm: error: ")
    assert message in lines[0]
    assert not (tmp_path / "x.nc").exists()


def test_without_xarray_names_the_extra(arm_file, tmp_path, capsys, monkeypatch):
    real = optional.importlib.import_module

    def no_xarray(name, *a, **k):
        if name == "xarray":
            raise ModuleNotFoundError("No module named 'xarray'", name="xarray")
        return real(name, *a, **k)

    monkeypatch.setattr(optional.importlib, "import_module", no_xarray)
    code = main(["sweep", str(arm_file), "--param", "payload.mass=list:0,1",
                 "--out", str(tmp_path / "x.nc")])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1
    assert 'pip install "flexarm[sweep]"' in err[0]


def test_changed_spec_is_refused(arm_file, tmp_path, capsys):
    out = tmp_path / "s.nc"
    partial = tmp_path / "s.nc.partial"
    partial.mkdir()
    (partial / "spec.json").write_text(
        '{"fingerprint": "other", "chunk_size": 1, "n_points": 2}'
    )
    code = main(["sweep", str(arm_file), "--param", "payload.mass=list:0,1",
                 "--workers", "1", "--out", str(out)])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1
    assert err[0].startswith("flexarm: error: ")
    assert "different sweep" in err[0]


def test_ctrl_c_keeps_points_and_the_same_command_resumes(
    arm_file, tmp_path, capsys, monkeypatch
):
    import flexarm.sweep.run as sweep_run

    argv = ["sweep", str(arm_file), "--param", "joints.*.stiffness=list:1,10,100,inf",
            "--workers", "1", "--chunk-size", "1"]  # fmt: skip
    calls = []

    def ctrl_c(k):
        calls.append(k)
        if len(calls) == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(sweep_run, "_after_chunk", ctrl_c)
    out = tmp_path / "s.nc"
    assert main([*argv, "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "interrupted; 3 of 4 points kept" in err[0]
    monkeypatch.setattr(sweep_run, "_after_chunk", None)
    assert main([*argv, "--out", str(out)]) == 0
    assert "resuming: 3 of 4 points" in capsys.readouterr().err
    whole = tmp_path / "w.nc"
    assert main([*argv, "--out", str(whole)]) == 0
    with (
        xr.open_dataset(out, engine="h5netcdf") as a,
        xr.open_dataset(whole, engine="h5netcdf") as b,
    ):
        xr.testing.assert_identical(a.load(), b.load())
