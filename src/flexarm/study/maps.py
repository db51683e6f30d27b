"""Dimensionless maps (the paper's future work): ``beta l`` and whole-arm ratios.

Two maps, each an ``xarray.Dataset`` written to NetCDF (the ``sweep`` extra):

* the link map :func:`flexarm.modal.dimensionless.beta_l_map` — ``Omega = beta l``
  over ``s = sigma l / EI`` from 0 to inf and the tip ratios ``mu, j, c``
  (MODEL.md §2);
* :func:`whole_arm_ratio` — the whole-arm frequency ratios ``f_k(sigma) / f_k(inf)``
  of an arm (default Table 1's) with every joint at ``sigma``, shafts held and free
  (MODEL.md §5: with free massless shafts the converged ratio is 1 at every
  ``sigma``; a truncated modal model shows a dependence that shrinks as modes are
  added). Each point is a :class:`flexarm.sweep.Sweep` point (its modes and model
  built once) and :func:`flexarm.analysis.whole_arm.whole_arm_modes` of it.

:func:`dimensionless_maps` computes both on default grids and writes the files and
figures of ``flexarm maps``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm._validate import mode_count
from flexarm._version import __version__
from flexarm.analysis.whole_arm import whole_arm_modes
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.io.netcdf import require_xarray, write_netcdf
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.modal.dimensionless import BetaLMap, beta_l_map
from flexarm.plotting.dimensionless import plot_frequency_ratio
from flexarm.sweep import Sweep

__all__ = [
    "DRIVES",
    "FrequencyRatioMap",
    "MapsResult",
    "default_s_grid",
    "default_sigma_grid",
    "dimensionless_maps",
    "whole_arm_ratio",
]

#: The drives of the whole-arm map (MODEL.md §5, §7).
DRIVES: tuple[str, ...] = ("held", "free")

_PATH = "joints.*.stiffness"


def default_s_grid(points: int) -> FloatArray:
    """``[0, logspace(-2, 4, points), inf]``: hinge, ``points`` log-spaced values of
    ``s = sigma l / EI`` [-] (both ends included), clamp."""
    n = _points(points)
    return np.concatenate([[0.0], np.logspace(-2.0, 4.0, n), [math.inf]])


def default_sigma_grid(points: int) -> FloatArray:
    """``[0, logspace(-1, 5, points), inf]`` [N m/rad]: for Table 1's links
    (``EI / l`` about 9.2 and 9.5 N m/rad) the same span of ``s`` as
    :func:`default_s_grid`, shifted one decade up."""
    n = _points(points)
    return np.concatenate([[0.0], np.logspace(-1.0, 5.0, n), [math.inf]])


def _points(points: object) -> int:
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points:
        raise ParameterError(f"`points` must be an integer >= 2; got {points!r}")
    if points > 2000:
        raise ParameterError(f"`points` must be at most 2000; got {points}")
    return points


@dataclass(frozen=True, kw_only=True, eq=False)
class FrequencyRatioMap:
    """Whole-arm frequencies over the coupling stiffness, and their ratio to the clamp.

    Attributes
    ----------
    arm_name : str
        The arm's name.
    modes_per_link : tuple of int
        Assumed modes kept per link.
    sigma : ndarray, shape (n,)
        Coupling stiffness of every joint [N m/rad], strictly increasing, ending at
        ``inf``.
    drives : tuple of str
        ``("held", "free")`` or a subset.
    frequency_hz : ndarray, shape (n_drives, n, K)
        Non-zero whole-arm frequencies [Hz], ascending (arm mode 1 = the lowest
        non-zero one), NaN-padded where a point has fewer.
    n_zero : ndarray of int, shape (n_drives, n)
        Zero-frequency (mechanism) modes left out of each point.
    """

    arm_name: str
    modes_per_link: tuple[int, ...]
    sigma: FloatArray
    drives: tuple[str, ...]
    frequency_hz: FloatArray
    n_zero: np.ndarray

    @property
    def frequency_ratio(self) -> FloatArray:
        """``f_k(sigma) / f_k(inf)`` [-], shape (n_drives, n, K); 1 at ``inf``."""
        return self.frequency_hz / self.frequency_hz[:, -1:, :]

    @property
    def arm_mode(self) -> np.ndarray:
        """Arm mode numbers ``1..K``."""
        return np.arange(1, self.frequency_hz.shape[2] + 1)

    def to_dataset(self) -> Any:
        """The map as an ``xarray.Dataset``: dims ``drive``, ``sigma`` (float64, inf
        as IEEE inf), ``arm_mode``; variables ``frequency_ratio`` [-],
        ``frequency_hz`` [Hz] and ``zero_frequency_modes``."""
        xr = require_xarray()
        dims = ("drive", "sigma", "arm_mode")
        return xr.Dataset(
            {
                "frequency_ratio": (
                    dims,
                    self.frequency_ratio,
                    {
                        "long_name": "whole-arm frequency ratio f_k(sigma) / f_k(inf)",
                        "units": "1",
                        "definition": "k-th non-zero whole-arm frequency at sigma over "
                        "the same at sigma = inf (clamped couplings), same drive",
                    },
                ),
                "frequency_hz": (
                    dims,
                    self.frequency_hz,
                    {
                        "long_name": "whole-arm natural frequency f_k",
                        "units": "Hz",
                        "missing": "NaN where a point has fewer non-zero modes",
                    },
                ),
                "zero_frequency_modes": (
                    ("drive", "sigma"),
                    self.n_zero.astype(np.int32),
                    {"long_name": "zero-frequency (mechanism) modes left out"},
                ),
            },
            coords={
                "drive": (
                    "drive",
                    list(self.drives),
                    {
                        "long_name": "actuator shafts: held (theta fixed) or free "
                        "(u = 0)",
                        "references": "MODEL.md §5",
                    },
                ),
                "sigma": (
                    "sigma",
                    np.asarray(self.sigma, dtype=np.float64),
                    {
                        "long_name": "coupling stiffness of every joint",
                        "units": "N m/rad",
                        "definition": "0 = hinge, inf (IEEE inf) = clamp",
                    },
                ),
                "arm_mode": (
                    "arm_mode",
                    self.arm_mode.astype(np.int32),
                    {"long_name": "whole-arm mode number, 1 = lowest non-zero"},
                ),
            },
            attrs={
                "title": f"whole-arm frequency ratios f(sigma)/f(inf): {self.arm_name}",
                "arm": self.arm_name,
                "modes_per_link": list(self.modes_per_link),
                "configuration": "fully stretched, undeformed (q = 0), undamped",
                "source": f"flexarm {__version__}",
                "references": "MODEL.md §4-6",
            },
        )

    def to_netcdf(self, path: str | Path) -> Path:
        """Write :meth:`to_dataset` to ``path`` (NetCDF); return the path."""
        return write_netcdf(self.to_dataset(), path)

    def plot(self, *, path: str | Path | None = None, title: str | None = None) -> Any:
        """:func:`flexarm.plotting.dimensionless.plot_frequency_ratio` of the map."""
        if title is None:
            m = ", ".join(str(k) for k in self.modes_per_link)
            title = f"{self.arm_name}: f(σ)/f(∞) (modes per link: {m})"
        return plot_frequency_ratio(
            self.sigma, self.frequency_ratio, drives=self.drives, path=path, title=title
        )


def whole_arm_ratio(
    arm: ArmDescription | None = None,
    sigma: ArrayLike | None = None,
    *,
    modes: int | None = None,
    drives: Sequence[str] = DRIVES,
    points: int = 25,
) -> FrequencyRatioMap:
    """Whole-arm frequencies and ``f_k(sigma) / f_k(inf)`` with every joint at sigma.

    Parameters
    ----------
    arm : ArmDescription, optional
        The arm; default Table 1's (:func:`flexarm.tekweme_two_link`).
    sigma : array_like, shape (n,), optional
        Coupling stiffnesses [N m/rad] in ``[0, inf]``, strictly increasing; ``inf``
        is appended when missing (the reference of the ratio). Default
        :func:`default_sigma_grid` of ``points``.
    modes : int, optional
        Assumed modes per link, 1..30; default the arm's own.
    drives : sequence of {"held", "free"}
        Drives to compute.
    points : int
        Log points of the default grid (ignored when ``sigma`` is given).

    Returns
    -------
    FrequencyRatioMap

    Raises
    ------
    ParameterError
        Bad arm, stiffnesses, mode count or drives.

    Examples
    --------
    >>> m = whole_arm_ratio(sigma=[300.0], drives=["held"])
    >>> m.sigma.tolist(), m.frequency_ratio[0, :, 0].round(4).tolist()
    ([300.0, inf], [0.9678, 1.0])
    """
    arm = tekweme_two_link() if arm is None else arm
    if not isinstance(arm, ArmDescription):
        raise ParameterError("`arm` must be an ArmDescription")
    if isinstance(drives, str) or not drives:
        raise ParameterError(f"`drives` must be a non-empty sequence of {DRIVES}")
    drv = tuple(str(d) for d in drives)
    if any(d not in DRIVES for d in drv) or len(set(drv)) != len(drv):
        raise ParameterError(f"`drives` must be distinct values of {DRIVES}; got {drv}")
    if sigma is None:
        grid = default_sigma_grid(points)
    else:
        grid = np.atleast_1d(np.asarray(sigma, dtype=float))
        if grid.ndim != 1 or grid.size == 0:
            raise ParameterError("`sigma` must be a non-empty 1-D sequence [N m/rad]")
        if not np.all(grid >= 0.0):  # NaN too
            raise ParameterError("`sigma` values must be in [0, inf] N m/rad")
        if np.any(np.diff(grid) <= 0.0):
            raise ParameterError("`sigma` values must be strictly increasing")
        if not math.isinf(grid[-1]):
            grid = np.append(grid, math.inf)
    sweep = Sweep(arm, {_PATH: grid.tolist()})
    if modes is not None:
        sweep = sweep.with_modes(mode_count("modes", modes))
    n_arm = sum(sweep.base.modes_per_link)
    freq = np.full((len(drv), grid.size, n_arm), np.nan)
    zeros = np.zeros((len(drv), grid.size), dtype=int)
    for i in range(grid.size):
        model = sweep.model(i, damping="none")
        for d, drive in enumerate(drv):
            res = whole_arm_modes(model, shafts=drive)
            f = res.elastic_frequencies_hz[:n_arm]
            freq[d, i, : f.size] = f
            zeros[d, i] = res.n_zero
    return FrequencyRatioMap(
        arm_name=sweep.base.name,
        modes_per_link=tuple(sweep.base.modes_per_link),
        sigma=grid,
        drives=drv,
        frequency_hz=freq,
        n_zero=zeros,
    )


@dataclass(frozen=True, kw_only=True, eq=False)
class MapsResult:
    """What :func:`dimensionless_maps` computed and wrote.

    Attributes
    ----------
    beta_l : BetaLMap
        The link map.
    ratio : FrequencyRatioMap
        The whole-arm map.
    files : dict of str to Path
        ``"beta_l"``, ``"whole_arm_ratio"`` (NetCDF), ``"beta_l_figure"``,
        ``"ratio_figure"`` (PNG) -> where they were written.
    """

    beta_l: BetaLMap
    ratio: FrequencyRatioMap
    files: dict[str, Path]

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary: files, grid sizes and the limits the maps meet."""
        m = self.beta_l
        at = {"mu": 0.0, "j": 0.0, "c": 0.0}
        limits: dict[str, Any] = {}
        idx = [np.flatnonzero(getattr(m, k) == v) for k, v in at.items()]
        if all(i.size for i in idx):
            col = m.beta_l[:, idx[0][0], idx[1][0], idx[2][0], :]
            if m.s[0] == 0.0:
                limits["hinge"] = col[0].tolist()
            if math.isinf(m.s[-1]):
                limits["clamp"] = col[-1].tolist()
        ratio = self.ratio.frequency_ratio
        return {
            "files": {k: str(v) for k, v in self.files.items()},
            "modes": m.n_modes,
            "grid": {
                "s": int(m.s.size),
                "mu": int(m.mu.size),
                "j": int(m.j.size),
                "c": int(m.c.size),
                "sigma": int(self.ratio.sigma.size),
            },
            "beta_l_limits_mu0_j0_c0": limits,
            "whole_arm": {
                "arm": self.ratio.arm_name,
                "modes_per_link": list(self.ratio.modes_per_link),
                "ratio_at_hinge": {
                    d: _json_list(ratio[k, 0]) for k, d in enumerate(self.ratio.drives)
                },
                "frequency_at_clamp_hz": {
                    d: _json_list(self.ratio.frequency_hz[k, -1])
                    for k, d in enumerate(self.ratio.drives)
                },
            },
        }


