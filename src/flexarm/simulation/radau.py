"""Compiled implicit Radau IIA integrator (order 5, three stages), for stiff arms.

Why: a flexible arm with several modes per link is stiff. Its highest assumed modes
(hundreds of hertz to kilohertz) are damped out within milliseconds, yet an explicit
method (DOP853) must keep resolving them for the whole run. With 5 links x 5 modes
that costs ~10^5 steps for 10 s; Radau IIA is A-stable (L-stable), so its steps
follow the accuracy of the motion that is actually there (about 50-100 times fewer
evaluations). The method is Hairer & Wanner's RADAU5 (Solving ODEs II, sec. IV.8):

* the collocation system of the three stages is solved by a simplified Newton
  iteration, decoupled by the real eigen-decomposition ``T^-1 A^-1 T`` of the Radau
  IIA matrix into one real and one complex linear system of size n;
* the Jacobian is computed by forward differences of the compiled right-hand side
  and re-used across steps while the Newton iteration converges fast;
* the local error is Hairer's embedded estimate filtered through
  ``(mu_real / h - J)^-1``, in the RMS norm against ``atol + rtol max(|y|, |y_new|)``;
  the step size follows Gustafsson's predictive controller;
* samples come from the collocation polynomial of each step (continuous extension
  of order 3); the next step's Newton iteration starts from its extrapolation.

Every coefficient (``A``, its eigen-decomposition, the error weights and the
interpolation matrix) is computed here from the defining conditions of the method,
not copied; :func:`radau_coefficients` documents them. The right-hand side has the
signature of :mod:`flexarm.simulation.dop853` (``rhs(t, y, seg, data, out)``), and
the run loop, stops, samples, chunks, budgets, status codes and the divergence limit
are the shared ones of :mod:`flexarm.simulation._driver`.

References
----------
E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II: Stiff and
Differential-Algebraic Problems*, 2nd ed., Springer 1996, sec. IV.5 and IV.8.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cache
from typing import Any, NamedTuple

import numpy as np

from flexarm._typing import FloatArray
from flexarm.exceptions import ParameterError
from flexarm.simulation import _driver
from flexarm.simulation._base import RunSetup
from flexarm.simulation._driver import (  # compiled per rhs (compile_around)
    _advance,
    _initial_step,
    _rms,  # noqa: F401
    fill_reached,  # noqa: F401 (called by _advance)
)

__all__ = ["RadauCoefficients", "RadauIntegrator", "make_radau", "radau_coefficients"]

_NEWTON_MAXITER = 6
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EPS = float(np.finfo(float).eps)
# state vector layout of a run (float64)
_N_STATE = 18


class RadauCoefficients(NamedTuple):
    """Coefficients of the 3-stage Radau IIA method (order 5).

    Attributes
    ----------
    A : ndarray, shape (3, 3)
        Butcher matrix (collocation at the nodes ``c``).
    c : ndarray, shape (3,)
        Nodes ``(4 - sqrt 6) / 10, (4 + sqrt 6) / 10, 1``.
    T, TI : ndarray, shape (3, 3)
        ``TI A^-1 T = [[mu_real, 0, 0], [0, a, b], [0, -b, a]]`` with
        ``mu_complex = a - i b``.
    mu_real : float
        Real eigenvalue of ``A^-1``.
    mu_complex : complex
        ``a - i b``: the complex system is ``(mu_complex / h - J) dw = ...`` for
        ``w = W_1 + i W_2``.
    E : ndarray, shape (3,)
        Error weights: ``err = (mu_real / h - J)^-1 (f(y0) + Z^T E / h)``.
    P : ndarray, shape (3, 3)
        Interpolation: ``y(t0 + x h) = y0 + (Z^T P) [x, x^2, x^3]``.
    """

    A: FloatArray
    c: FloatArray
    T: FloatArray
    TI: FloatArray
    mu_real: float
    mu_complex: complex
    E: FloatArray
    P: FloatArray


@cache
def radau_coefficients() -> RadauCoefficients:
    """Coefficients of Radau IIA (order 5) from the method's defining conditions.

    The nodes are the zeros of ``d^2/dx^2 [x^2 (x - 1)^3]`` (Radau right points);
    ``A`` follows from the collocation conditions ``sum_j a_ij c_j^(k-1) = c_i^k / k``.
    The embedded error estimate is Hairer's (Solving ODEs II, eq. IV.8.19):
    ``y_hat - y_1 = gamma0 h f(y0) + sum (b_hat - b)_i h f(Y_i)`` with
    ``gamma0 = 1 / mu_real`` and ``b_hat`` of order 3 together with ``gamma0``.
    """
    s6 = math.sqrt(6.0)
    c = np.array([(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0])
    V = np.vander(c, 3, increasing=True)  # V[i, k] = c_i^k, k = 0..2
    A = np.asarray(
        np.linalg.solve(V.T, (c[:, None] ** np.arange(1, 4) / np.arange(1, 4)).T).T,
        dtype=np.float64,
    )
    b = A[-1].copy()  # stiffly accurate: b = last row of A
    lam, vec = np.linalg.eig(np.linalg.inv(A))
    k_real = int(np.argmin(np.abs(lam.imag)))
    k_cplx = int(np.argmax(lam.imag))  # eigenvalue a + i b, b > 0
    vr = vec[:, k_real].real
    vc = vec[:, k_cplx]
    T = np.column_stack([vr / vr[-1], vc.real, vc.imag])
    TI = np.linalg.inv(T)
    mu_real = float(lam[k_real].real)
    mu_complex = complex(lam[k_cplx].real, -lam[k_cplx].imag)
    gamma0 = 1.0 / mu_real
    # b_hat: gamma0 + sum b_hat = 1, sum b_hat c = 1/2, sum b_hat c^2 = 1/3
    b_hat = np.linalg.solve(V.T, np.array([1.0 - gamma0, 0.5, 1.0 / 3.0]))
    # h f(Y_i) = (A^-1 Z)_i, so sum (b_hat - b)_i h f(Y_i) = e . Z, e = A^-T (b_hat - b)
    e = np.linalg.solve(A.T, b_hat - b)
    E = mu_real * e
    # Z_i = sum_k Q_k c_i^k (k = 1..3)  ->  Q = Z^T P with P = (C3^-1)^T
    C3 = c[:, None] ** np.arange(1, 4)
    P = np.linalg.inv(C3).T
    return RadauCoefficients(
        A=A,
        c=c,
        T=np.ascontiguousarray(T),
        TI=np.ascontiguousarray(TI),
        mu_real=mu_real,
        mu_complex=mu_complex,
        E=E,
        P=np.ascontiguousarray(P),
    )


# ---------------------------------------------------------------- compiled parts
def _lu_factor(A, piv):  # pragma: no cover - compiled
    """LU with partial pivoting of ``A`` (n, n) in place; ``piv`` (n,) int64."""
    n = A.shape[0]
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            v = abs(A[i, k])
            if v > big:
                big = v
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
        d = A[k, k]
        if d == 0.0:
            continue
        for i in range(k + 1, n):
            A[i, k] /= d
        for i in range(k + 1, n):
            lik = A[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= lik * A[k, j]


def _lu_solve(LU, piv, b):  # pragma: no cover - compiled
    """Solve ``A x = b`` in place with the factors of :func:`_lu_factor`."""
    n = LU.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= LU[i, k] * b[k]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= LU[i, k] * b[k]
        b[i] = s / LU[i, i]


def _fd_jacobian(t, y, f, seg, data, J, ytmp, ftmp):  # pragma: no cover - compiled
    """Forward-difference Jacobian ``J[:, j] = (f(y + d e_j) - f(y)) / d``."""
    n = y.shape[0]
    sq = math.sqrt(2.220446049250313e-16)
    for k in range(n):
        ytmp[k] = y[k]
    for j in range(n):
        d = sq * max(abs(y[j]), 1e-3)
        ytmp[j] = y[j] + d
        d = ytmp[j] - y[j]  # the step actually taken
        _rhs(t, ytmp, seg, data, ftmp)
        for k in range(n):
            J[k, j] = (ftmp[k] - f[k]) / d
        ytmp[j] = y[j]


def _factor_systems(J, h, mu_r, mu_cr, mu_ci, LUr, pivr, LUc, pivc):  # pragma: no cover
    n = J.shape[0]
    ar = mu_r / h
    ac = complex(mu_cr / h, mu_ci / h)
    for a in range(n):
        for b in range(n):
            LUr[a, b] = -J[a, b]
            LUc[a, b] = -J[a, b]
        LUr[a, a] += ar
        LUc[a, a] += ac
    _lu_factor(LUr, pivr)
    _lu_factor(LUc, pivc)


def _newton(
    t, y, h, seg, data, scale, tol, LUr, pivr, LUc, pivc, T, TI, c, mu_r, mu_cr,
    mu_ci, Z, W, F, ytmp, fr, fc,
):  # pragma: no cover - compiled  # fmt: skip
    """Simplified Newton iteration of the collocation system, from ``Z`` (3, n).

    Returns ``(converged, n_iter, rate)``; ``Z`` holds the last iterate; ``rate``
    is -1 before two iterations and -2 if the right-hand side became non-finite.
    """
    n = y.shape[0]
    ar = mu_r / h
    ac = complex(mu_cr / h, mu_ci / h)
    for i in range(3):
        for k in range(n):
            W[i, k] = TI[i, 0] * Z[0, k] + TI[i, 1] * Z[1, k] + TI[i, 2] * Z[2, k]
    norm_old = -1.0
    rate = -1.0
    converged = False
    it = 0
    for it in range(_NEWTON_MAXITER):
        finite = True
        for i in range(3):
            for k in range(n):
                ytmp[k] = y[k] + Z[i, k]
            _rhs(t + c[i] * h, ytmp, seg, data, F[i])
            for k in range(n):
                if not math.isfinite(F[i, k]):
                    finite = False
        if not finite:
            rate = -2.0
            break
        for k in range(n):
            fr[k] = TI[0, 0] * F[0, k] + TI[0, 1] * F[1, k] + TI[0, 2] * F[2, k]
            fr[k] -= ar * W[0, k]
            re = TI[1, 0] * F[0, k] + TI[1, 1] * F[1, k] + TI[1, 2] * F[2, k]
            im = TI[2, 0] * F[0, k] + TI[2, 1] * F[1, k] + TI[2, 2] * F[2, k]
            fc[k] = complex(re, im) - ac * complex(W[1, k], W[2, k])
        _lu_solve(LUr, pivr, fr)
        _lu_solve(LUc, pivc, fc)
        acc = 0.0
        for k in range(n):
            s = scale[k]
            acc += (fr[k] / s) ** 2 + (fc[k].real / s) ** 2 + (fc[k].imag / s) ** 2
        dw_norm = math.sqrt(acc / (3 * n))
        if norm_old >= 0.0:
            rate = dw_norm / norm_old
        if rate >= 0.0 and (
            rate >= 1.0 or rate ** (_NEWTON_MAXITER - it) / (1.0 - rate) * dw_norm > tol
        ):
            break
        for k in range(n):
            W[0, k] += fr[k]
            W[1, k] += fc[k].real
            W[2, k] += fc[k].imag
        for i in range(3):
            for k in range(n):
                Z[i, k] = T[i, 0] * W[0, k] + T[i, 1] * W[1, k] + T[i, 2] * W[2, k]
        if dw_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dw_norm < tol):
            converged = True
            break
        norm_old = dw_norm
    return converged, it + 1, rate


def _newton_start(Z, Q, c, h, h_old, have_poly):  # pragma: no cover - compiled
    """Stage increments ``Z`` (3, n) from the last step's interpolant ``Q`` (n, 3).

    ``Z_i = u(t + c_i h) - y`` with ``u`` the previous step's collocation polynomial
    (of step ``h_old``, ending at ``y``); zero without one.
    """
    n = Z.shape[1]
    for i in range(3):
        if not have_poly:
            for k in range(n):
                Z[i, k] = 0.0
            continue
        x = 1.0 + c[i] * h / h_old
        for k in range(n):
            at_x = x * (Q[k, 0] + x * (Q[k, 1] + x * Q[k, 2]))
            Z[i, k] = at_x - (Q[k, 0] + Q[k, 1] + Q[k, 2])


def _predict_factor(h_abs, h_old, err, err_old):  # pragma: no cover - compiled
    """Gustafsson's predictive step-size factor (before the safety factor)."""
    if err_old < 0.0 or h_old <= 0.0 or err == 0.0:
        mult = 1.0
    else:
        mult = h_abs / h_old * (err_old / err) ** 0.25
    if err == 0.0:
        return _MAX_FACTOR
    return min(1.0, mult) * err**-0.25


