"""Dimensionless link frequencies ``Omega = beta l`` over the coupling stiffness ``s``.

``Omega`` depends only on ``s = sigma l / EI``, ``mu = M_L / (rho l)``,
``j = J_L / (rho l^3)`` and ``c = MD / (rho l^2)`` (MODEL.md §2, the paper's future
work). Along ``s`` from 0 (hinge) to ``inf`` (clamp) every ``Omega_k`` rises
monotonically (a stiffer spring adds potential energy, Rayleigh) from the hinged value
to the clamped one; both ends are computed exactly, not as small or large numbers.

References
----------
MODEL.md §2; the paper's (13)–(15) and its section 5.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm._validate import rigid_body_moments
from flexarm._version import __version__
from flexarm.exceptions import ParameterError
from flexarm.io.netcdf import require_xarray, write_netcdf
from flexarm.modal._args import check_n_modes, forwards, legacy_order
from flexarm.modal.analysis import dimensionless_groups
from flexarm.modal.basis import validate_dimensionless
from flexarm.modal.roots import solve_checked, solve_frequency_equation
from flexarm.plotting.dimensionless import plot_beta_l_map, plot_dimensionless_sweep

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "BetaLMap",
    "DimensionlessSweep",
    "beta_l",
    "beta_l_map",
    "dimensionless_groups",
    "plot_dimensionless_frequencies",
    "stiffness_sweep",
]


@legacy_order("s", "mu", "j", "c", "n_modes")
def beta_l(
    s: ArrayLike,
    mu: float = 0.0,
    j: float = 0.0,
    c: float = 0.0,
    *,
    n_modes: int = 4,
) -> FloatArray:
    """``Omega_k = beta_k l`` for one or many coupling stiffnesses ``s``.

    Parameters
    ----------
    s : float or array_like, shape (n,)
        ``sigma l / EI`` [-], each in ``[0, inf]``.
    mu, j, c : float
        Tip groups ``M_L / (rho l)``, ``J_L / (rho l^3)``, ``MD / (rho l^2)`` [-].
    n_modes : int
        Number of modes, 1..30 (keyword; by position deprecated).

    Returns
    -------
    ndarray, shape (n_modes,) for a scalar ``s``, else (n, n_modes)
        Ascending in each row.

    Examples
    --------
    >>> from flexarm.modal.dimensionless import beta_l
    >>> beta_l([0.0, float("inf")], n_modes=2).round(6).tolist()
    [[3.926602, 7.068583], [1.875104, 4.694091]]
    """
    arr = np.asarray(s, dtype=float)
    if arr.ndim > 1:
        raise ParameterError(f"`s` must be a scalar or 1-D; got shape {arr.shape}")
    flat = np.atleast_1d(arr)
    out = np.vstack(
        [solve_frequency_equation(float(v), mu, j, c, n_modes=n_modes) for v in flat]
    )
    return out[0] if arr.ndim == 0 else out


@dataclass(frozen=True, kw_only=True, eq=False)
class DimensionlessSweep:
    """``Omega_k(s)`` from hinge to clamp for one tip body.

    Attributes
    ----------
    s : ndarray, shape (n,)
        Finite positive stiffness values ``sigma l / EI`` [-], ascending.
    beta_l : ndarray, shape (n, m)
        ``Omega_k(s)`` [-].
    hinged : ndarray, shape (m,)
        The exact ``s = 0`` limit.
    clamped : ndarray, shape (m,)
        The exact ``s = inf`` limit.
    mu, j, c : float
        The tip groups [-].
    """

    s: FloatArray
    beta_l: FloatArray
    hinged: FloatArray
    clamped: FloatArray
    mu: float
    j: float
    c: float

    @property
    def n_modes(self) -> int:
        """Number of modes m."""
        return int(self.hinged.shape[0])


@legacy_order("n_modes", "mu", "j", "c")
def stiffness_sweep(
    mu: float = 0.0,
    j: float = 0.0,
    c: float = 0.0,
    *,
    n_modes: int = 4,
    s_min: float = 1e-3,
    s_max: float = 1e4,
    n_points: int = 121,
) -> DimensionlessSweep:
    """``Omega_k`` on a log grid of ``s`` plus the exact hinge and clamp limits.

    Parameters
    ----------
    mu, j, c : float
        Tip groups [-] (MODEL.md §2).
    n_modes : int
        Number of modes, 1..30. Keyword: the former order
        ``stiffness_sweep(n_modes, mu, j, c)`` (an integer first argument) still
        works, deprecated.
    s_min, s_max : float
        Grid ends, ``0 < s_min < s_max < inf``.
    n_points : int
        Grid points (>= 2), log-spaced.

    Returns
    -------
    DimensionlessSweep

    Examples
    --------
    >>> sweep = stiffness_sweep(0.5, n_modes=2, n_points=5)
    >>> sweep.beta_l.shape, sweep.clamped.round(4).tolist()
    ((5, 2), [1.42, 4.1111])
    """
    _, mu, j, c = validate_dimensionless(0.0, mu, j, c)
    lo, hi = float(s_min), float(s_max)
    if not (0.0 < lo < hi < math.inf):
        raise ParameterError(
            f"`s_min`, `s_max` must satisfy 0 < s_min < s_max < inf; got {lo:g}, {hi:g}"
        )
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ParameterError(f"`n_points` must be an integer >= 2; got {n_points!r}")
    grid = np.logspace(math.log10(lo), math.log10(hi), n_points)
    return DimensionlessSweep(
        s=grid,
        beta_l=beta_l(grid, mu, j, c, n_modes=n_modes),
        hinged=solve_frequency_equation(0.0, mu, j, c, n_modes=n_modes),
        clamped=solve_frequency_equation(math.inf, mu, j, c, n_modes=n_modes),
        mu=mu,
        j=j,
        c=c,
    )


@legacy_order("n_modes", "mu", "j", "c")
@forwards(stiffness_sweep)
def plot_dimensionless_frequencies(
    *args: Any,
    sweep: DimensionlessSweep | None = None,
    path: str | Path | None = None,
    title: str | None = None,
    **kwargs: Any,
) -> Figure:
    """Plot ``Omega_k = beta_k l`` of the first modes against ``s = sigma l / EI``.

    Computes the :func:`stiffness_sweep` (unless ``sweep`` is given) and draws it with
    :func:`flexarm.plotting.dimensionless.plot_dimensionless_sweep`: the exact hinge
    limit ``s = 0`` (left; the lowest mode tends to ``Omega = 0``, the rigid rotation,
    so mode k tends to hinged mode k-1), ``s`` on a log axis (middle), and the exact
    clamp limit ``s = inf`` (right).

    Parameters
    ----------
    mu, j, c, n_modes, s_min, s_max, n_points
        As in :func:`stiffness_sweep` (ignored when ``sweep`` is given). The former
        order ``plot_dimensionless_frequencies(n_modes, mu, j, c)`` still works,
        deprecated.
    sweep : DimensionlessSweep, optional
        A precomputed :func:`stiffness_sweep`.
    path, title : optional
        As in :func:`~flexarm.plotting.dimensionless.plot_dimensionless_sweep`.

    Returns
    -------
    matplotlib.figure.Figure
        That of :func:`~flexarm.plotting.dimensionless.plot_dimensionless_sweep`.
    """
    if sweep is None:
        sweep = stiffness_sweep(*args, **kwargs)
    elif not isinstance(sweep, DimensionlessSweep):
        raise ParameterError("`sweep` must be a DimensionlessSweep")
    else:
        inspect.signature(stiffness_sweep).bind(*args, **kwargs)  # names still checked
    return plot_dimensionless_sweep(sweep, path=path, title=title)


# ------------------------------------------------------------------ the maps
#: What each coordinate of a :class:`BetaLMap` dataset is (``long_name``, definition).
_AXES = {
    "s": (
        "coupling stiffness ratio",
        "s = sigma l / EI; 0 = hinge, inf (IEEE inf) = clamp, both exact",
    ),
    "mu": ("tip mass ratio", "mu = M_L / (rho l), tip mass over link mass"),
    "j": ("tip inertia ratio", "j = J_L / (rho l^3), tip inertia about the link tip"),
    "c": (
        "tip coupling ratio",
        "c = MD / (rho l^2), first moment of the tip body along the tip tangent; "
        "a physical body has mu j >= c^2",
    ),
}

#: MODEL.md §2's convention at the hinge, stated in the dataset.
HINGE_CONVENTION = (
    "at s = 0 the zero-frequency rigid rotation phi = x is not a mode (MODEL.md §2): "
    "mode k at s = 0 is the k-th flexible hinged mode, and the limit of mode k as "
    "s -> 0+ is hinged mode k-1 (mode 1 -> 0)"
)


def _axis(name: str, value: ArrayLike, *, low: float, allow_inf: bool) -> FloatArray:
    """A 1-D strictly increasing axis of ``name``, each value in ``[low, inf)`` (or
    ``[low, inf]``)."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(
            f"`{name}` must be a number or a non-empty 1-D sequence; got shape "
            f"{np.shape(value)}"
        )
    top = math.inf if allow_inf else math.nan
    ok = (arr >= low) & ((arr < math.inf) | (arr == top))
    if not np.all(ok):
        bad = float(arr[~ok][0])
        upper = "inf]" if allow_inf else "inf)"
        raise ParameterError(f"`{name}` values must be in [{low:g}, {upper}; got {bad}")
    if np.any(np.diff(arr) <= 0.0):
        raise ParameterError(f"`{name}` values must be strictly increasing")
    return arr