def _json_list(values: FloatArray) -> list[float | None]:
    return [None if not math.isfinite(v) else float(v) for v in values.tolist()]


def dimensionless_maps(
    out: str | Path,
    *,
    modes: int = 3,
    points: int = 41,
    mu: ArrayLike | None = None,
    j: ArrayLike = (0.0, 0.1, 0.5),
    c: ArrayLike = (0.0,),
    arm: ArmDescription | None = None,
    progress: Callable[[str], object] | None = None,
) -> MapsResult:
    """Compute both maps and write ``beta_l.nc``, ``whole_arm_ratio.nc``,
    ``beta_l.png`` and ``whole_arm_ratio.png`` into directory ``out``.

    Parameters
    ----------
    out : str or Path
        Output directory (created if missing).
    modes : int
        Modes of the link map, 1..30, and assumed modes per link of the whole arm.
    points : int
        Log points of ``s`` and of ``sigma`` (plus the exact 0 and inf), and linear
        points of ``mu`` over [0, 2]; >= 2.
    mu, j, c : array_like
        Tip ratio axes of the link map (``mu`` default ``linspace(0, 2, points)``).
    arm : ArmDescription, optional
        The whole arm; default Table 1's.
    progress : callable, optional
        Called with the name of each step as it begins (the CLI draws it on a
        terminal).

    Returns
    -------
    MapsResult
    """
    k = mode_count("modes", modes)
    n = _points(points)
    mu_ax = np.linspace(0.0, 2.0, n) if mu is None else mu
    step = progress if progress is not None else (lambda message: None)
    step("link map beta l(s, mu, j, c)")
    link = beta_l_map(default_s_grid(n), mu_ax, j, c, n_modes=k)
    step("whole-arm ratio f(sigma)/f(inf)")
    ratio = whole_arm_ratio(arm, default_sigma_grid(n), modes=k)
    step("files and figures")
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    files = {
        "beta_l": link.to_netcdf(folder / "beta_l.nc"),
        "whole_arm_ratio": ratio.to_netcdf(folder / "whole_arm_ratio.nc"),
        "beta_l_figure": folder / "beta_l.png",
        "ratio_figure": folder / "whole_arm_ratio.png",
    }
    link.plot(modes=min(k, 3), path=files["beta_l_figure"])
    ratio.plot(path=files["ratio_figure"])
    return MapsResult(beta_l=link, ratio=ratio, files=files)
