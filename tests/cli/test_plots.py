"""The plots of `flexarm modes --whole-arm --plot` and `flexarm linearize --bode`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from flexarm.cli import main
from flexarm.io.preset_arms import preset_path

ARM = preset_path("tekweme_two_link")


def test_whole_arm_plot_writes_one_panel_per_mode_and_the_link_modes(
    tmp_path, capsys, monkeypatch
):
    import flexarm.plotting.modes as plots

    made = []
    real = plots.plot_arm_modes

    def spy(*args, **kwargs):
        made.append(fig := real(*args, **kwargs))
        return fig

    monkeypatch.setattr(plots, "plot_arm_modes", spy)
    png = tmp_path / "arm.png"
    argv = ["modes", ARM, "--stiffness", "300", "--whole-arm", "--plot", str(png)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"whole-arm mode shapes written to {png}" in out
    assert f"mode shapes written to {tmp_path / 'arm_links.png'}" in out
    with Image.open(png) as im, Image.open(tmp_path / "arm_links.png") as links:
        assert im.format == links.format == "PNG"
    (fig,) = made
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    # the held arm at sigma = 300: 1.0325, 5.1071, 25.4121, 56.737 Hz (whole_arm_modes
    # docstring, checked against finite elements in tests/cli/test_modes.py)
    assert titles == [
        "mode 1: 1.033 Hz", "mode 2: 5.107 Hz", "mode 3: 25.41 Hz", "mode 4: 56.74 Hz"
    ]  # fmt: skip


def _bode(monkeypatch, argv, capsys):
    import flexarm.plotting.bode as bode

    made = []
    real = bode.plot_bode

    def spy(*args, **kwargs):
        made.append((args, kwargs, real(*args, **kwargs)))
        return made[-1][2]

    monkeypatch.setattr(bode, "plot_bode", spy)
    assert main(argv) == 0
    capsys.readouterr()
    return made[0]


def test_bode_over_theta_ref_has_the_kinematic_dc_gain(tmp_path, monkeypatch, capsys):
    argv = [
        "linearize", ARM, "--stiffness", "300", "--shafts", "servo", "--kp", "20,5",
        "--kd", "0.5,0.1", "--outputs", "tip_y", "--bode", str(tmp_path / "b.png"),
        "--input", "theta_ref",
    ]  # fmt: skip
    (_f, G), kwargs, fig = _bode(monkeypatch, argv, capsys)
    assert list(kwargs["inputs"]) == ["theta_ref_1", "theta_ref_2"]
    assert len(fig.axes) == 4  # magnitude and phase over two inputs
    # at f -> 0 the servo holds theta = theta_ref and the arm is straight: tip_y =
    # (l_1 + l_2) theta_ref_1, l_2 theta_ref_2 (MODEL.md §3 at q = 0). The lowest
    # frequency is a tenth of the first mode's, where a mode adds (f/f_1)^2 ~ 1 %.
    magnitude = fig.axes[0].get_lines()[0].get_ydata()[0]
    assert magnitude == pytest.approx(20 * math.log10(0.589 + 0.575), abs=0.1)
    magnitude = fig.axes[1].get_lines()[0].get_ydata()[0]
    assert magnitude == pytest.approx(20 * math.log10(0.575), abs=0.1)
    np.testing.assert_allclose(np.abs(G[0, :, 0]), [1.164, 0.575], rtol=0.012)


def test_bode_input_u_and_errors(tmp_path, monkeypatch, capsys):
    argv = ["linearize", ARM, "--bode", str(tmp_path / "b.png"), "--input", "u"]
    _, kwargs, _ = _bode(monkeypatch, argv, capsys)
    assert list(kwargs["inputs"]) == ["u_1", "u_2"]
    bad = ["linearize", ARM, "--bode", str(tmp_path / "c.png"), "--input", "theta_ref"]
    assert main(bad) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        "flexarm: error: `--input theta_ref` selects the inputs theta_ref_i of "
        "`--shafts servo`; this model's inputs are u_1, u_2"
    )
    assert main(["linearize", ARM, "--input", "u"]) == 2
    assert "give `--bode`" in capsys.readouterr().err