@dataclass(frozen=True, kw_only=True, eq=False)
class BetaLMap:
    """``Omega_k = beta_k l`` over a product grid of the groups of MODEL.md §2.

    Attributes
    ----------
    s : ndarray, shape (n_s,)
        ``sigma l / EI`` [-], ascending, in ``[0, inf]`` (0 and inf exact).
    mu, j, c : ndarray, shapes (n_mu,), (n_j,), (n_c,)
        ``M_L / (rho l)``, ``J_L / (rho l^3)``, ``MD / (rho l^2)`` [-], ascending.
    beta_l : ndarray, shape (n_s, n_mu, n_j, n_c, n_modes)
        ``Omega_k`` [-], ascending along the last axis; NaN where the tip body is
        not physical (``mu j < c^2``). At ``s = 0`` the rigid rotation is left out
        (:data:`HINGE_CONVENTION`).
    """

    s: FloatArray
    mu: FloatArray
    j: FloatArray
    c: FloatArray
    beta_l: FloatArray

    @property
    def n_modes(self) -> int:
        """Number of modes."""
        return int(self.beta_l.shape[-1])

    @property
    def mode(self) -> np.ndarray:
        """Mode numbers ``1..n_modes``, shape (n_modes,)."""
        return np.arange(1, self.n_modes + 1)

    def to_dataset(self) -> Any:
        """The map as an ``xarray.Dataset`` (the ``sweep`` extra).

        Dimensions ``s, mu, j, c, mode`` (float64 coordinates, ``inf`` as IEEE
        inf; ``mode`` 1-based), variable ``beta_l``; the definitions and units in
        ``attrs`` of each.

        Raises
        ------
        ModuleNotFoundError
            xarray is not installed (the message names ``flexarm[sweep]``).
        """
        xr = require_xarray()
        coords: dict[str, Any] = {}
        for name, (long_name, definition) in _AXES.items():
            coords[name] = (
                name,
                np.asarray(getattr(self, name), dtype=np.float64),
                {"long_name": long_name, "definition": definition, "units": "1"},
            )
        coords["mode"] = (
            "mode",
            self.mode.astype(np.int32),
            {"long_name": "link mode number, 1 = lowest", "note": HINGE_CONVENTION},
        )
        beta_l = (
            ("s", "mu", "j", "c", "mode"),
            self.beta_l,
            {
                "long_name": "dimensionless natural frequency Omega = beta l",
                "units": "1",
                "definition": "beta^4 = rho w^2 / EI, so w = (Omega / l)^2 "
                "sqrt(EI / rho) [rad/s]; roots of the frequency equation (13)-(15)",
                "missing": "NaN where the tip body is not physical (mu j < c^2)",
            },
        )
        return xr.Dataset(
            {"beta_l": beta_l},
            coords=coords,
            attrs={
                "title": "dimensionless link frequencies beta l (MODEL.md §2)",
                "hinge_convention": HINGE_CONVENTION,
                "source": f"flexarm {__version__}",
                "references": "MODEL.md §2; Tekweme (the paper), eqs (13)-(15)",
            },
        )

    def to_netcdf(self, path: str | Path) -> Path:
        """Write :meth:`to_dataset` to ``path`` (NetCDF); return the path."""
        return write_netcdf(self.to_dataset(), path)

    def plot(
        self,
        *,
        j: float | None = None,
        c: float | None = None,
        modes: int = 3,
        path: str | Path | None = None,
        title: str | None = None,
    ) -> Figure:
        """Contours of ``Omega_k`` over ``(s, mu)`` for modes ``1..modes`` at one
        ``(j, c)`` of the grid (default the first of each); see
        :func:`flexarm.plotting.dimensionless.plot_beta_l_map`."""
        ij = _grid_index(self.j, j, "j")
        ic = _grid_index(self.c, c, "c")
        k = min(check_n_modes(modes, "modes"), self.n_modes)
        return plot_beta_l_map(
            self.s,
            self.mu,
            self.beta_l[:, :, ij, ic, :k],
            title=title
            or rf"$\beta l$ over $s$ and $\mu$ ($j$ = {self.j[ij]:g}, "
            rf"$c$ = {self.c[ic]:g})",
            path=path,
        )


