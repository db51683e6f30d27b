"""Bases, boundary-condition rows and frequency functions of one link (MODEL.md §2).

Nondimensional beam (``EI = rho = l = 1``, ``xi = x / l``): ``phi'''' = Omega^4 phi``
on ``[0, 1]`` with ``Omega = beta l`` and the boundary conditions

    phi(0) = 0,                      phi''(0) = s phi'(0),
    phi''(1) = Omega^4 (j phi'(1) + c phi(1)),
    phi'''(1) = -Omega^4 (mu phi(1) + c phi'(1)),

where ``s = sigma l / EI``, ``mu = M_L / (rho l)``, ``j = J_L / (rho l^3)`` and
``c = MD / (rho l^2)``. Dimensional frequencies are
``w = (Omega / l)^2 sqrt(EI / rho)``.

Two bases are used.  For ``Omega >= 1`` the bounded basis of
:mod:`flexarm.modal.shapes`, ``[cos u, sin u, exp(-u), exp(u - Omega)]`` with
``u = Omega xi``, keeps full precision for high modes.  For ``Omega < 1`` that basis
degenerates (its four functions tend to the same constant), so the Krylov–Duncan
functions ``[S(u), T(u)/Omega, U(u)/Omega^2, V(u)/Omega^3]`` (which tend to
``1, xi, xi^2/2, xi^3/6``) are used, evaluated by their power series.

The frequency functions whose zeros are the roots are bounded and pole-free: for
``Omega >= 1`` the paper's ``s Delta_1 + Delta_2`` (nondimensional, erratum applied)
divided by ``cosh Omega`` and by positive weights, so that only ``cos, sin, tanh,
sech`` appear (:func:`_fast_function`); for ``Omega < 1`` the Krylov–Duncan
determinant with its ``Omega^4`` factor taken out (:func:`_small_function`). The
root count is in :mod:`flexarm.modal.count`, the roots in :mod:`flexarm.modal.roots`.
The kernels are compiled with numba (cached).

References
----------
MODEL.md §2; the paper's frequency equation (13)–(15) (see
:mod:`flexarm.modal.closed_form`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from flexarm._jit import kernel
from flexarm._typing import FloatArray
from flexarm._validate import as_float, finite, non_negative, rigid_body_moments
from flexarm.exceptions import ParameterError
from flexarm.modal._args import forwards, shared_doc

__all__ = [
    "boundary_matrix",
    "checked_groups",
    "frequency_determinant",
    "validate_base_inertia",
    "validate_dimensionless",
]

#: Below this ``Omega`` the Krylov–Duncan basis is used.
_SMALL = 1.0
_HALF_PI = 0.5 * math.pi
_KRYLOV_TERMS = 9
_EPS = 2.220446049250313e-16


# --------------------------------------------------------------------- validation
def validate_dimensionless(
    s: float, mu: float = 0.0, j: float = 0.0, c: float = 0.0
) -> tuple[float, float, float, float]:
    """Check and coerce the dimensionless groups of MODEL.md §2.

    Parameters
    ----------
    s : float
        Coupling stiffness ``sigma l / EI`` [-] in ``[0, inf]`` (``inf`` = clamped).
    mu, j : float
        Tip mass ``M_L / (rho l)`` and tip inertia ``J_L / (rho l^3)`` [-];
        finite, >= 0.
    c : float
        Tip first moment ``MD / (rho l^2)`` [-], finite, with ``mu j >= c^2``.

    Returns
    -------
    tuple of float
        ``(s, mu, j, c)`` as floats.

    Raises
    ------
    ParameterError
        NaN, out-of-range values, or a tip body with ``mu j < c^2``.
    """
    s = as_float("s", s)
    if not s >= 0.0:
        raise ParameterError(f"`s` must be in [0, inf]; got {s:g}")
    mu = non_negative("mu", mu)
    j = non_negative("j", j)
    c = finite("c", c)
    rigid_body_moments("c", mu, j, c)
    return s, mu, j, c


def validate_base_inertia(jh: object) -> float:
    """Check the base-inertia group ``jh = J_h / (rho l^3)`` [-] of the hub basis.

    Raises
    ------
    ParameterError
        NaN, negative or infinite.
    """
    return abs(non_negative("jh", jh))  # -0.0 is 0: MODEL.md §2 exactly


def checked_groups(
    s: float, mu: float = 0.0, j: float = 0.0, c: float = 0.0, *, jh: float = 0.0
) -> tuple[float, float, float, float, float]:
    """The groups ``(s, mu, j, c, jh)`` of one link, checked by
    :func:`validate_dimensionless` and :func:`validate_base_inertia`.

    Its parameters are those of the public functions of a trial ``Omega`` or of
    roots and the groups (:func:`boundary_matrix`, :func:`frequency_determinant`,
    :func:`~flexarm.modal.count.count_roots_below`,
    :func:`~flexarm.modal.analysis.normalised_coefficients`), which forward theirs
    here (:func:`~flexarm.modal._args.forwards`).
    """
    return (*validate_dimensionless(s, mu, j, c), validate_base_inertia(jh))


# ------------------------------------------------------------------------- bases
@kernel
def _krylov_f(omega: float) -> np.ndarray:  # pragma: no cover - compiled
    """``S(W), T(W)/W, U(W)/W^2, V(W)/W^3`` at ``W = omega`` by their power series."""
    w4 = omega**4
    f = np.empty(4)
    for i in range(4):
        term = 1.0
        for m in range(2, i + 1):
            term /= m
        total = term
        for k in range(1, _KRYLOV_TERMS):
            nn = 4 * k + i
            term *= w4 / ((nn - 3) * (nn - 2) * (nn - 1) * nn)
            total += term
        f[i] = total
    return f


@kernel
def _bc_rows(
    omega: float,
    s: float,
    mu: float,
    j: float,
    c: float,
    jh: float,
    small: bool,
    rows: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """The four boundary conditions as rows acting on the basis coefficients.

    ``jh = J_h / (rho l^3)`` is a rotational inertia on the base slope (the hub
    basis, docs/modal.md "Mode bases"): the base row reads
    ``phi''(0) = (s - Omega^4 jh) phi'(0)``; ``jh = 0`` is MODEL.md §2 exactly
    (same floating-point operations).

    ``small``: Krylov–Duncan basis, rows in xi-derivatives ``phi^(k)``; else the
    bounded basis, rows in u-derivatives ``psi_k = phi^(k) / Omega^k``. Row k holds
    the k-th derivative values at an end; the spring row weights ``phi''(0)`` and
    ``phi'(0)`` so that both limits of ``s`` are exact. Written into ``rows``
    (4, 4): compiled functions here return no arrays to Python.
    """
    at0 = np.zeros((4, 4))
    at1 = np.empty((4, 4))
    if small:
        w4 = omega**4
        f = _krylov_f(omega)
        for k in range(4):
            at0[k, k] = 1.0
            for i in range(4):
                # k-th derivative of basis function i: w4 * f[i - k + 4] if i < k
                at1[k, i] = f[i - k] if i >= k else w4 * f[i - k + 4]
        if math.isinf(s):
            a, b = 0.0, 1.0
        else:
            den = (1.0 + s) + w4 * jh
            a, b = 1.0 / den, (s - w4 * jh) / den
        t2, t0, t3 = w4 * j, w4 * c, w4 * mu
    else:
        e = math.exp(-omega)
        at0[0, 0], at0[0, 2], at0[0, 3] = 1.0, 1.0, e
        at0[1, 1], at0[1, 2], at0[1, 3] = 1.0, -1.0, e
        at0[2, 0], at0[2, 2], at0[2, 3] = -1.0, 1.0, e
        at0[3, 1], at0[3, 2], at0[3, 3] = -1.0, -1.0, e
        for k in range(4):
            ang = omega + k * _HALF_PI
            at1[k, 0] = math.cos(ang)
            at1[k, 1] = math.sin(ang)
            at1[k, 2] = e if k % 2 == 0 else -e
            at1[k, 3] = 1.0
        if math.isinf(s):
            a, b = 0.0, 1.0
        else:
            # Omega psi2(0) = (s - Omega^4 jh) psi1(0), divided by a positive scale
            w4h = omega**4 * jh
            den = (omega + s) + w4h
            a, b = omega / den, (s - w4h) / den
        t2, t0, t3 = omega**3 * j, omega**2 * c, omega * mu
    sc2 = 1.0 / (1.0 + t2 + abs(t0))
    sc3 = 1.0 / (1.0 + t3 + abs(t0))
    for i in range(4):
        rows[0, i] = at0[0, i]
        rows[1, i] = a * at0[2, i] - b * at0[1, i]
        rows[2, i] = sc2 * (at1[2, i] - t2 * at1[1, i] - t0 * at1[0, i])
        rows[3, i] = sc3 * (at1[3, i] + t3 * at1[0, i] + t0 * at1[1, i])


def _rows(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> list[list[float]]:
    """:func:`_bc_rows` in the bounded basis as nested lists."""
    rows = np.empty((4, 4))
    _bc_rows(float(omega), s, mu, j, c, jh, False, rows)
    return rows.tolist()


def _det4(m: list[list[float]]) -> float:
    """Determinant of a 4x4 by Gaussian elimination with partial pivoting."""
    a = [row[:] for row in m]
    det = 1.0
    for k in range(4):
        p = max(range(k, 4), key=lambda r: abs(a[r][k]))
        if a[p][k] == 0.0:
            return 0.0
        if p != k:
            a[k], a[p] = a[p], a[k]
            det = -det
        piv = a[k][k]
        det *= piv
        for r in range(k + 1, 4):
            f = a[r][k] / piv
            if f != 0.0:
                ar, ak = a[r], a[k]
                for col in range(k + 1, 4):
                    ar[col] -= f * ak[col]
    return det


@forwards(checked_groups)
@shared_doc
def boundary_matrix(omega: float, *args: Any, **kwargs: Any) -> FloatArray:
    """The 4x4 boundary-condition matrix in the bounded basis of ``LinkModes``.

    Rows (scaled to O(1) by positive factors): ``psi0(0)``,
    ``a psi2(0) - b psi1(0)`` with ``a = Omega / D``, ``b = (s - Omega^4 jh) / D``,
    ``D = Omega + s + Omega^4 jh`` (``b = 1 - a`` without base inertia),
    ``psi2(1) - Omega^3 j psi1(1) - Omega^2 c psi0(1)`` and
    ``psi3(1) + Omega mu psi0(1) + Omega^2 c psi1(1)``, ``psi_k`` being the k-th
    ``u``-derivative of ``phi``. Its null vector at a root gives the coefficients of
    the mode in the basis ``[cos u, sin u, exp(-u), exp(u - Omega)]``.

    Parameters
    ----------
    omega : float
        ``Omega = beta l`` [-], > 0.
    %(groups)s
    %(jh)s

    Returns
    -------
    ndarray, shape (4, 4)
    """
    return np.array(_rows(omega, *checked_groups(*args, **kwargs)))


@forwards(checked_groups)
def frequency_determinant(omega: float, *args: Any, **kwargs: Any) -> float:
    """Smooth, pole-free frequency function: ``det`` of :func:`boundary_matrix`.

    Its zeros for ``Omega > 0`` are exactly the natural frequencies ``Omega = beta l``
    (MODEL.md §2). Both limits ``s = 0`` and ``s = inf`` are exact. The value is
    bounded for all ``Omega`` (no ``cosh`` growth); it tends to zero as
    ``Omega -> 0`` where the basis degenerates, so use it for ``Omega >~ 0.5``.

    Parameters
    ----------
    omega, s, mu, j, c, jh : float
        As in :func:`boundary_matrix`.

    Returns
    -------
    float
    """
    return _det4(_rows(omega, *checked_groups(*args, **kwargs)))


# ------------------------------------------------------------ frequency functions
@kernel
def _trig(omega: float) -> tuple[float, float, float, float]:  # pragma: no cover
    """``cos, sin, tanh, sech`` of ``omega``, the last two from ``exp(-omega)``."""
    e = math.exp(-omega)
    return (
        math.cos(omega),
        math.sin(omega),
        (1.0 - e * e) / (1.0 + e * e),
        2.0 * e / (1.0 + e * e),
    )


@kernel
def _weights(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """Weights of ``Delta_1``, ``Delta_2`` and the positive scale of both functions.

    With base inertia the base condition is that of the spring
    ``s_e = s - Omega^4 jh`` (which may be negative): weights
    ``s_e / (s + Omega + Omega^4 jh)`` and ``Omega / (s + Omega + Omega^4 jh)``.
    """
    w2 = omega * omega
    w3 = w2 * omega
    if math.isinf(s):
        a, b = 1.0, 0.0
    else:
        w4h = w2 * w2 * jh
        den = (s + omega) + w4h
        a, b = (s - w4h) / den, omega / den
    scale = (1.0 + omega * mu + w2 * abs(c)) * (1.0 + w3 * j + w2 * abs(c))
    return a, b, scale


@kernel
def _fast_function(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> float:  # pragma: no cover - compiled
    """The frequency function for ``Omega >= 1``, scaled so that it stays bounded.

    ``det`` of the four boundary conditions in the classical basis is
    ``-2 Omega^6 (s Delta_1 + Delta_2)`` (nondimensional (14)-(15), MODEL.md erratum);
    here ``Delta_1 / cosh`` and ``Delta_2 / (Omega cosh)`` are combined with weights
    ``s / (s + Omega)`` and ``Omega / (s + Omega)`` and divided by a positive scale,
    which changes neither the roots nor their sign changes.
    """
    cw, sw, th, sh = _trig(omega)
    w2 = omega * omega
    w3 = w2 * omega
    w4 = w2 * w2
    q = (mu * j - c * c) * w4
    d1 = (
        sh
        + cw
        - mu * omega * (sw - cw * th)
        - j * w3 * (sw + cw * th)
        + q * (sh - cw)
        - 2.0 * c * w2 * sw * th
    )
    d2 = (
        cw * th
        - sw
        - 2.0 * mu * omega * sw * th
        - 2.0 * j * w3 * cw
        + q * (sw - cw * th)
        - 2.0 * c * w2 * (cw * th + sw)
    )
    a, b, scale = _weights(omega, s, mu, j, c, jh)
    return (a * d1 + b * d2) / scale


@kernel
def _fast_bound(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> float:  # pragma: no cover - compiled
    """Round-off level of :func:`_fast_function`: 8 eps times the sum of |terms|.

    Heavy tip bodies make the terms of ``Delta_{1,2}`` large and cancelling; within
    this level of zero the sign of the function carries no information.
    """
    cw, sw, th, sh = _trig(omega)
    w2 = omega * omega
    w3 = w2 * omega
    w4 = w2 * w2
    q = abs(mu * j - c * c) * w4
    m1 = (
        sh
        + abs(cw)
        + mu * omega * (abs(sw) + abs(cw) * th)
        + j * w3 * (abs(sw) + abs(cw) * th)
        + q * (sh + abs(cw))
        + 2.0 * abs(c) * w2 * abs(sw) * th
    )
    m2 = (
        abs(cw) * th
        + abs(sw)
        + 2.0 * mu * omega * abs(sw) * th
        + 2.0 * j * w3 * abs(cw)
        + q * (abs(sw) + abs(cw) * th)
        + 2.0 * abs(c) * w2 * (abs(cw) * th + abs(sw))
    )
    a, b, scale = _weights(omega, s, mu, j, c, jh)
    return 8.0 * _EPS * (a * m1 + b * m2) / scale


@kernel
def _small_function(
    omega: float, s: float, mu: float, j: float, c: float, jh: float
) -> float:  # pragma: no cover - compiled
    """Frequency function for ``Omega < 1``: the boundary determinant in the
    Krylov–Duncan basis divided by ``Omega^4``.

    Same matrix as ``_rows(..., small=True)``; its first row is ``[1, 0, 0, 0]``, so
    the determinant is the 3x3 minor of the other rows on columns 1..3. Three of
    those entries are ``O(Omega^4)``; their factor ``Omega^4`` is taken out
    analytically so that the rigid-rotation balance ``s ~ Omega^4 J`` keeps full
    relative precision however small ``s`` is.
    """
    w4 = omega**4
    f = _krylov_f(omega)
    f0, f1, f2, f3 = f[0], f[1], f[2], f[3]
    # weights of phi''(0) and -phi'(0): 1 / (1 + s) and s / (1 + s), divided by Omega^4
    if math.isinf(s):
        a, b4 = 0.0, 1.0 / w4
    else:
        # base inertia: the spring s_e = s - Omega^4 jh, scale 1 + s + Omega^4 jh
        den = (1.0 + s) + w4 * jh
        a, b4 = 1.0 / den, (s - w4 * jh) / (den * w4)
    t2, t0, t3 = w4 * j, w4 * c, w4 * mu
    sc = 1.0 / ((1.0 + t2 + abs(t0)) * (1.0 + t3 + abs(t0)))
    r2_1 = f0 - t2 * f1 - t0 * f2
    r2_2 = f1 - t2 * f2 - t0 * f3
    r3_2 = f0 + t3 * f3 + t0 * f2
    g2 = f3 - j * f0 - c * f1  # r2_0 / Omega^4
    h0 = f2 + mu * f1 + c * f0  # r3_0 / Omega^4
    h1 = f3 + mu * f2 + c * f1  # r3_1 / Omega^4
    m1 = r2_1 * r3_2 - r2_2 * w4 * h1
    m2 = g2 * r3_2 - r2_2 * h0
    return sc * (-b4 * m1 - a * m2)
