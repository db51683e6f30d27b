"""Mode-shape plots of the link modes (the paper's Figs. 3-6)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from flexarm.exceptions import ParameterError
from flexarm.plotting._figure import finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_arm_modes", "plot_mode_shapes"]

_FIELDS = ("length", "stiffness", "n_modes", "frequencies_hz")


def _is_link_modes(obj: object) -> bool:
    """Duck test for :class:`~flexarm.modal.shapes.LinkModes` (a callable ``shape``)."""
    return callable(getattr(obj, "shape", None)) and all(
        hasattr(obj, name) for name in _FIELDS
    )


def plot_mode_shapes(
    link_modes: Sequence[Any] | Any,
    *,
    n_points: int = 201,
    title: str | None = None,
) -> Figure:
    """Draw the normalised mode shapes ``phi_ij(x)``, one panel per link.

    Parameters
    ----------
    link_modes : LinkModes or sequence of LinkModes
        Modes of links 1..n (e.g. from ``modal_analysis``); any object with
        ``length`` [m], ``stiffness`` [N m/rad], ``n_modes``, ``frequencies_hz``
        [Hz] and ``shape(x)`` (shape (m, len(x))) will do.
    n_points : int
        Points along each link (>= 2).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Not attached to pyplot; save it with ``fig.savefig(path)``. Panel i has
        ``x`` [m] on the horizontal axis and ``phi`` [-] (normalised with ``P``, (16))
        on the vertical one; the legend gives each mode's frequency [Hz].
    """
    from matplotlib.figure import Figure

    if _is_link_modes(link_modes):
        link_modes = (link_modes,)
    link_modes = tuple(link_modes)
    if not link_modes or not all(_is_link_modes(lm) for lm in link_modes):
        raise ParameterError("`link_modes` must be a non-empty sequence of LinkModes")
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ParameterError(f"`n_points` must be an integer >= 2; got {n_points!r}")

    n = len(link_modes)
    fig = Figure(figsize=(5.0 * n, 3.8), layout="constrained")
    axes = fig.subplots(1, n, squeeze=False)[0]
    for i, (ax, lm) in enumerate(zip(axes, link_modes, strict=True)):
        x = np.linspace(0.0, lm.length, n_points)
        phi = lm.shape(x)
        sigma = "inf" if np.isinf(lm.stiffness) else f"{lm.stiffness:g}"
        for j in range(lm.n_modes):
            ax.plot(
                x,
                phi[j],
                label=rf"$\phi_{{{i + 1}{j + 1}}}$, {lm.frequencies_hz[j]:.4g} Hz",
            )
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel(f"x along link {i + 1} [m]")
        ax.set_ylabel(r"mode shape $\phi$ [-]")
        ax.set_title(rf"link {i + 1}, $\sigma$ = {sigma} N m/rad")
        ax.set_xlim(0.0, lm.length)
        ax.legend(fontsize="small")
    return finish(fig, title, None)


def plot_arm_modes(
    undeformed: ArrayLike,
    deformed: ArrayLike,
    *,
    labels: Sequence[str],
    columns: int = 2,
    title: str | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Draw each mode of the whole arm as the deformed arm, one panel per mode.

    Parameters
    ----------
    undeformed : array_like, shape (n, k, 2)
        Points along each link of the arm at rest [m] (drawn dashed).
    deformed : array_like, shape (n_modes, n, k, 2)
        The same points displaced along each mode [m]; ``[j, i, 0]`` and
        ``[j, i, -1]`` are the joints (hub markers; the last link's end is the tip).
    labels : sequence of str, length n_modes
        Panel titles (e.g. ``"mode 1: 1.03 Hz"``).
    columns : int
        Panels per row.
    title, path : str, optional
        Figure title and the file to save it to, as in :mod:`flexarm.plotting`.

    Returns
    -------
    matplotlib.figure.Figure
        Equal-aspect panels sharing one axis range [m]; not attached to pyplot.
    """
    from matplotlib.figure import Figure

    base = np.asarray(undeformed, dtype=float)
    shapes = np.asarray(deformed, dtype=float)
    if base.ndim != 3 or base.shape[-1] != 2 or base.shape[1] < 2:
        raise ParameterError(
            f"`undeformed` must have shape (n, k, 2); got {base.shape}"
        )
    if shapes.ndim != 4 or shapes.shape[1:] != base.shape or shapes.shape[0] < 1:
        raise ParameterError(
            f"`deformed` must have shape (n_modes, {', '.join(map(str, base.shape))}); "
            f"got {shapes.shape}"
        )
    n_modes = shapes.shape[0]
    if len(labels) != n_modes:
        raise ParameterError(f"`labels` must have {n_modes} entries; got {len(labels)}")
    if isinstance(columns, bool) or not isinstance(columns, int) or columns < 1:
        raise ParameterError(f"`columns` must be an integer >= 1; got {columns!r}")
    cols = min(columns, n_modes)
    rows = -(-n_modes // cols)
    every = np.concatenate([base.reshape(-1, 2), shapes.reshape(-1, 2)])
    lo, hi = every.min(axis=0), every.max(axis=0)
    pad = 0.06 * float(np.max(hi - lo))
    span_x, span_y = hi[0] - lo[0] + 2 * pad, hi[1] - lo[1] + 2 * pad
    panel_w = 4.2
    panel_h = min(max(panel_w * span_y / span_x, 1.4), 4.2) + 0.6
    fig = Figure(figsize=(panel_w * cols, panel_h * rows + 0.4), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True, sharey=True)
    for j, ax in enumerate(axes.ravel()):
        if j >= n_modes:
            ax.set_axis_off()
            continue
        for link in base:
            ax.plot(link[:, 0], link[:, 1], color="0.6", lw=1.0, ls="--")
        for link in shapes[j]:
            ax.plot(link[:, 0], link[:, 1], color="#1f5fa8", lw=2.0)
        hubs = shapes[j, :, 0]
        tip = shapes[j, -1, -1]
        ax.plot(hubs[:, 0], hubs[:, 1], "o", color="#00a000", ms=5)
        ax.plot([tip[0]], [tip[1]], "o", color="#ff0000", ms=6)
        ax.set_title(labels[j], fontsize="medium")
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, alpha=0.25)
    for ax in axes[-1]:
        ax.set_xlabel("x [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y [m]")
    axes[0, 0].set_xlim(lo[0] - pad, hi[0] + pad)
    axes[0, 0].set_ylim(lo[1] - pad, hi[1] + pad)
    return finish(fig, title, path)
