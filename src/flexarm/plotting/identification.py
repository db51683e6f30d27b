"""Measured against fitted: the figure of an identification report."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from flexarm.exceptions import ParameterError
from flexarm.plotting._figure import finish

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_fit"]


def plot_fit(
    x: ArrayLike,
    measured: ArrayLike,
    fitted: ArrayLike,
    *,
    std: ArrayLike | None = None,
    kind: str = "frequencies",
    unit: str = "Hz",
    signal: str | None = None,
    title: str | None = None,
    path: str | Path | None = None,
) -> Figure:
    """Draw measured data against the fitted model, and the residual below.

    Parameters
    ----------
    x : array_like, shape (m,)
        Mode numbers (``kind="frequencies"``) or times [s] (``"response"``).
    measured, fitted : array_like, shape (m,)
        The data and the model at the estimate [``unit``].
    std : array_like, shape (m,), optional
        Standard deviations of the data (error bars of +-2 std).
    kind : {"frequencies", "response"}
        Markers per mode, or lines over time.
    unit : str
        Unit of the data.
    signal : str, optional
        The response's column name (axis label).
    title, path : str, optional
        As in :mod:`flexarm.plotting`.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: data and model; residual ``measured - fitted``.
    """
    from matplotlib.figure import Figure

    xs = np.asarray(x, dtype=float)
    y = np.asarray(measured, dtype=float)
    f = np.asarray(fitted, dtype=float)
    if xs.ndim != 1 or y.shape != xs.shape or f.shape != xs.shape:
        raise ParameterError("`x`, `measured` and `fitted` must be 1-D of one length")
    if kind not in ("frequencies", "response"):
        raise ParameterError(
            f"`kind` must be 'frequencies' or 'response'; got {kind!r}"
        )
    s = None if std is None else np.asarray(std, dtype=float)
    fig = Figure(figsize=(7.0, 5.5))
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1.4))
    r = y - f
    if kind == "frequencies":
        if s is None:
            top.plot(xs, y, "o", label="measured")
        else:
            top.errorbar(
                xs, y, yerr=2 * s, fmt="o", capsize=3, label="measured (2 std)"
            )
        top.plot(xs, f, "x", ms=9, label="fitted model")
        top.set_yscale("log" if np.all(y > 0) and y.max() > 10 * y.min() else "linear")
        top.set_ylabel(f"frequency [{unit}]")
        if s is None:
            bottom.plot(xs, r, "o")
        else:
            bottom.errorbar(xs, r, yerr=2 * s, fmt="o", capsize=3)
        bottom.set_xlabel("mode")
        bottom.set_xticks(xs)
    else:
        top.plot(xs, y, ".", ms=2.5, label="measured")
        top.plot(xs, f, "-", lw=1.2, label="fitted model")
        top.set_ylabel(f"{signal or 'signal'} [{unit}]")
        bottom.plot(xs, r, "-", lw=0.8)
        bottom.set_xlabel("t [s]")
    bottom.axhline(0.0, color="0.5", lw=0.8)
    bottom.set_ylabel(f"residual [{unit}]")
    top.legend(loc="best")
    top.grid(True, alpha=0.3)
    bottom.grid(True, alpha=0.3)
    if title:
        top.set_title(title, fontsize=10)
    fig.tight_layout()
    return finish(fig, None, path)
