"""Roots of the frequency equation of one link: isolation on the count, polishing.

Roots ``Omega_k = beta_k l`` (MODEL.md §2; groups ``s, mu, j, c`` as in
:mod:`flexarm.modal.basis`) are bracketed by bisection on the Wittrick–Williams count
(:mod:`flexarm.modal.count`) until each interval holds exactly one, then polished by
Illinois regula falsi on the bounded, pole-free frequency function of
:mod:`flexarm.modal.basis`. A polished root is accepted only if the count confirms
it; otherwise bisection on the count continues to round-off. The kernels are
compiled with numba (cached).

References
----------
MODEL.md §2; the paper's frequency equation (13)–(15).
"""

from __future__ import annotations

import math

import numpy as np

from flexarm._jit import kernel
from flexarm._typing import FloatArray
from flexarm.exceptions import ModalAnalysisError
from flexarm.modal._args import check_n_modes, legacy_order, shared_doc
from flexarm.modal.basis import (
    _EPS,
    _SMALL,
    _fast_function,
    _small_function,
    checked_groups,
)
from flexarm.modal.count import _count_nb

__all__ = ["solve_checked", "solve_frequency_equation"]


@kernel
def _frequency_function(
    omega: float, s: float, mu: float, j: float, c: float, jh: float, small: bool
) -> float:  # pragma: no cover - compiled
    """The bounded frequency function of :mod:`flexarm.modal.basis`: the
    Krylov–Duncan determinant if ``small`` (below the basis switch at ``Omega = 1``),
    else the closed form."""
    if small:
        return _small_function(omega, s, mu, j, c, jh)
    return _fast_function(omega, s, mu, j, c, jh)


@kernel
def _illinois(
    lo: float, hi: float, s: float, mu: float, j: float, c: float, jh: float
) -> float:  # pragma: no cover - compiled
    """Root of the frequency function in (lo, hi]; NaN if it does not change sign.

    ``hi`` itself if the function vanishes there; NaN also if it vanishes at ``lo``.
    The Krylov–Duncan determinant if ``hi <= 1``, else the bounded closed form.

    Illinois regula falsi, with a bisection step whenever the bracket has not halved
    over the last three steps; stops at a bracket of a few ulps.
    """
    small = hi <= _SMALL
    fa = _frequency_function(lo, s, mu, j, c, jh, small)
    fb = _frequency_function(hi, s, mu, j, c, jh, small)
    if fb == 0.0:
        return hi
    if fa == 0.0 or (fa < 0.0) == (fb < 0.0):
        return math.nan
    a, b = lo, hi
    side = 0
    last = b - a
    for it in range(300):
        width = b - a
        if width <= 4.0 * _EPS * abs(b):
            break
        if it % 3 == 0:
            if width > 0.5 * last:
                x = 0.5 * (a + b)
            else:
                x = (a * fb - b * fa) / (fb - fa)
            last = width
        else:
            x = (a * fb - b * fa) / (fb - fa)
        if not (a < x < b):
            x = 0.5 * (a + b)
            if not (a < x < b):
                break
        fx = _frequency_function(x, s, mu, j, c, jh, small)
        if fx == 0.0:
            return x
        if (fx < 0.0) == (fa < 0.0):
            a, fa = x, fx
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = x, fx
            if side == 1:
                fa *= 0.5
            side = 1
    return a if abs(fa) < abs(fb) else b