def _grid_index(axis: FloatArray, value: float | None, name: str) -> int:
    if value is None:
        return 0
    hits = np.flatnonzero(axis == float(value))
    if hits.size == 0:
        raise ParameterError(
            f"`{name}` = {value!r} is not a value of the map's grid {axis.tolist()}"
        )
    return int(hits[0])


def beta_l_map(
    s: ArrayLike,
    mu: ArrayLike = 0.0,
    j: ArrayLike = 0.0,
    c: ArrayLike = 0.0,
    *,
    n_modes: int = 3,
) -> BetaLMap:
    """``Omega_k = beta_k l`` on the product grid ``s x mu x j x c`` (MODEL.md §2).

    Every point is solved as :func:`~flexarm.modal.roots.solve_frequency_equation`
    does (roots certified by the Wittrick–Williams count; ``s = 0`` and
    ``s = inf`` exact), with the groups checked once per axis, not once per point.

    Parameters
    ----------
    s : float or array_like, shape (n_s,)
        ``sigma l / EI`` [-], strictly increasing, in ``[0, inf]``.
    mu, j : float or array_like
        Tip mass ``M_L / (rho l)`` and inertia ``J_L / (rho l^3)`` ratios [-],
        finite, >= 0, strictly increasing.
    c : float or array_like
        Tip coupling ratio ``MD / (rho l^2)`` [-], finite, strictly increasing;
        points with ``mu j < c^2`` (no such rigid body) are NaN.
    n_modes : int
        Modes per point, 1..30.

    Returns
    -------
    BetaLMap
        ``beta_l`` of shape (n_s, n_mu, n_j, n_c, n_modes).

    Raises
    ------
    ParameterError
        An axis that is empty, not 1-D, out of range or not strictly increasing.

    Examples
    --------
    >>> m = beta_l_map([0.0, 1.0, float("inf")], mu=[0.0, 1.0], n_modes=2)
    >>> m.beta_l.shape
    (3, 2, 1, 1, 2)
    >>> m.beta_l[-1, :, 0, 0, 0].round(4).tolist()  # clamped: no tip mass, mu = 1
    [1.8751, 1.2479]
    """
    n = check_n_modes(n_modes)
    s_ax = _axis("s", s, low=0.0, allow_inf=True)
    mu_ax = _axis("mu", mu, low=0.0, allow_inf=False)
    j_ax = _axis("j", j, low=0.0, allow_inf=False)
    c_ax = _axis("c", c, low=-math.inf, allow_inf=False)
    out = np.full((s_ax.size, mu_ax.size, j_ax.size, c_ax.size, n), np.nan)
    for a, mu_v in enumerate(mu_ax.tolist()):
        for b, j_v in enumerate(j_ax.tolist()):
            for d, c_v in enumerate(c_ax.tolist()):
                try:
                    rigid_body_moments("c", mu_v, j_v, c_v)
                except ParameterError:
                    continue  # no such body: NaN
                for i, s_v in enumerate(s_ax.tolist()):
                    out[i, a, b, d] = solve_checked(n, s_v, mu_v, j_v, c_v)
    return BetaLMap(s=s_ax, mu=mu_ax, j=j_ax, c=c_ax, beta_l=out)