def _radau_start(y, f, t0, t_bound, rtol, atol, h_max, first_step, data, state, J):
    """Evaluate ``f`` and the Jacobian at the start; choose the first step."""
    n = y.shape[0]
    # segment 0 as an int64, not the literal 0: numba would compile the model kernel
    # a second time for Literal[int](0) (~7 s of the first run)
    seg = np.int64(0)
    _rhs(t0, y, seg, data, f)
    if first_step > 0.0:
        h = min(first_step, h_max)
        nfev = 1
    else:
        h = _initial_step(t0, y, f, t_bound, rtol, atol, h_max, seg, data, 3)
        nfev = 2
    _fd_jacobian(t0, y, f, seg, data, J, np.empty(n), np.empty(n))
    for k in range(_N_STATE):
        state[k] = 0.0
    state[0] = t0
    state[1] = h
    state[4] = nfev + n
    state[8] = -1.0  # previous step size: none
    state[9] = -1.0  # previous error norm: none
    state[10] = 1.0  # the Jacobian is current
    state[13] = 1.0  # Jacobian evaluations


def _radau_step(
    begin, state, y, f, t_eval, out, i_stop, stops, t0, t_bound, rtol, atol, h_max,
    first_step, max_steps, y_limit, data, J, LUr, pivr, LUc, pivc, Q, T, TI, c, E, P,
    mus, y_old,
):  # pragma: no cover - compiled  # fmt: skip
    """A chunk of a run, after its start if ``begin``: the method's one compiled
    entry (:class:`~flexarm.simulation._driver.Integrator`). It advances until
    samples ``< i_stop`` are filled or the run ends or fails.

    ``state`` (float64, 18) = [t, h_abs, i_next, seg, nfev, n_accepted, n_rejected,
    status, h_old, err_old, jac_current, lu_valid, have_poly, njev, h_lu, nlu,
    t_step, h_step]; ``J``, ``LU*``, ``piv*``, ``Q`` (n, 3, the last step's
    interpolant, from ``t_step`` over ``h_step`` about ``y_old`` (n); ``h_step`` 0
    before the first step) persist between chunks. Samples before the current time
    that are still empty (a new block of output times,
    :meth:`~flexarm.simulation._driver.Integrator.run`) are filled first from that
    interpolant.
    """
    if begin:
        _radau_start(y, f, t0, t_bound, rtol, atol, h_max, first_step, data, state, J)
    n = y.shape[0]
    if state[17] != 0.0:
        i_next = int(state[2])
        while i_next < t_eval.shape[0] and t_eval[i_next] < state[0]:
            _radau_sample(out, i_next, t_eval[i_next], state[16], state[17], y_old, Q)
            i_next += 1
        state[2] = i_next
    t, h_abs, i_next, seg, nfev, n_acc, n_rej = _driver.resume(
        state, out, t_eval, i_stop, y
    )
    status = 0
    h_old = state[8]
    err_old = state[9]
    jac_current = state[10] != 0.0
    lu_valid = state[11] != 0.0
    have_poly = state[12] != 0.0
    njev = int(state[13])
    h_lu = state[14]
    nlu = int(state[15])
    t_step = state[16]
    h_step = state[17]
    mu_r, mu_cr, mu_ci = mus[0], mus[1], mus[2]
    tol = max(10.0 * 2.220446049250313e-16 / rtol, min(0.03, math.sqrt(rtol)))
    n_t = t_eval.shape[0]
    Z = np.zeros((3, n))
    W = np.empty((3, n))
    F = np.empty((3, n))
    ytmp = np.empty(n)
    ftmp = np.empty(n)
    fr = np.empty(n)
    fc = np.empty(n, np.complex128)
    y_new = np.empty(n)
    f_new = np.empty(n)
    err = np.empty(n)
    ze = np.empty(n)
    scale = np.empty(n)

    h = h_abs  # the step of the trial below
    while i_next < i_stop:
        status, t_stop, h_abs, min_step, clipped = _driver.begin_step(
            t, h_abs, h_max, n_acc + n_rej, max_steps, stops, seg
        )
        if status != 0:
            break
        if clipped:  # the predictive controller starts afresh
            h_old = -1.0
            err_old = -1.0
        rejected = False
        accepted = False
        nonfinite = False
        error_norm = 0.0
        n_iter = 0
        safety = 0.9
        rate = -1.0
        while not accepted:
            status, t_new, h = _driver.trial_step(t, h_abs, t_stop, min_step, nonfinite)
            if status != 0:
                break
            h_abs = h
            # Newton start: the previous step's collocation polynomial, extrapolated
            _newton_start(Z, Q, c, h, h_old, have_poly)
            for k in range(n):
                scale[k] = atol + abs(y[k]) * rtol
            converged = False
            while True:
                if not lu_valid or h_lu != h:
                    _factor_systems(J, h, mu_r, mu_cr, mu_ci, LUr, pivr, LUc, pivc)
                    lu_valid = True
                    h_lu = h
                    nlu += 1
                converged, n_iter, rate = _newton(
                    t, y, h, seg, data, scale, tol, LUr, pivr, LUc, pivc, T, TI, c,
                    mu_r, mu_cr, mu_ci, Z, W, F, ytmp, fr, fc,
                )  # fmt: skip
                nfev += 3 * n_iter
                if converged or jac_current:
                    break
                _fd_jacobian(t, y, f, seg, data, J, ytmp, ftmp)
                nfev += n
                njev += 1
                jac_current = True
                lu_valid = False
                _newton_start(Z, Q, c, h, h_old, have_poly)  # restart the iteration
            if not converged:
                nonfinite = rate == -2.0
                h_abs *= 0.5
                lu_valid = False
                rejected = True
                n_rej += 1
                continue
            for k in range(n):
                y_new[k] = y[k] + Z[2, k]
                ze[k] = (E[0] * Z[0, k] + E[1] * Z[1, k] + E[2] * Z[2, k]) / h
                err[k] = f[k] + ze[k]
            _lu_solve(LUr, pivr, err)
            acc = 0.0
            for k in range(n):
                scale[k] = atol + max(abs(y[k]), abs(y_new[k])) * rtol
                acc += (err[k] / scale[k]) ** 2
            error_norm = math.sqrt(acc / n)
            safety = 0.9 * (2 * _NEWTON_MAXITER + 1) / (2 * _NEWTON_MAXITER + n_iter)
            if rejected and error_norm > 1.0:
                # Hairer's second error estimate after a rejection
                for k in range(n):
                    ytmp[k] = y[k] + err[k]
                _rhs(t, ytmp, seg, data, ftmp)
                nfev += 1
                for k in range(n):
                    err[k] = ftmp[k] + ze[k]
                _lu_solve(LUr, pivr, err)
                acc = 0.0
                for k in range(n):
                    acc += (err[k] / scale[k]) ** 2
                error_norm = math.sqrt(acc / n)
            if not math.isfinite(error_norm):
                nonfinite = True
                h_abs *= _MIN_FACTOR
                lu_valid = False
                rejected = True
                n_rej += 1
            elif error_norm > 1.0:
                factor = _predict_factor(h_abs, h_old, error_norm, err_old)
                h_abs *= max(_MIN_FACTOR, safety * factor)
                lu_valid = False
                rejected = True
                n_rej += 1
            else:
                accepted = True
        if status != 0:
            break
        if _driver.exceeds(y_new, y_limit):
            status = -4
            break
        n_acc += 1
        recompute_jac = n_iter > 2 and rate > 1e-3
        factor = _predict_factor(h_abs, h_old, error_norm, err_old)
        factor = min(_MAX_FACTOR, safety * factor)
        if not recompute_jac and factor < 1.2:
            factor = 1.0
        else:
            lu_valid = False
        _rhs(t_new, y_new, seg, data, f_new)
        nfev += 1
        if not _driver.all_finite(f_new):
            status = -2
            break
        if recompute_jac:
            _fd_jacobian(t_new, y_new, f_new, seg, data, J, ytmp, ftmp)
            nfev += n
            njev += 1
            jac_current = True
        else:
            jac_current = False
        # interpolant of this step: y(t + x h) = y + Q [x, x^2, x^3]
        for k in range(n):
            for m in range(3):
                Q[k, m] = Z[0, k] * P[0, m] + Z[1, k] * P[1, m] + Z[2, k] * P[2, m]
        have_poly = True
        for k in range(n):
            y_old[k] = y[k]
        t_step = t
        h_step = h
        while i_next < n_t and t_eval[i_next] < t_new:
            _radau_sample(out, i_next, t_eval[i_next], t, h, y, Q)
            i_next += 1
        h_old = h
        err_old = error_norm
        h_abs = h * factor
        t = t_new
        i_next, seg, status, n_f = _advance(
            t, y, f, y_new, f_new, out, t_eval, i_next, stops, seg, data
        )
        if n_f:  # a new interval: its input may jump, do not extrapolate across
            nfev += n_f
            have_poly = False
        if status != 0:
            break
    _driver.store_state(
        state, t, h_abs, i_next, seg, nfev, n_acc, n_rej, status, n_t, stops[-1]
    )
    state[8] = h_old
    state[9] = err_old
    state[10] = 1.0 if jac_current else 0.0
    state[11] = 1.0 if lu_valid else 0.0
    state[12] = 1.0 if have_poly else 0.0
    state[13] = njev
    state[14] = h_lu
    state[15] = nlu
    state[16] = t_step
    state[17] = h_step


