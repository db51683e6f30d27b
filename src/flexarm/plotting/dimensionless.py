"""Plot the dimensionless frequencies ``beta l`` against ``s``, hinge to clamp."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from flexarm.exceptions import ParameterError
from flexarm.modal.dimensionless import DimensionlessSweep, stiffness_sweep

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_dimensionless_frequencies"]


def plot_dimensionless_frequencies(
    n_modes: int = 4,
    mu: float = 0.0,
    j: float = 0.0,
    c: float = 0.0,
    *,
    s_min: float = 1e-3,
    s_max: float = 1e4,
    n_points: int = 121,
    sweep: DimensionlessSweep | None = None,
    path: str | Path | None = None,
    title: str | None = None,
) -> Figure:
    """Plot ``Omega_k = beta_k l`` of the first modes against ``s = sigma l / EI``.

    Three panels share the ``Omega`` axis: the exact hinge limit ``s = 0`` (left; the
    lowest mode tends to ``Omega = 0``, the rigid rotation, so mode k tends to hinged
    mode k-1), ``s`` on a log axis (middle), and the exact clamp limit ``s = inf``
    (right). Dashed lines continue each limit into the middle panel.

    Parameters
    ----------
    n_modes : int
        Number of modes, 1..30.
    mu, j, c : float
        Tip groups ``M_L / (rho l)``, ``J_L / (rho l^3)``, ``MD / (rho l^2)`` [-].
    s_min, s_max, n_points : float, float, int
        The log grid of the middle panel (ignored when ``sweep`` is given).
    sweep : DimensionlessSweep, optional
        A precomputed :func:`~flexarm.modal.dimensionless.stiffness_sweep`.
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

    if sweep is None:
        sweep = stiffness_sweep(
            n_modes, mu, j, c, s_min=s_min, s_max=s_max, n_points=n_points
        )
    elif not isinstance(sweep, DimensionlessSweep):
        raise ParameterError("`sweep` must be a DimensionlessSweep")
    m = sweep.n_modes
    hinge_limits = np.concatenate([[0.0], sweep.hinged[: m - 1]])

    fig = Figure(figsize=(7.5, 4.8), layout="constrained")
    gs = fig.add_gridspec(1, 3, width_ratios=[1.0, 9.0, 1.0], wspace=0.0)
    ax0 = fig.add_subplot(gs[0])
    ax = fig.add_subplot(gs[1], sharey=ax0)
    ax1 = fig.add_subplot(gs[2], sharey=ax0)
    colors = [f"C{k % 10}" for k in range(m)]
    for k in range(m):
        ax.semilogx(sweep.s, sweep.beta_l[:, k], color=colors[k], label=f"mode {k + 1}")
        ax.axhline(sweep.clamped[k], color=colors[k], ls="--", lw=0.7, alpha=0.6)
        ax.axhline(hinge_limits[k], color=colors[k], ls=":", lw=0.7, alpha=0.6)
        ax0.plot([0.0], [hinge_limits[k]], "o", color=colors[k])
        ax1.plot([0.0], [sweep.clamped[k]], "s", color=colors[k])
        ax1.annotate(
            f"{sweep.clamped[k]:.4f}",
            (0.0, sweep.clamped[k]),
            textcoords="offset points",
            xytext=(6, 0),
            va="center",
            fontsize="x-small",
        )
    ax.set_xlim(sweep.s[0], sweep.s[-1])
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
