"""The dimensionless map ``Omega = beta l`` over ``s, mu, j, c`` (MODEL.md §2).

Independent references:
- pinned-free beam (hinge, no tip body): ``tan W = tanh W`` (Blevins, *Formulas for
  Natural Frequency and Mode Shape*, 1979, table 8-1, "pinned-free");
- clamped-free beam (clamp, no tip body): ``1 + cos W cosh W = 0`` (same table);
- clamped-free beam with a tip point mass ``mu = M / (rho l)``:
  ``1 + cos W cosh W + mu W (cos W sinh W - sin W cosh W) = 0`` (Laura, Pombo &
  Susemihl, "A note on the vibrations of a clamped-free beam with a mass at the free
  end", J. Sound Vib. 37 (1974) 161-168); for ``mu = 1`` the first root is 1.2479
  (their table; Blevins' cantilever with a tip mass equal to the beam's);
- pinned-free beam with a tip point mass, derived by hand for this test from
  ``phi = A sin + B sinh`` (``phi(0) = phi''(0) = 0``), ``phi''(1) = 0`` and
  ``phi'''(1) = -W^4 mu phi(1)``: ``sin cosh - cos sinh + 2 mu W sin sinh = 0``;
- for any ``(s, mu, j, c)``: the 4x4 determinant of MODEL.md §2's boundary
  conditions in the classical basis ``sin, cos, sinh, cosh`` (written out here, not
  flexarm's stable basis), its sign changes bracketed on a fine grid.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from flexarm.exceptions import ParameterError
from flexarm.io.netcdf import read_netcdf
from flexarm.modal.dimensionless import HINGE_CONVENTION, beta_l_map


def _roots(f, n: int, lo: float = 1e-3, hi: float = 12.0, step: float = 1e-3):
    """The first ``n`` sign changes of ``f`` on [lo, hi], polished by brentq."""
    x = np.arange(lo, hi, step)
    v = np.array([f(t) for t in x])
    idx = np.flatnonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[:n]
    assert idx.size == n, "the scan found too few roots"
    return np.array([brentq(f, x[i], x[i + 1], xtol=1e-15, rtol=1e-15) for i in idx])


def _classical_det(w: float, s: float, mu: float, j: float, c: float) -> float:
    """det of MODEL.md §2's conditions; phi = A sin + B cos + C sinh + D cosh of W xi.

    phi(0) = 0; phi''(0) = s phi'(0) (s = inf: phi'(0) = 0); phi''(1) = W^4 (j phi'
    + c phi); phi'''(1) = -W^4 (mu phi + c phi'); rows divided by powers of W.
    """
    sn, cs, sh, ch = math.sin(w), math.cos(w), math.sinh(w), math.cosh(w)
    r1 = [0.0, 1.0, 0.0, 1.0]
    r2 = [1.0, 0.0, 1.0, 0.0] if math.isinf(s) else [-s, -w, -s, w]
    w2, w3 = w * w, w**3
    r3 = [
        -sn - j * w3 * cs - c * w2 * sn,
        -cs + j * w3 * sn - c * w2 * cs,
        sh - j * w3 * ch - c * w2 * sh,
        ch - j * w3 * sh - c * w2 * ch,
    ]
    r4 = [
        -cs + mu * w * sn + c * w2 * cs,
        sn + mu * w * cs - c * w2 * sn,
        ch + mu * w * sh + c * w2 * ch,
        sh + mu * w * ch + c * w2 * sh,
    ]
    return float(np.linalg.det(np.array([r1, r2, r3, r4])))


def test_the_ends_meet_the_textbook_beams():
    m = beta_l_map([0.0, math.inf], mu=[0.0, 1.0], n_modes=3)
    hinge, clamp = m.beta_l[0, 0, 0, 0], m.beta_l[-1, 0, 0, 0]
    # tan = tanh written without poles: sin cosh - cos sinh = 0 (above W = 0)
    pinned = _roots(
        lambda x: math.sin(x) * math.cosh(x) - math.cos(x) * math.sinh(x), 3, lo=0.5
    )
    np.testing.assert_allclose(pinned, [3.9266, 7.0686, 10.2102], atol=5e-5)
    np.testing.assert_allclose(hinge, pinned, rtol=1e-12)
    clamped = _roots(lambda x: 1.0 + math.cos(x) * math.cosh(x), 3)
    np.testing.assert_allclose(clamped, [1.8751, 4.6941, 7.8548], atol=5e-5)
    np.testing.assert_allclose(clamp, clamped, rtol=1e-12)

    def laura(x: float, mu: float = 1.0) -> float:
        sn, cs, sh, ch = math.sin(x), math.cos(x), math.sinh(x), math.cosh(x)
        return 1.0 + cs * ch + mu * x * (cs * sh - sn * ch)

    tip_mass = _roots(laura, 3)
    assert tip_mass[0] == pytest.approx(1.2479, abs=5e-5)  # Laura et al. 1974
    np.testing.assert_allclose(m.beta_l[-1, 1, 0, 0], tip_mass, rtol=1e-12)


def test_hinge_with_a_tip_mass():
    mu = 0.5
    m = beta_l_map(0.0, mu, n_modes=3)

    def pinned_mass(x: float) -> float:
        sn, cs, sh, ch = math.sin(x), math.cos(x), math.sinh(x), math.cosh(x)
        return sn * ch - cs * sh + 2.0 * mu * x * sn * sh

    ref = _roots(pinned_mass, 3, lo=0.5)  # above W = 0, the rigid rotation
    np.testing.assert_allclose(m.beta_l[0, 0, 0, 0], ref, rtol=1e-12)


def test_the_map_converges_to_its_ends():
    # s -> inf: the clamp; s -> 0+: mode k+1 -> hinged mode k, mode 1 -> 0 (the
    # rigid rotation, which MODEL.md §2 leaves out at s = 0 exactly)
    m = beta_l_map([0.0, 1e-8, 1e8, math.inf], mu=[0.0, 1.0], j=[0.0, 0.2], n_modes=4)
    b = m.beta_l
    np.testing.assert_allclose(b[2], b[3], rtol=1e-6)
    np.testing.assert_allclose(b[1, ..., 1:], b[0, ..., :3], rtol=1e-6)
    # mode 1 at a soft spring is the rigid rotation on it: w^2 = sigma / J_0 with
    # J_0 = rho l^3 / 3 + M_L l^2 + J_L (+ 2 MD l) about the joint, so
    # Omega^4 = s / (1/3 + mu + j + 2 c) (Rayleigh with phi = x; error O(s))
    mu, j = m.mu[:, None], m.j[None, :]
    np.testing.assert_allclose(
        b[1, :, :, 0, 0], (1e-8 / (1.0 / 3.0 + mu + j)) ** 0.25, rtol=1e-6
    )


@settings(max_examples=15, deadline=None)
@given(
    s=st.one_of(st.just(0.0), st.just(math.inf), st.floats(0.05, 1e3)),
    mu=st.floats(0.0, 2.0, allow_subnormal=False),
    j=st.floats(0.0, 0.3, allow_subnormal=False),
    t=st.floats(-1.0, 1.0),
)
def test_map_points_are_the_roots_of_the_classical_determinant(s, mu, j, t):
    c = 0.9 * t * math.sqrt(mu * j)
    m = beta_l_map(s, mu, j, c, n_modes=3)
    lo = 0.05 if s == 0.0 else 1e-3  # s = 0: W = 0 (rigid rotation) is not a mode
    ref = _roots(lambda w: _classical_det(w, s, mu, j, c), 3, lo=lo)
    np.testing.assert_allclose(m.beta_l[0, 0, 0, 0], ref, rtol=1e-9)


@settings(max_examples=20, deadline=None)
@given(
    s=st.lists(st.floats(1e-3, 1e4), min_size=2, max_size=6, unique=True),
    mu=st.lists(st.floats(0.0, 3.0), min_size=2, max_size=5, unique=True),
    j=st.floats(0.0, 0.5),
)
def test_monotonic_in_s_and_mu(s, mu, j):
    # Rayleigh: a stiffer spring adds potential energy (Omega up with s), a heavier
    # tip adds kinetic energy (Omega down with mu)
    s_ax = np.array([*sorted(s), math.inf])
    mu_ax = np.array(sorted(mu))
    b = beta_l_map(s_ax, mu_ax, j, n_modes=3).beta_l[:, :, 0, 0, :]
    assert np.all(np.diff(b, axis=0) >= -1e-12 * b[1:])
    assert np.all(np.diff(b, axis=1) <= 1e-12 * b[:, 1:])


def test_unphysical_bodies_are_nan():
    m = beta_l_map([1.0], mu=[0.0, 1.0], j=[0.25], c=[0.0, 0.4], n_modes=2)
    b = m.beta_l[0, :, 0, :, 0]
    assert np.isnan(b[0, 1])  # mu j = 0 < 0.16
    assert np.isfinite(b[1, 1])  # 0.25 >= 0.16
    assert np.isfinite(b[:, 0]).all()


def test_dataset_and_netcdf_round_trip(tmp_path):
    m = beta_l_map([0.0, 2.0, math.inf], mu=[0.0, 1.0], j=[0.0, 0.1], n_modes=2)
    ds = m.to_dataset()
    assert ds["beta_l"].dims == ("s", "mu", "j", "c", "mode")
    assert ds["s"].dtype == np.float64
    assert np.isinf(ds["s"].values[-1])
    assert ds["mode"].values.tolist() == [1, 2]
    assert ds["s"].attrs["definition"].startswith("s = sigma l / EI")
    assert ds["beta_l"].attrs["units"] == "1"
    assert ds.attrs["hinge_convention"] == HINGE_CONVENTION
    back = read_netcdf(m.to_netcdf(tmp_path / "beta_l.nc"))
    np.testing.assert_array_equal(back["beta_l"].values, m.beta_l)
    np.testing.assert_array_equal(back["s"].values, m.s)
    assert back["mu"].attrs["definition"] == ds["mu"].attrs["definition"]
    sel = back["beta_l"].sel(s=math.inf, mu=0.0, j=0.0, c=0.0, mode=1)
    assert float(sel) == pytest.approx(1.8751040687, abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"s": [1.0, 0.5]}, "s"),
        ({"s": [-1.0]}, "s"),
        ({"s": []}, "s"),
        ({"s": [[1.0]]}, "s"),
        ({"s": [1.0], "mu": [math.inf]}, "mu"),
        ({"s": [1.0], "j": [-0.1]}, "j"),
        ({"s": [1.0], "c": [math.nan]}, "c"),
        ({"s": [1.0], "n_modes": 0}, "n_modes"),
    ],
)
def test_bad_input(kwargs, field):
    with pytest.raises(ParameterError, match=rf"`{field}`"):
        beta_l_map(**kwargs)
