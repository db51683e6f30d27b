"""The figure of a sweep's Dataset: its first variable over its swept parameters.

Two swept parameters (the first two; any further ones at their first value): a
map; one (or a zipped sweep, against its first parameter): lines. The variable
is taken at mode ``mode`` (link 1's for ``link_frequencies_hz``); an infinite
parameter value (``list:...,inf``) cannot be placed on the axis and is left out.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from flexarm.exceptions import ParameterError

__all__ = ["plot_dataset"]

_OWN = ("link", "link_mode", "arm_mode", "joint")


def _label(ds: Any, name: str) -> str:
    unit = ds[name].attrs.get("units", "")
    return f"{name} [{unit}]" if unit and unit != "1" else name


def _axis_data(
    ds: Any, name: str
) -> tuple[np.ndarray, np.ndarray, bool, list[str] | None]:
    """(positions, kept mask, log, tick labels) of parameter coordinate ``name``."""
    values = np.asarray(ds[name].values)
    if values.dtype.kind in "USO":  # a text setting: its words as ticks
        return (
            np.arange(values.size, dtype=float),
            np.ones(values.size, bool),
            False,
            [str(v) for v in values],
        )
    v = values.astype(float)
    keep = np.isfinite(v)
    log = ds[name].attrs.get("spacing") == "log"
    return v[keep], keep, log, None


def plot_dataset(
    ds: Any, path: str | Path, *, mode: int = 1, variable: str | None = None
) -> Any:
    """Draw ``variable`` (default the first) of sweep Dataset ``ds`` to ``path``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from flexarm.plotting.sweep import plot_sweep_lines, plot_sweep_map

    name = variable or next(iter(ds.data_vars))
    da = ds[name]
    pick: dict[str, int] = {}
    for d in da.dims:
        if d in ("link_mode", "arm_mode"):
            if mode > da.sizes[d]:
                raise ParameterError(
                    f"`mode` {mode} > the {da.sizes[d]} modes of {name}"
                )
            pick[d] = mode - 1
        elif d in ("link", "joint"):
            pick[d] = 0
    da = da.isel(pick)
    which = ", ".join(f"{d} {i + 1}" for d, i in pick.items())
    zipped = "point" in da.dims
    params = [c for c in ds.coords if c not in (*_OWN, "point")]
    if zipped:
        grid = [params[0]]
    else:
        grid = [d for d in da.dims][:2]
        da = da.isel({d: 0 for d in da.dims[2:]})
    title = f"{ds.attrs.get('arm', '')}: {name}" + (f" ({which})" if which else "")
    z = np.asarray(da.values, dtype=float)
    if len(grid) == 2:
        x, kx, xlog, xt = _axis_data(ds, grid[0])
        y, ky, ylog, yt = _axis_data(ds, grid[1])
        return plot_sweep_map(
            x, y, z[np.ix_(kx, ky)],
            x_label=_label(ds, grid[0]), y_label=_label(ds, grid[1]),
            z_label=_label(ds, name), x_log=xlog, y_log=ylog, x_ticks=xt, y_ticks=yt,
            title=title, path=path,
        )  # fmt: skip
    x, kx, xlog, xt = _axis_data(ds, grid[0])
    return plot_sweep_lines(
        x, z[kx][None, :], labels=[name], x_label=_label(ds, grid[0]),
        y_label=_label(ds, name), x_log=xlog, x_ticks=xt, title=title, path=path,
    )  # fmt: skip