def _radau_sample(out, i, t_sample, t, h, y, Q):  # pragma: no cover - compiled
    """``out[i] = y(t_sample)`` from the collocation polynomial ``Q`` (n, 3) of the
    step ``h`` from ``(t, y)``: ``y + Q [x, x^2, x^3]``, ``x = (t_sample - t) / h``."""
    x = (t_sample - t) / h
    for k in range(y.shape[0]):
        out[i, k] = y[k] + x * (Q[k, 0] + x * (Q[k, 1] + x * Q[k, 2]))


def _rhs(t, y, seg, data, out):  # pragma: no cover - placeholder, replaced per compile
    raise NotImplementedError


class RadauIntegrator(_driver.Integrator):
    """The compiled Radau IIA integrator for one right-hand side.

    Build it with :func:`make_radau`; :meth:`run` takes the arguments of
    :meth:`flexarm.simulation._driver.Integrator.run` (``rtol`` must be at least
    ``1e-13`` here: Newton tolerance).
    """

    n_state = _N_STATE

    def __init__(self, step: Any) -> None:
        super().__init__(step)
        #: Jacobian evaluations and LU factorisations of the last run.
        self.last_njev = 0
        self.last_nlu = 0

    def _check(self, run: RunSetup) -> None:
        if run.rtol < 1e-13:
            raise ParameterError(f"`rtol` must be >= 1e-13 for Radau; got {run.rtol:g}")

    def _workspace(self, n: int) -> tuple[Any, ...]:
        # J, LU_real, piv_real, LU_complex, piv_complex, Q (persist between chunks)
        # and the coefficients
        co = radau_coefficients()
        mus = np.array([co.mu_real, co.mu_complex.real, co.mu_complex.imag])
        return (
            np.empty((n, n)), np.empty((n, n)), np.zeros(n, np.int64),
            np.empty((n, n), np.complex128), np.zeros(n, np.int64), np.zeros((n, 3)),
            co.T, co.TI, co.c, co.E, co.P, mus, np.zeros(n),
        )  # fmt: skip

    def _finish(self, state: FloatArray) -> None:
        self.last_njev = int(state[13])
        self.last_nlu = int(state[15])


