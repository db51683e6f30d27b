"""The map figures: what they draw is the data handed in, the ends where they belong.

References: the arrays passed in (the figures must show them unchanged); the hinge
strip shows the limit s -> 0+ of mode k, which is hinged mode k-1 and 0 for mode 1
(MODEL.md §2: the rigid rotation is not listed at s = 0), built here by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from flexarm.exceptions import ParameterError
from flexarm.plotting.dimensionless import plot_beta_l_map, plot_frequency_ratio

S = np.array([0.0, 0.1, 1.0, 10.0, math.inf])
MU = np.array([0.0, 0.5, 1.0])


def _values() -> np.ndarray:
    # any increasing-in-s table will do: 10 k + log-ish ramp, hinge row distinct
    ramp = np.array([5.0, 1.0, 2.0, 3.0, 4.0])
    return ramp[:, None, None] + 10.0 * np.arange(3)[None, None, :] + MU[None, :, None]


def test_beta_l_map_draws_the_data_and_the_exact_ends(tmp_path):
    values = _values()
    path = tmp_path / "map.png"
    fig = plot_beta_l_map(S, MU, values, path=path, title="t")
    assert isinstance(fig, Figure)
    assert path.stat().st_size > 5000
    axes = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(axes) == 9  # three per mode: hinge strip, contours, clamp strip
    for k in range(3):
        hinge, main, clamp = axes[3 * k : 3 * k + 3]
        np.testing.assert_allclose(main.get_xlim(), [-1.0, 1.0])  # log10 0.1 .. 10
        want_hinge = np.zeros(3) if k == 0 else values[0, :, k - 1]
        np.testing.assert_allclose(hinge.collections[0].get_array().ravel(), want_hinge)
        np.testing.assert_allclose(
            clamp.collections[0].get_array().ravel(), values[-1, :, k]
        )
        assert "hinge" in hinge.get_xticklabels()[0].get_text()
        assert "∞" in clamp.get_xticklabels()[0].get_text()


def test_beta_l_map_without_ends_hides_the_strips():
    fig = plot_beta_l_map(S[1:-1], MU, _values()[1:-1, :, :1])
    hinge, _, clamp = (a for a in fig.axes if a.get_label() != "<colorbar>")
    assert not hinge.axison
    assert not clamp.axison


def test_frequency_ratio_draws_the_data():
    ratio = np.stack([_values()[:, 0, :], 1.0 / _values()[:, 0, :]])
    fig = plot_frequency_ratio(S, ratio, drives=("held", "free"))
    axes = fig.axes
    assert len(axes) == 6
    for d in range(2):
        hinge, main, clamp = axes[3 * d : 3 * d + 3]
        assert main.get_xscale() == "log"
        assert main.get_yscale() == "log"
        curves = [ln for ln in main.get_lines() if len(ln.get_xdata()) == 3]
        for k, ln in enumerate(curves):
            np.testing.assert_allclose(ln.get_ydata(), ratio[d, 1:-1, k])
        np.testing.assert_allclose(
            [ln.get_ydata()[0] for ln in hinge.get_lines()], ratio[d, 0]
        )
        np.testing.assert_allclose(
            [ln.get_ydata()[0] for ln in clamp.get_lines()], ratio[d, -1]
        )


@pytest.mark.parametrize(
    ("s", "mu", "shape", "field"),
    [
        (S[::-1], MU, (5, 3, 2), "s"),
        (np.array([0.0, 1.0, math.inf]), MU, (3, 3, 2), "s"),  # one inner value
        (S, MU[::-1], (5, 3, 2), "mu"),
        (S, MU, (5, 2, 2), "beta_l"),
    ],
)
def test_beta_l_map_bad_input(s, mu, shape, field):
    with pytest.raises(ParameterError, match=rf"`{field}`"):
        plot_beta_l_map(s, mu, np.ones(shape))


def test_frequency_ratio_bad_shape():
    with pytest.raises(ParameterError, match="`ratio`"):
        plot_frequency_ratio(S, np.ones((1, 5, 2)), drives=("held", "free"))
