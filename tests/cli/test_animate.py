"""`flexarm animate`: the paper's release drawn where its CSV says the arm is.

The frames are read back from the GIF with Pillow: their number is the documented
rule ``floor(duration fps) + 1``, and the hub and tip markers sit on the pixels of the
joint positions computed here, independently, from the CSV's ``q`` columns by the
kinematics (2) of MODEL.md §3 written in complex form.
"""

from __future__ import annotations

import csv
import json
import math
import shutil

import numpy as np
import pytest
from PIL import Image

from flexarm.cli import main
from flexarm.io.preset_arms import preset_path, tekweme_two_link
from flexarm.modal.analysis import modal_analysis
from flexarm.plotting.animation import HUB_COLOR, TIP_COLOR, frame_count

ARM = preset_path("tekweme_two_link")
DURATION, SAMPLE_RATE, FPS, SCALE, DPI = 0.3, 100.0, 20.0, 20.0, 80.0


def _read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    data = np.array(rows[1:], dtype=float)
    return {h: data[:, k] for k, h in enumerate(rows[0])}


def _rgb(hex_colour):
    return np.array([int(hex_colour[k : k + 2], 16) for k in (1, 3, 5)], float)


def _blobs(frame, colour, tol=60.0):
    """Centroids (column, row) of the connected pixel groups near ``colour``."""
    from scipy import ndimage

    rgb = np.asarray(frame.convert("RGB"), dtype=float)
    mask = np.linalg.norm(rgb - _rgb(colour), axis=2) < tol
    labels, n = ndimage.label(mask)
    centres = ndimage.center_of_mass(mask, labels, range(1, n + 1))
    sizes = ndimage.sum(mask, labels, range(1, n + 1))
    # (row, col) -> (col, row); markers only, not stray anti-aliased pixels
    return np.array([(c, r) for (r, c), s in zip(centres, sizes, strict=True) if s > 8])


def _joints(q, modes, scale, rotation=False):
    """r_1..r_(n+1) of MODEL.md §3 in complex form: W_i = W_(i-1) (1 + i y'_(i-1)(l))
    exp(i theta_i), r_(i+1) = r_i + W_i (l_i + i y_i(l_i)); deflections times scale.
    ``rotation``: the tip matrix exp(i y') instead (not MODEL.md §3: wrong here)."""
    n = len(modes)
    r = [0j]
    W = 1.0 + 0j
    k = n
    for i, lm in enumerate(modes):
        d = scale * q[k : k + lm.n_modes]
        k += lm.n_modes
        L = lm.length
        y = float(lm.shape(np.array([L]))[:, 0] @ d)
        slope = float(lm.shape(np.array([L]), 1)[:, 0] @ d)
        W = W * np.exp(1j * q[i])
        r.append(r[-1] + W * (L + 1j * y))
        W = W * (np.exp(1j * slope) if rotation else 1.0 + 1j * slope)
    return np.array([[z.real, z.imag] for z in r])


@pytest.fixture(scope="module")
def release(tmp_path_factory):
    """The paper's release (held shafts, sigma = 300) as CSV, then animated."""
    d = tmp_path_factory.mktemp("animate")
    run = d / "run.csv"
    argv = [
        "simulate", ARM, "--duration", str(DURATION), "--scenario", "paper",
        "--stiffness", "300", "--shafts", "held", "--sample-rate", str(SAMPLE_RATE),
        "--out", str(run),
    ]  # fmt: skip
    assert main(argv) == 0
    gif = d / "arm.gif"
    argv = [
        "animate", str(run), "--arm", ARM, "--stiffness", "300", "--out", str(gif),
        "--fps", str(FPS), "--scale", str(SCALE), "--dpi", str(DPI), "--trace",
    ]  # fmt: skip
    assert main(argv) == 0
    return run, gif


def test_frame_count_rule():
    # floor(duration fps) + 1, frames at k / fps: 0.3 s at 20 fps -> 0, 0.05, ..., 0.3
    assert frame_count(0.3, 20.0) == 7
    assert frame_count(1.0, 30.0) == 31
    assert frame_count(0.99, 30.0) == 30  # 29.7 -> 29 intervals
    assert frame_count(0.0, 30.0) == 1


def test_release_gif_has_the_frames_and_the_arm_where_the_csv_says(release, capsys):
    run, gif = release
    col = _read(run)
    modes = modal_analysis(tekweme_two_link(stiffness=300.0))
    with Image.open(gif) as im:
        _check_frames(im, col, modes)


def _misfit(data_pts, pixel_pts):
    """Largest distance [px] of a marker from ``c + s [x, -y]`` fitted on all of them.

    Equal aspect, rows downwards: the offset c (2) and the scale s (1) are fitted by
    least squares on every marker (21 here), then each must lie on its position."""
    A = np.zeros((2 * len(data_pts), 3))
    A[0::2, 0], A[1::2, 1] = 1.0, 1.0
    A[0::2, 2], A[1::2, 2] = data_pts[:, 0], -data_pts[:, 1]
    sol, *_ = np.linalg.lstsq(A, pixel_pts.ravel(), rcond=None)
    residual = (A @ sol - pixel_pts.ravel()).reshape(-1, 2)
    return float(np.max(np.hypot(*residual.T)))


