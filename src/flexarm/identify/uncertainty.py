"""Uncertainty of a least-squares fit: Jacobian covariance and profile intervals.

With weighted residuals ``r_k = (y_k - f_k(x)) / w_k`` (``w_k`` the measurement's
standard deviation, or 1 when none is given) and ``cost = sum r_k^2``:

* **known noise** (``std_hz`` given): ``cov(x) = (J^T W J)^-1``, ``W = 1 / std^2``,
  not rescaled by the residual; the 95 % interval is ``x +- 1.96 sd`` and its
  profile form ``{x_i : P(x_i) <= cost_min + 3.84}``, 3.84 the 95 % point of
  chi-square with one degree of freedom;
* **unknown noise**: ``cov(x) = (J^T J)^-1 s^2`` with ``s^2 = cost / (m - p)``, and
  the Student-t point ``t_{0.975, m-p}`` in place of 1.96 (its square in place of
  3.84, times ``s^2``) — so a model error, which leaves a residual, widens the
  interval instead of hiding in it.

``P(x_i)`` is the profile of the cost: its minimum over the other parameters with
``x_i`` fixed. It replaces the Jacobian's symmetric interval where that interval
leaves the parameter's bounds (a coupling stiffer than the data can tell from a
clamp, a damping indistinguishable from none), and then decides whether a bound is
inside the 95 % region.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, least_squares
from scipy.stats import norm
from scipy.stats import t as student_t

from flexarm._typing import FloatArray

__all__ = ["Interval", "NoiseModel", "jacobian", "noise_model", "profile_interval"]

#: Jacobian columns below this fraction of the largest scale are "no effect".
NULL_COLUMN = 1e-8


@dataclass(frozen=True)
class NoiseModel:
    """How intervals are scaled.

    Attributes
    ----------
    weighted : bool
        The measurement gave standard deviations (known noise).
    dof : int
        Degrees of freedom ``m - p``.
    variance : float
        ``s^2``: 1 with known noise, ``cost / (m - p)`` otherwise (NaN when
        ``m = p``: no residual is left to estimate it).
    quantile : float
        1.96, or ``t_{0.975, m-p}``.
    """

    weighted: bool
    dof: int
    variance: float
    quantile: float

    @property
    def threshold(self) -> float:
        """Rise of the cost that bounds the 95 % profile interval."""
        return self.quantile**2 * self.variance


def noise_model(weighted: bool, cost: float, m: int, p: int) -> NoiseModel:
    """The :class:`NoiseModel` of a fit with ``m`` data and ``p`` parameters."""
    dof = m - p
    if weighted:
        return NoiseModel(True, dof, 1.0, float(norm.ppf(0.975)))
    if dof <= 0:
        return NoiseModel(False, dof, math.nan, math.nan)
    return NoiseModel(False, dof, cost / dof, float(student_t.ppf(0.975, dof)))


def jacobian(
    fun: Callable[[FloatArray], FloatArray],
    x: FloatArray,
    bounds: tuple[FloatArray, FloatArray],
    step: float,
    f0: FloatArray | None = None,
) -> FloatArray:
    """``d fun / d x`` at ``x`` by central differences, one-sided at a bound.

    Parameters
    ----------
    fun : callable
        ``x (p,) -> r (m,)``.
    x : ndarray, shape (p,)
        The point (internal variables).
    bounds : (lo, hi)
        Arrays of shape (p,).
    step : float
        The step in ``x`` (the internal variables are of order 1).

    Returns
    -------
    ndarray, shape (m, p)
    """
    lo, hi = bounds
    f0 = fun(x) if f0 is None else f0
    J = np.zeros((f0.size, x.size))
    for i in range(x.size):
        h = step * max(1.0, abs(x[i]))
        e = np.zeros(x.size)
        e[i] = h
        if x[i] - h >= lo[i] and x[i] + h <= hi[i]:
            J[:, i] = (fun(x + e) - fun(x - e)) / (2 * h)
        elif x[i] + 2 * h <= hi[i]:  # at the lower bound: forward, second order
            J[:, i] = (-3 * f0 + 4 * fun(x + e) - fun(x + 2 * e)) / (2 * h)
        else:  # at the upper bound: backward
            J[:, i] = (3 * f0 - 4 * fun(x - e) + fun(x - 2 * e)) / (2 * h)
    return J


def null_columns(J: FloatArray, scale: float) -> np.ndarray:
    """Columns of ``J`` with no effect: norm <= NULL_COLUMN x the largest norm or
    ``scale`` (the weighted data's norm), whichever is larger."""
    norms = np.linalg.norm(J, axis=0)
    ref = max(float(norms.max(initial=0.0)), scale)
    return norms <= NULL_COLUMN * ref


@dataclass(frozen=True)
class Interval:
    """A 95 % interval of one internal variable.

    Attributes
    ----------
    lo, hi : float
        Its ends (internal variable).
    lo_open, hi_open : bool
        Whether the end is the parameter's bound, reached inside the 95 % region
        (the data do not exclude it).
    """

    lo: float
    hi: float
    lo_open: bool
    hi_open: bool


def profile_interval(
    cost: Callable[[FloatArray], float],
    x_hat: FloatArray,
    i: int,
    bounds: tuple[FloatArray, FloatArray],
    threshold: float,
    cost_min: float,
    residuals: Callable[[FloatArray], FloatArray],
    finite_hi: float = 1e6,
) -> Interval:
    """The profile-likelihood interval of ``x_i`` (module docstring).

    Parameters
    ----------
    cost : callable
        ``x -> sum r^2``.
    x_hat : ndarray, shape (p,)
        The optimum.
    i : int
        The variable profiled.
    bounds : (lo, hi)
        Bounds of every variable.
    threshold : float
        The rise of the cost that ends the interval.
    cost_min : float
        The cost at ``x_hat``.
    residuals : callable
        ``x -> r`` (the other variables are re-fitted at each profile point).
    finite_hi : float
        Where to stop the search of an unbounded variable (``zeta``).
    """
    lo_b, hi_b = bounds
    others = [k for k in range(x_hat.size) if k != i]
    level = cost_min + threshold

    def prof(b: float) -> float:
        if not others:
            x = x_hat.copy()
            x[i] = b
            return cost(x)

        def sub(z: FloatArray) -> FloatArray:
            x = x_hat.copy()
            x[others] = z
            x[i] = b
            return residuals(x)

        fit = least_squares(
            sub,
            x_hat[others],
            bounds=(lo_b[others], hi_b[others]),
            method="trf",
            xtol=1e-10,
            ftol=1e-12,
            gtol=1e-12,
            max_nfev=50,
        )
        return float(2.0 * fit.cost)

    def side(end: float) -> tuple[float, bool]:
        if not math.isfinite(end):
            end = finite_hi
        if prof(end) - level <= 0.0:
            return end, True
        x0 = float(x_hat[i])
        return float(brentq(lambda b: prof(b) - level, x0, end, xtol=1e-7)), False

    lo, lo_open = side(float(lo_b[i]))
    hi, hi_open = side(float(hi_b[i]))
    return Interval(lo, hi, lo_open, hi_open)
