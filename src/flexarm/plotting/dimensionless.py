"""Plot the dimensionless frequencies ``beta l`` against ``s``, hinge to clamp."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flexarm.exceptions import ParameterError
from flexarm.plotting._figure import finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_beta_l_map", "plot_dimensionless_sweep", "plot_frequency_ratio"]

_FIELDS = ("s", "beta_l", "hinged", "clamped", "mu", "j", "c")


def plot_dimensionless_sweep(
    sweep: Any, *, path: str | Path | None = None, title: str | None = None
) -> Figure:
    """Plot ``Omega_k = beta_k l`` of the first modes against ``s = sigma l / EI``.

    Three panels share the ``Omega`` axis: the exact hinge limit ``s = 0`` (left; the
    lowest mode tends to ``Omega = 0``, the rigid rotation, so mode k tends to hinged
    mode k-1), ``s`` on a log axis (middle), and the exact clamp limit ``s = inf``
    (right). Dashed lines continue each limit into the middle panel. To compute and
    plot in one call, use :func:`flexarm.plot_dimensionless_frequencies`.

    Parameters
    ----------
    sweep : DimensionlessSweep or any object with the same fields
        ``s`` (n,) ascending, ``beta_l`` (n, m), ``hinged`` (m,), ``clamped`` (m,)
        [-] and the tip groups ``mu``, ``j``, ``c`` [-] (e.g. from
        :func:`flexarm.stiffness_sweep`).
    path : str or Path, optional
        Save the figure there; the suffix picks the format (``.png``, ``.svg``, ...).
    title : str, optional
        Figure title; default names the tip groups.

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot.
    """
    from matplotlib.figure import Figure

    missing = [name for name in _FIELDS if not hasattr(sweep, name)]
    if missing:
        raise ParameterError(
            f"`sweep` must have the fields of a DimensionlessSweep; missing {missing}"
        )
    s = np.asarray(sweep.s, dtype=float)
    values = np.asarray(sweep.beta_l, dtype=float)
    hinged = np.asarray(sweep.hinged, dtype=float)
    clamped = np.asarray(sweep.clamped, dtype=float)
    m = hinged.shape[0]
    if s.ndim != 1 or values.shape != (s.shape[0], m) or clamped.shape != (m,):
        raise ParameterError(
            "`sweep` must hold s (n,), beta_l (n, m), hinged (m,) and clamped (m,); "
            f"got {s.shape}, {values.shape}, {hinged.shape}, {clamped.shape}"
        )
    hinge_limits = np.concatenate([[0.0], hinged[: m - 1]])

    fig = Figure(figsize=(7.5, 4.8), layout="constrained")
    gs = fig.add_gridspec(1, 3, width_ratios=[1.0, 9.0, 1.0], wspace=0.0)
    ax0 = fig.add_subplot(gs[0])
    ax = fig.add_subplot(gs[1], sharey=ax0)
    ax1 = fig.add_subplot(gs[2], sharey=ax0)
    colors = [f"C{k % 10}" for k in range(m)]
    for k in range(m):
        ax.semilogx(s, values[:, k], color=colors[k], label=f"mode {k + 1}")
        ax.axhline(clamped[k], color=colors[k], ls="--", lw=0.7, alpha=0.6)
        ax.axhline(hinge_limits[k], color=colors[k], ls=":", lw=0.7, alpha=0.6)
        ax0.plot([0.0], [hinge_limits[k]], "o", color=colors[k])
        ax1.plot([0.0], [clamped[k]], "s", color=colors[k])
        ax1.annotate(
            f"{clamped[k]:.4f}",
            (0.0, clamped[k]),
            textcoords="offset points",
            xytext=(6, 0),
            va="center",
            fontsize="x-small",
        )
    ax.set_xlim(s[0], s[-1])
    ax.set_xlabel(r"$s = \sigma l / EI$ [-]")
    ax0.set_ylabel(r"$\Omega = \beta l$ [-]")
    for a, label in ((ax0, "s = 0\n(hinge)"), (ax1, "s = ∞\n(clamp)")):
        a.set_xlim(-1.0, 1.0)
        a.set_xticks([0.0], [label])
        a.grid(axis="y", alpha=0.3)
    ax.tick_params(labelleft=False)
    ax1.tick_params(labelleft=False)
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    if title is None:
        title = (
            rf"$\beta l$ from hinge to clamp ($\mu$ = {sweep.mu:g}, "
            rf"$j$ = {sweep.j:g}, $c$ = {sweep.c:g})"
        )
    fig.suptitle(title)
    if path is not None:
        p = Path(path)
        if not p.suffix:
            raise ParameterError(f"`path` needs a suffix such as .png or .svg; got {p}")
        fig.savefig(p)
    return fig


def _ends(x: np.ndarray, name: str) -> tuple[np.ndarray, bool, bool]:
    """Mask of the finite positive values of axis ``x`` and whether it holds 0, inf."""
    if x.ndim != 1 or x.size == 0 or np.any(np.isnan(x)) or np.any(np.diff(x) <= 0):
        raise ParameterError(f"`{name}` must be 1-D, non-empty and strictly increasing")
    inner = (x > 0.0) & np.isfinite(x)
    if np.count_nonzero(inner) < 2:
        raise ParameterError(f"`{name}` needs at least two values in (0, inf)")
    return inner, bool(x[0] == 0.0), bool(np.isinf(x[-1]))


def _strip(ax: Any, y: np.ndarray, values: np.ndarray, norm: Any, label: str) -> None:
    """One column of colour at an exact end of the log axis, labelled."""
    ax.pcolormesh(
        [0.0, 1.0],
        _edges(y),
        values[:, None],
        norm=norm,
        cmap="viridis",
        shading="flat",
    )
    ax.set_xticks([0.5], [label], fontsize="x-small")
    ax.set_xlim(0.0, 1.0)


def _edges(y: np.ndarray) -> np.ndarray:
    """Cell edges around the centres ``y`` (the ends at the first and last value)."""
    if y.size == 1:
        return np.array([y[0] - 0.5, y[0] + 0.5])
    mid = 0.5 * (y[1:] + y[:-1])
    return np.concatenate([[y[0]], mid, [y[-1]]])


def plot_beta_l_map(
    s: Any,
    mu: Any,
    beta_l: Any,
    *,
    path: str | Path | None = None,
    title: str | None = None,
) -> Figure:
    """Contours of ``Omega_k = beta_k l`` over ``s = sigma l / EI`` and the tip mass
    ratio ``mu``, one row per mode.

    ``s`` runs on a log axis over its finite positive values; its exact ends are
    drawn as narrow strips on either side in the same colours: at ``s = inf`` the
    clamped values, at ``s = 0`` the limit ``s -> 0+`` — mode k tends to the hinged
    mode k-1 and mode 1 to the rigid rotation ``Omega = 0`` (MODEL.md §2 leaves the
    rigid rotation out of the list at ``s = 0``, so ``beta_l[0, :, k-2]`` is that
    limit). The strips are exact values, not the ends of the log axis.

    Parameters
    ----------
    s : array_like, shape (n_s,)
        ``sigma l / EI`` [-], strictly increasing; may start at 0 and end at inf;
        at least two values in (0, inf).
    mu : array_like, shape (n_mu,)
        Tip mass ratios ``M_L / (rho l)`` [-], strictly increasing.
    beta_l : array_like, shape (n_s, n_mu, K)
        ``Omega_k`` [-] for modes 1..K (at ``s = 0`` without the rigid rotation).
    path : str or Path, optional
        Save the figure there (format from the suffix).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot; per mode ``k`` three axes (hinge strip, contours,
        clamp strip), in that order.
    """
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    s_ = np.asarray(s, dtype=float)
    mu_ = np.asarray(mu, dtype=float)
    values = np.asarray(beta_l, dtype=float)
    inner, has_hinge, has_clamp = _ends(s_, "s")
    if mu_.ndim != 1 or mu_.size < 2 or np.any(np.diff(mu_) <= 0):
        raise ParameterError("`mu` must be 1-D, strictly increasing, >= 2 values")
    if values.ndim != 3 or values.shape[:2] != (s_.size, mu_.size):
        raise ParameterError(
            f"`beta_l` must have shape ({s_.size}, {mu_.size}, K); got {values.shape}"
        )
    n_modes = values.shape[2]
    fig = Figure(figsize=(7.5, 0.6 + 2.5 * n_modes), layout="constrained")
    gs = fig.add_gridspec(n_modes, 3, width_ratios=[1.0, 12.0, 1.0], wspace=0.0)
    x = np.log10(s_[inner])
    for k in range(n_modes):
        ax0 = fig.add_subplot(gs[k, 0])
        ax = fig.add_subplot(gs[k, 1], sharey=ax0)
        ax1 = fig.add_subplot(gs[k, 2], sharey=ax0)
        z = values[inner, :, k].T
        hinge = None
        if has_hinge:
            hinge = np.zeros(mu_.size) if k == 0 else values[0, :, k - 1]
        parts = [z.ravel()] + ([hinge] if hinge is not None else [])
        if has_clamp:
            parts.append(values[-1, :, k])
        finite = np.concatenate(parts)
        finite = finite[np.isfinite(finite)]
        if finite.size == 0:
            raise ParameterError(f"`beta_l` has no finite value for mode {k + 1}")
        low, high = float(finite.min()), float(finite.max())
        norm = Normalize(low, high)
        # one colour scale for the contours and both end strips
        levels = np.linspace(low, high, 17)
        filled = ax.contourf(x, mu_, z, levels=levels, norm=norm, cmap="viridis")
        lines = ax.contour(x, mu_, z, levels=8, colors="k", linewidths=0.5)
        ax.clabel(lines, fontsize="x-small", fmt="%.2f")
        ax.set_xlim(x[0], x[-1])
        ax.set_ylim(mu_[0], mu_[-1])
        ax.set_xlabel(r"$\log_{10} s$, $s = \sigma l / EI$ [-]")
        ax.tick_params(labelleft=False)
        ax0.set_ylabel(r"$\mu = M_L / (\rho l)$ [-]" + f"\nmode {k + 1}")
        if hinge is not None:
            _strip(ax0, mu_, hinge, norm, "s→0⁺\n(hinge)")
        else:
            ax0.set_axis_off()
        if has_clamp:
            _strip(ax1, mu_, values[-1, :, k], norm, "s = ∞\n(clamp)")
        else:
            ax1.set_axis_off()
        ax1.tick_params(labelleft=False)
        fig.colorbar(filled, ax=[ax0, ax, ax1], label=rf"$\Omega_{k + 1} = \beta l$")
    return finish(fig, title, path)


def plot_frequency_ratio(
    sigma: Any,
    ratio: Any,
    *,
    drives: tuple[str, ...] = ("held", "free"),
    path: str | Path | None = None,
    title: str | None = None,
) -> Figure:
    """Whole-arm frequency ratios ``f_k(sigma) / f_k(inf)`` against ``sigma``, one
    panel per drive.

    Each panel has three parts sharing the ratio axis: the exact hinge end
    ``sigma = 0`` (left), ``sigma`` on a log axis (middle) and the clamp end
    ``sigma = inf`` (right, ratio 1 by definition); the ratio on a log axis. Arm
    modes are numbered from the lowest non-zero one at every ``sigma``: where
    ``sigma = 0`` turns modes into zero-frequency ones (held shafts: each hinged
    link swings freely, MODEL.md §5), the hinge points are the next modes up, not
    the limits ``sigma -> 0+`` of the curves.

    Parameters
    ----------
    sigma : array_like, shape (n,)
        Coupling stiffness [N m/rad], strictly increasing; may start at 0 and end
        at inf; at least two values in (0, inf).
    ratio : array_like, shape (n_drives, n, K)
        ``f_k(sigma) / f_k(inf)`` [-] of arm modes 1..K (NaN where a mode is
        missing).
    drives : tuple of str
        The drive of each panel (``"held"``, ``"free"``), for the labels.
    path, title : optional
        Save the figure there; figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot; per drive three axes (hinge, log sigma, clamp).
    """
    from matplotlib.figure import Figure

    sig = np.asarray(sigma, dtype=float)
    values = np.asarray(ratio, dtype=float)
    inner, has_hinge, has_clamp = _ends(sig, "sigma")
    if values.ndim != 3 or values.shape[:2] != (len(drives), sig.size):
        raise ParameterError(
            f"`ratio` must have shape ({len(drives)}, {sig.size}, K); got "
            f"{values.shape}"
        )
    n_modes = values.shape[2]
    fig = Figure(figsize=(7.5, 3.6 * len(drives)), layout="constrained")
    gs = fig.add_gridspec(len(drives), 3, width_ratios=[1.0, 10.0, 1.0], wspace=0.0)
    for d, drive in enumerate(drives):
        ax0 = fig.add_subplot(gs[d, 0])
        ax = fig.add_subplot(gs[d, 1], sharey=ax0)
        ax1 = fig.add_subplot(gs[d, 2], sharey=ax0)
        for k in range(n_modes):
            color = f"C{k % 10}"
            ax.semilogx(
                sig[inner], values[d, inner, k], color=color, label=f"arm mode {k + 1}"
            )
            if has_hinge:
                ax0.plot([0.0], [values[d, 0, k]], "o", color=color)
            if has_clamp:
                ax1.plot([0.0], [values[d, -1, k]], "s", color=color)
        ax.axhline(1.0, color="0.5", lw=0.7, ls="--")
        ax.set_yscale("log")
        ax.set_xlim(sig[inner][0], sig[inner][-1])
        ax.set_xlabel(r"$\sigma$ [N m/rad] (both joints)")
        ax.tick_params(labelleft=False)
        ax.grid(True, which="major", alpha=0.3)
        ax.legend(fontsize="x-small", loc="lower right", title=f"shafts {drive}")
        ax0.set_ylabel(r"$f_k(\sigma) / f_k(\infty)$ [-]")
        for a, label, present in (
            (ax0, "σ = 0\n(hinge)", has_hinge),
            (ax1, "σ = ∞\n(clamp)", has_clamp),
        ):
            a.set_xlim(-1.0, 1.0)
            a.set_xticks([0.0], [label], fontsize="x-small")
            a.grid(axis="y", alpha=0.3)
            if not present:
                a.set_axis_off()
        ax1.tick_params(labelleft=False)
    return finish(fig, title, path)