def _check_frames(im, col, modes):
    n_frames = math.floor(DURATION * FPS) + 1
    assert im.n_frames == n_frames == 7
    names = ("theta_1", "theta_2", "delta_1_1", "delta_1_2", "delta_2_1", "delta_2_2")
    step = round(SAMPLE_RATE / FPS)  # frame k is CSV row step * k: no interpolation
    data_pts, pixel_pts, wrong_pts = [], [], []
    for k in range(n_frames):
        im.seek(k)
        q = np.array([col[c][step * k] for c in names])
        assert col["t"][step * k] == pytest.approx(k / FPS, abs=1e-12)
        hubs = _blobs(im, HUB_COLOR)
        tips = _blobs(im, TIP_COLOR)
        assert len(hubs) == 2
        assert len(tips) == 1
        hubs = hubs[np.argsort(hubs[:, 0])]  # hub 1 (base) left of hub 2
        data_pts += list(_joints(q, modes, SCALE))
        wrong_pts += list(_joints(q, modes, SCALE, rotation=True))
        pixel_pts += [hubs[0], hubs[1], tips[0]]
    pixel_pts = np.array(pixel_pts)
    # a centroid of an anti-aliased, palette-quantised marker is good to ~0.5 px (the
    # measured worst case 0.7 px); a drawing by another tip matrix is 10s of px off
    assert _misfit(np.array(data_pts), pixel_pts) < 1.0
    assert _misfit(np.array(wrong_pts), pixel_pts) > 5.0
    # the drawn tip moves over 100 px between frames: the check has teeth
    tip_px = pixel_pts[2::3]
    assert np.ptp(tip_px[:, 1]) > 100.0
    # the tip column of the CSV is the same tip at scale 1 (same kinematics)
    r1 = _joints(np.array([col[c][0] for c in names]), modes, 1.0)
    np.testing.assert_allclose(r1[-1], [col["tip_x"][0], col["tip_y"][0]], rtol=1e-8)


def test_solution_animate_pixel_matches_frames(tmp_path):
    from flexarm.dynamics import assemble_model
    from flexarm.simulation import simulate

    model = assemble_model(tekweme_two_link(stiffness=300.0), damping="paper")
    sol = simulate(model, 0.1, scenario="paper", shafts="held", sample_rate=100)
    anim = sol.animate(tmp_path / "a.gif", fps=20.0, scale=30.0, dpi=DPI)
    assert anim.n_frames == 3  # floor(0.1 * 20) + 1
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == 3
        assert im.size == anim.size
        for k in range(3):
            im.seek(k)
            q = sol.q[:, 5 * k]  # t = 0.05 k
            want = anim.pixel(_joints(q, model.modes, 30.0)[-1])
            np.testing.assert_allclose(_blobs(im, TIP_COLOR)[0], want, atol=1.0)
    html = anim.to_jshtml()
    assert html.count("frames[") >= 3
    assert "<script" in html


def test_mp4_without_ffmpeg_warns_and_writes_the_gif(
    release, tmp_path, monkeypatch, capsys
):
    run, _ = release
    monkeypatch.setattr(shutil, "which", lambda name: None)
    out = tmp_path / "arm.mp4"
    argv = ["animate", str(run), "--arm", ARM, "--stiffness", "300", "--out", str(out),
            "--fps", "10", "--dpi", "40"]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert err.startswith("flexarm: warning: ffmpeg is not found")
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()
    with Image.open(tmp_path / "arm.gif") as im:
        assert im.n_frames == frame_count(DURATION, 10.0)


def _error(argv, capsys):
    status = main(argv)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith("flexarm: error: ")
    return status, err


def test_bad_inputs_are_one_line_and_exit_2(release, tmp_path, capsys):
    run, _ = release
    gif = str(tmp_path / "x.gif")
    # the modes of the arm are not the run's
    status, err = _error(
        ["animate", str(run), "--arm", ARM, "--modes", "3", "--out", gif], capsys
    )
    assert status == 2
    assert "modes [3, 3]" in err
    # the stiffness of the arm file (150) is not the run's (300, its .meta.json)
    status, err = _error(["animate", str(run), "--arm", ARM, "--out", gif], capsys)
    assert status == 2
    assert "sigma = [300, 300]" in err
    # a CSV without modal coordinates
    col = _read(run)
    bare = tmp_path / "bare.csv"
    with bare.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "theta_1", "theta_2"])
        w.writerows(zip(col["t"], col["theta_1"], col["theta_2"], strict=True))
    status, err = _error(["animate", str(bare), "--arm", ARM, "--out", gif], capsys)
    assert status == 2
    assert "no modal coordinates" in err
    # an unknown output type
    status, err = _error(
        ["animate", str(run), "--arm", ARM, "--out", str(tmp_path / "x.png")], capsys
    )
    assert status == 2
    assert "`--out` must end in .gif, .mp4, .html" in err
    status, err = _error(
        ["animate", str(run), "--arm", ARM, "--out", gif, "--fps", "0"], capsys
    )
    assert status == 2
    assert "`--fps`" in err
    meta = json.loads((run.with_name("run.meta.json")).read_text())
    assert meta["stiffness"] == [300.0, 300.0]