@kernel
def _polish(
    lo: float, hi: float, clo: int, s: float, mu: float, j: float, c: float, jh: float
) -> float:  # pragma: no cover - compiled
    """The single root in (lo, hi) given ``clo`` roots below ``lo``.

    Regula falsi on the frequency function, accepted only if the count confirms it
    (``clo`` roots just below, ``clo + 1`` just above); otherwise — no sign change,
    or a function value drowned in round-off (e.g. a huge rank-one tip body) —
    bisection on the count, which stays exact.
    """
    r = _illinois(lo, hi, s, mu, j, c, jh)
    if lo < r <= hi:
        # accepted only if the count brackets it to 1e-12 (a wider check could
        # accept the wrong one of two close roots)
        below, above = r * (1.0 - 1e-12), r * (1.0 + 1e-12)
        ok_lo = below <= lo or _count_nb(below, s, mu, j, c, jh) == clo
        if ok_lo and (above >= hi or _count_nb(above, s, mu, j, c, jh) == clo + 1):
            return r
    for _ in range(2200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if _count_nb(mid, s, mu, j, c, jh) > clo:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@kernel
def _solve(
    n: int, s: float, mu: float, j: float, c: float, jh: float, out: np.ndarray
) -> int:  # pragma: no cover - compiled
    """First ``n`` roots into ``out``; status 0 ok, 1 no bracket, 2 no lowest root,
    3 too few. ``jh``: base inertia of the hub basis (0: MODEL.md §2)."""
    out[:] = np.nan
    points = [0.0]
    counts = [0]
    k = 1
    while counts[-1] < n:
        w = k * math.pi
        points.append(w)
        counts.append(_count_nb(w, s, mu, j, c, jh))
        k += 1
        if k > 4 * n + 20:
            return 1
    if counts[1] > 0:
        # roots below pi: walk down pi/2, 1, 1/2, 1/4, ... until none lies below, so
        # that no interval straddles the basis switch at Omega = 1
        low_w = [0.0]
        low_c = [0]
        low_w.pop()
        low_c.pop()
        w = 0.5 * math.pi
        found = False
        for _ in range(2100):
            cw = _count_nb(w, s, mu, j, c, jh)
            low_w.append(w)
            low_c.append(cw)
            if cw == 0:
                found = True
                break
            w = _SMALL if w > _SMALL else 0.5 * w
        if not found:
            return 2
        new_w = [0.0]
        new_c = [0]
        new_w.pop()
        new_c.pop()
        for i in range(len(low_w) - 1, -1, -1):
            new_w.append(low_w[i])
            new_c.append(low_c[i])
        for i in range(1, len(points)):
            new_w.append(points[i])
            new_c.append(counts[i])
        points, counts = new_w, new_c
    # depth-first over intervals, lowest first: each holds counts[hi] - counts[lo]
    st_lo = [0.0]
    st_hi = [0.0]
    st_clo = [0]
    st_chi = [0]
    for lst in (st_lo, st_hi):
        lst.pop()
    st_clo.pop()
    st_chi.pop()
    for i in range(len(points) - 2, -1, -1):
        if counts[i + 1] > counts[i] and counts[i] < n:
            st_lo.append(points[i])
            st_hi.append(points[i + 1])
            st_clo.append(counts[i])
            st_chi.append(counts[i + 1])
    found_n = 0
    while len(st_lo) > 0 and found_n < n:
        lo, hi = st_lo.pop(), st_hi.pop()
        clo, chi = st_clo.pop(), st_chi.pop()
        if chi - clo == 1:
            out[found_n] = _polish(lo, hi, clo, s, mu, j, c, jh)
            found_n += 1
            continue
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:  # closer than one ulp: coincident in double
            for _ in range(chi - clo):
                if found_n < n:
                    out[found_n] = mid
                    found_n += 1
            continue
        cm = min(max(_count_nb(mid, s, mu, j, c, jh), clo), chi)
        if chi > cm and cm < n:
            st_lo.append(mid)
            st_hi.append(hi)
            st_clo.append(cm)
            st_chi.append(chi)
        if cm > clo:
            st_lo.append(lo)
            st_hi.append(mid)
            st_clo.append(clo)
            st_chi.append(cm)
    if found_n < n:
        return 3
    out.sort()
    return 0


@legacy_order("n_modes", "s", "mu", "j", "c")
@shared_doc
def solve_frequency_equation(
    s: float,
    mu: float = 0.0,
    j: float = 0.0,
    c: float = 0.0,
    *,
    n_modes: int,
    jh: float = 0.0,
) -> FloatArray:
    """The first ``n_modes`` roots ``Omega_k = beta_k l`` of the frequency equation.

    None is missed and none is spurious: every root is isolated by bisection on the
    Wittrick–Williams count (:func:`~flexarm.modal.count.count_roots_below`) before it
    is polished, however close two roots lie. At ``s = 0`` the rigid rotation
    (``Omega = 0``) is left out.

    Parameters
    ----------
    s : float
        ``sigma l / EI`` [-] in ``[0, inf]``; ``0`` hinge, ``inf`` clamp (both exact).
    mu, j, c : float
        ``M_L / (rho l)``, ``J_L / (rho l^3)``, ``MD / (rho l^2)`` [-] (MODEL.md §2).
    n_modes : int
        Number of roots, 1..30 (keyword; the former order
        ``solve_frequency_equation(n_modes, s, mu, j, c)`` still works, deprecated).
    %(jh)s

    Returns
    -------
    ndarray, shape (n_modes,)
        Ascending ``Omega_k`` [-]; ``w_k = (Omega_k / l)^2 sqrt(EI / rho)``.

    Raises
    ------
    ParameterError
        Bad ``n_modes`` or groups.
    ModalAnalysisError
        The roots could not be isolated (not expected for valid input).

    Examples
    --------
    >>> from flexarm.modal.roots import solve_frequency_equation
    >>> solve_frequency_equation(float("inf"), n_modes=3).round(6).tolist()
    [1.875104, 4.694091, 7.854757]
    """
    n = check_n_modes(n_modes)
    return solve_checked(n, *checked_groups(s, mu, j, c, jh=jh))


def solve_checked(
    n: int, s: float, mu: float, j: float, c: float, jh: float = 0.0
) -> FloatArray:
    """The first ``n`` roots for groups already checked by ``validate_dimensionless``
    and ``check_n_modes`` (the loop of a grid: no per-point validation); ``jh`` the
    base inertia of the hub basis (checked by ``validate_base_inertia``).

    Raises
    ------
    ModalAnalysisError
        The roots could not be isolated.
    """
    roots = np.empty(n)
    status = _solve(n, s, mu, j, c, jh, roots)
    if status != 0:
        what = {
            1: f"could not bracket {n} roots",
            2: "could not isolate the lowest root from zero",
            3: f"found fewer than {n} roots",
        }[int(status)]
        raise ModalAnalysisError(
            f"{what} (s={s:g}, mu={mu:g}, j={j:g}, c={c:g}, jh={jh:g})"
        )
    return roots