_NAMESPACE = globals()
_COMPILED_NAMES = (
    "_rms", "_initial_step", "_advance", "_lu_factor", "_lu_solve", "_fd_jacobian",
    "_factor_systems", "_newton", "_newton_start", "_predict_factor", "_radau_sample",
    "_radau_start", "_radau_step",
)  # fmt: skip
# inlined into their callers (see compile_around; measured ~22 s -> ~16 s for the arm);
# inlining the LU, the Newton start and the step factor too made the step compile
# 16 -> 22.5 s (session 10: numba and LLVM grow faster than the one function)
_INLINE = (
    "_newton", "_fd_jacobian", "_initial_step", "_rms", "_advance", "_radau_sample",
    "_radau_start",
)  # fmt: skip


def make_radau(
    rhs: Callable[..., Any],
    *,
    cache: bool = False,
    depends: Sequence[str] = (),
) -> RadauIntegrator:
    """Compile the Radau IIA integrator around a jitted right-hand side.

    Parameters and caching as :func:`flexarm.simulation.dop853.make_integrator`.
    """
    integrator: RadauIntegrator = _driver.compiled_method(
        RadauIntegrator, rhs, _NAMESPACE, _COMPILED_NAMES, inline=_INLINE, cache=cache,
        depends=depends,
    )  # fmt: skip
    return integrator
