"""A sweep's variable over one or two of its parameters (``flexarm sweep --plot``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from flexarm.exceptions import ParameterError
from flexarm.plotting._figure import finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_sweep_lines", "plot_sweep_map"]


def _axis(
    ax: object, which: str, values: np.ndarray, log: bool, labels: Sequence[str] | None
) -> None:
    if labels is not None:
        getattr(ax, f"set_{which}ticks")(np.arange(len(labels)), labels)
    elif log:
        getattr(ax, f"set_{which}scale")("log")


def plot_sweep_map(
    x: ArrayLike,
    y: ArrayLike,
    z: ArrayLike,
    *,
    x_label: str,
    y_label: str,
    z_label: str,
    x_log: bool = False,
    y_log: bool = False,
    x_ticks: Sequence[str] | None = None,
    y_ticks: Sequence[str] | None = None,
    title: str | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Draw ``z`` over the grid of ``x`` and ``y`` as a colour map with contours.

    Parameters
    ----------
    x : array_like, shape (n_x,)
        Values of the first parameter (finite; positions ``0..n_x-1`` with
        ``x_ticks``).
    y : array_like, shape (n_y,)
        Values of the second parameter.
    z : array_like, shape (n_x, n_y)
        The variable at each grid point (NaN: not drawn).
    x_label, y_label, z_label : str
        Axis and colour-bar labels, with units.
    x_log, y_log : bool
        Logarithmic axes.
    x_ticks, y_ticks : sequence of str, optional
        Tick labels of a parameter whose values are words.
    title, path : str, optional
        As everywhere in :mod:`flexarm.plotting`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    xx, yy = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    zz = np.asarray(z, dtype=float)
    if zz.shape != (xx.size, yy.size) or xx.ndim != 1 or yy.ndim != 1:
        raise ParameterError(
            f"`z` must have shape (len(x), len(y)) = ({xx.size}, {yy.size}); "
            f"got {zz.shape}"
        )
    fig = Figure(figsize=(6.4, 4.6))
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(xx, yy, zz.T, shading="nearest", cmap="viridis")
    if xx.size > 1 and yy.size > 1 and np.isfinite(zz).sum() > 3:
        levels = ax.contour(xx, yy, zz.T, colors="white", linewidths=0.6, levels=8)
        ax.clabel(levels, fontsize=7, fmt="%.3g")
    fig.colorbar(mesh, ax=ax, label=z_label)
    _axis(ax, "x", xx, x_log, x_ticks)
    _axis(ax, "y", yy, y_log, y_ticks)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    finish(fig, title, None, axes=ax, fontsize=10)
    fig.tight_layout()  # with the title in place
    return finish(fig, None, path)


def plot_sweep_lines(
    x: ArrayLike,
    ys: ArrayLike,
    *,
    labels: Sequence[str],
    x_label: str,
    y_label: str,
    x_log: bool = False,
    x_ticks: Sequence[str] | None = None,
    title: str | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Draw each row of ``ys`` against ``x`` (markers at the points).

    Parameters
    ----------
    x : array_like, shape (n,)
        Values of the parameter (finite; positions with ``x_ticks``).
    ys : array_like, shape (k, n)
        ``k`` curves (NaN: not drawn).
    labels : sequence of str
        One legend entry per curve.
    x_label, y_label : str
        Axis labels, with units.
    x_log : bool
        Logarithmic x axis.
    x_ticks : sequence of str, optional
        Tick labels of a parameter whose values are words.
    title, path : str, optional
        As everywhere in :mod:`flexarm.plotting`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    xx = np.asarray(x, dtype=float)
    yy = np.atleast_2d(np.asarray(ys, dtype=float))
    if yy.shape[1] != xx.size or len(labels) != yy.shape[0]:
        raise ParameterError(
            f"`ys` must have shape (len(labels), len(x)) = ({len(labels)}, "
            f"{xx.size}); got {yy.shape}"
        )
    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.add_subplot()
    for row, label in zip(yy, labels, strict=True):
        ax.plot(xx, row, marker="o", ms=3, lw=1.2, label=label)
    _axis(ax, "x", xx, x_log, x_ticks)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(True, alpha=0.3)
    if len(labels) > 1:
        ax.legend(fontsize=8)
    finish(fig, title, None, axes=ax, fontsize=10)
    fig.tight_layout()  # with the title in place
    return finish(fig, None, path)
