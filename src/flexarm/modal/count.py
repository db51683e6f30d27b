"""Wittrick–Williams count of the natural frequencies of one link below a trial one.

The number of roots ``Omega_k = beta_k l`` below a trial ``Omega`` (MODEL.md §2; the
groups ``s, mu, j, c`` as in :mod:`flexarm.modal.basis`) is counted exactly: ``J0``
(clamped–clamped roots of the bare beam below ``Omega``) plus the number of negative
eigenvalues of the dynamic stiffness of the restrained link (spring at the base, rigid
tip body), minus one at ``s = 0`` for the rigid rotation at ``Omega = 0`` (which
MODEL.md §2 excludes from the modes). Next to a root the smallest eigenvalue of that
matrix drowns in round-off (worst where a clamped–clamped pole lies within
``~e^-Omega`` of the root, as for high modes); its sign is then restored from the
determinant identity ``det D = F(Omega) (1 + s/Omega) / den`` with ``F`` the bounded
frequency function of :mod:`flexarm.modal.basis` and ``den = (1 - cos cosh) / cosh``,
both accurate to round-off. The kernels are compiled with numba (cached).

References
----------
W. H. Wittrick and F. W. Williams, "A general algorithm for computing natural
frequencies of elastic structures", Q. J. Mech. Appl. Math. 24 (1971) 263–284.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flexarm._jit import kernel
from flexarm._validate import positive
from flexarm.exceptions import ModalAnalysisError
from flexarm.modal._args import forwards, shared_doc
from flexarm.modal.basis import (
    _SMALL,
    _fast_bound,
    _fast_function,
    _krylov_f,
    _small_function,
    _trig,
    checked_groups,
)

__all__ = ["count_roots_below"]

#: Status of a count taken exactly on a pole of the dynamic stiffness.
_POLE = -1000


@kernel
def _negative_pivots(d: np.ndarray, n: int, det_sign: int) -> int:  # pragma: no cover
    """Negative eigenvalues of the symmetric ``d[:n, :n]`` (n <= 3), by LDL^T.

    Bunch–Parlett pivoting (1x1 pivot on the largest diagonal when it dominates the
    largest off-diagonal by ``alpha``, else an indefinite 2x2 block). If
    ``det_sign`` (+1/-1, an accurate sign of ``det d`` from elsewhere) contradicts the
    product of the pivots, the smallest 1x1 pivot — the eigenvalue drowned in
    round-off next to a root — takes the sign that restores it, as does a pivot
    that cancelled to exactly zero (``det_sign = 0``: no check).
    """
    alpha = (1.0 + math.sqrt(17.0)) / 8.0
    active = np.ones(3, dtype=np.bool_)
    for i in range(n, 3):
        active[i] = False
    left = n
    neg = 0
    parity = 1  # product of the signs of the nonzero pivots
    zeros = 0
    min_abs = math.inf
    min_sign = 0
    while left > 0:
        kk = -1
        for i in range(3):
            if active[i] and (kk < 0 or abs(d[i, i]) > abs(d[kk, kk])):
                kk = i
        p, q, omax = -1, -1, 0.0
        for i in range(3):
            for t in range(i + 1, 3):
                if active[i] and active[t] and abs(d[i, t]) > omax:
                    p, q, omax = i, t, abs(d[i, t])
        if left == 1 or abs(d[kk, kk]) >= alpha * omax:
            piv = d[kk, kk]
            if piv < 0.0:
                neg += 1
                parity = -parity
            elif piv == 0.0:
                zeros += 1
            if piv != 0.0 and abs(piv) < min_abs:
                min_abs = abs(piv)
                min_sign = -1 if piv < 0.0 else 1
            active[kk] = False
            left -= 1
            if piv != 0.0:
                for i in range(3):
                    for t in range(3):
                        if active[i] and active[t]:
                            d[i, t] -= d[i, kk] * d[kk, t] / piv
        else:
            a, b, e = d[p, p], d[p, q], d[q, q]
            det = a * e - b * b  # < 0: the block is indefinite
            neg += 1
            parity = -parity
            active[p] = False
            active[q] = False
            left -= 2
            for i in range(3):
                for t in range(3):
                    if active[i] and active[t]:
                        x_i, y_i = d[i, p], d[i, q]
                        x_t, y_t = d[p, t], d[q, t]
                        d[i, t] -= (e * x_i * x_t - b * (x_i * y_t + y_i * x_t)
                                    + a * y_i * y_t) / det  # fmt: skip
    if det_sign != 0:
        if zeros == 1:  # an exactly cancelled pivot takes the sign det requires
            if parity != det_sign:
                neg += 1
        elif zeros == 0 and parity != det_sign and min_sign != 0:
            neg += -1 if min_sign < 0 else 1
    return neg


@kernel
def _restrained_count(
    s: float,
    d_tt: float,
    d_tv: float,
    d_tT: float,
    d_vv: float,
    d_vT: float,
    d_TT: float,
    det_sign: int,
) -> int:  # pragma: no cover - compiled
    """Negative eigenvalues of the restrained link's dynamic stiffness, less the
    rigid rotation at ``s = 0``.

    The symmetric 3x3 on (theta0, vL, thetaL); for ``s = inf`` the 2x2 on
    (vL, thetaL) (``d_tt``, ``d_tv``, ``d_tT`` unused). ``det_sign`` as in
    :func:`_negative_pivots`.
    """
    d = np.zeros((3, 3))
    if math.isinf(s):
        d[0, 0], d[0, 1], d[1, 0], d[1, 1] = d_vv, d_vT, d_vT, d_TT
        n = _negative_pivots(d, 2, det_sign)
    else:
        d[0, 0], d[1, 1], d[2, 2] = d_tt, d_vv, d_TT
        d[0, 1] = d[1, 0] = d_tv
        d[0, 2] = d[2, 0] = d_tT
        d[1, 2] = d[2, 1] = d_vT
        n = _negative_pivots(d, 3, det_sign)
    if s == 0.0:
        n -= 1
    return n


@kernel
def _count_small(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> int:  # pragma: no cover - compiled
    """Wittrick–Williams count for ``Omega < 1`` (Krylov–Duncan basis, ``F A^-1``).

    A base inertia ``jh`` is a lumped inertia on the base rotation: its dynamic
    stiffness ``-Omega^4 jh`` joins the spring's ``s`` on theta0 (no clamped-member
    modes of its own, so ``J0`` is unchanged).
    """
    w4 = omega**4
    f = _krylov_f(omega)
    # nodal displacements (v0, theta0, vL, thetaL) of the four functions, then invert
    a = np.zeros((4, 8))
    a[0, 0] = 1.0
    a[1, 1] = 1.0
    a[2, 0], a[2, 1], a[2, 2], a[2, 3] = f[0], f[1], f[2], f[3]
    a[3, 0], a[3, 1], a[3, 2], a[3, 3] = w4 * f[3], f[0], f[1], f[2]
    for r in range(4):
        a[r, 4 + r] = 1.0
    for k in range(4):
        p = k
        for r in range(k + 1, 4):
            if abs(a[r, k]) > abs(a[p, k]):
                p = r
        if a[p, k] == 0.0:
            return _POLE
        for col in range(8):
            tmp = a[k, col]
            a[k, col] = a[p, col]
            a[p, col] = tmp
        piv = a[k, k]
        for col in range(8):
            a[k, col] /= piv
        for r in range(4):
            if r != k:
                fac = a[r, k]
                for col in range(8):
                    a[r, col] -= fac * a[k, col]
    # nodal forces: phi3(0), -phi2(0), -phi3(1), phi2(1)
    g = np.zeros((4, 4))
    g[0, 3] = 1.0
    g[1, 2] = -1.0
    g[2, 0], g[2, 1], g[2, 2], g[2, 3] = -w4 * f[1], -w4 * f[2], -w4 * f[3], -f[0]
    g[3, 0], g[3, 1], g[3, 2], g[3, 3] = w4 * f[2], w4 * f[3], f[0], f[1]
    kel = np.zeros((4, 4))
    for r in range(4):
        for q in range(4):
            acc = 0.0
            for m in range(4):
                acc += g[r, m] * a[m, 4 + q]
            kel[r, q] = acc
    k_tt = kel[1, 1]
    k_tv = 0.5 * (kel[1, 2] + kel[2, 1])
    k_tT = 0.5 * (kel[1, 3] + kel[3, 1])
    k_vv = kel[2, 2] - w4 * mu
    k_vT = 0.5 * (kel[2, 3] + kel[3, 2]) - w4 * c
    k_TT = kel[3, 3] - w4 * j
    # det of this matrix has the sign of -_small_function (no pole below Omega = 1),
    # which is accurate even where s and Omega^4 are tiny
    f_bc = _small_function(omega, s, mu, j, c, jh)
    det_sign = 0 if f_bc == 0.0 else (-1 if f_bc > 0.0 else 1)
    # J0 = 0 below pi
    return _restrained_count(
        s, (k_tt + s) - w4 * jh, k_tv, k_tT, k_vv, k_vT, k_TT, det_sign
    )


@kernel
def _count_large(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> int:  # pragma: no cover - compiled
    """Wittrick–Williams count for ``Omega >= 1``; ``_POLE`` if exactly at a pole.

    The dynamic stiffness on (theta0, vL, thetaL) is taken in congruent form:
    rotations scaled by ``1/Omega``, the matrix by ``1/Omega^3`` (inertia unchanged).
    The beam part is the classical dynamic stiffness with numerator and denominator
    divided by ``cosh Omega``, so only ``cos, sin, tanh, sech`` appear.
    """
    cw, sw, th, sh = _trig(omega)
    den = sh - cw  # (1 - cos cosh) / cosh: its sign also gives J0
    if den == 0.0:
        return _POLE
    i = math.floor(omega / math.pi)
    sg = 1 if den > 0.0 else -1
    par = 1 if i % 2 == 0 else -1
    j0 = 0 if i == 0 else i - (1 - par * sg) // 2
    k_tt = (sw - cw * th) / den
    k_tv = -(1.0 - cw * sh) / den
    k_tT = (th - sw * sh) / den
    k_vv = (cw * th + sw) / den - omega * mu
    k_vT = -sw * th / den - omega * omega * c
    k_TT = k_tt - omega**3 * j
    # det of this matrix is F(Omega) (s / Omega + 1) / den with F the bounded
    # frequency function: its sign is known accurately even next to a pole. A base
    # inertia adds -Omega^3 jh on theta0 (congruent form); the identity holds with
    # s -> s - Omega^4 jh and a positive factor, so the sign rule is unchanged.
    f = _fast_function(omega, s, mu, j, c, jh)
    if abs(f) <= _fast_bound(omega, s, mu, j, c, jh):
        det_sign = 0  # drowned in round-off: trust the pivots
    else:
        det_sign = 1 if (f > 0.0) == (den > 0.0) else -1
    return j0 + _restrained_count(
        s, (k_tt + s / omega) - omega**3 * jh, k_tv, k_tT, k_vv, k_vT, k_TT, det_sign
    )


@kernel
def _count_nb(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> int:  # pragma: no cover - compiled
    """Wittrick–Williams count below ``omega``; steps off an exact pole."""
    for _ in range(4):
        if omega >= _SMALL:
            n = _count_large(omega, s, mu, j, c, jh)
        else:
            n = _count_small(omega, s, mu, j, c, jh)
        if n != _POLE:
            return n
        omega = np.nextafter(omega, np.inf)
    return _POLE


@forwards(checked_groups)
@shared_doc
def count_roots_below(omega: float, *args: Any, **kwargs: Any) -> int:
    """Number of natural frequencies ``Omega_k < omega`` (Wittrick–Williams).

    Parameters
    ----------
    omega : float
        Trial ``Omega = beta l`` [-], > 0.
    %(groups)s
    %(jh)s

    Returns
    -------
    int
        The count, rigid rotation at ``s = 0`` excluded. It is exact except within
        round-off of a root.

    Raises
    ------
    ParameterError
        Bad groups or ``omega`` not positive and finite.
    """
    groups = checked_groups(*args, **kwargs)
    omega = positive("omega", omega)
    n = int(_count_nb(omega, *groups))
    if n == _POLE:  # pragma: no cover - four singular floats in a row
        raise ModalAnalysisError(f"dynamic stiffness singular at Omega={omega!r}")
    return n
