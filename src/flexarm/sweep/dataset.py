"""A sweep's results as an xarray Dataset, to NetCDF and to long-form CSV.

Dimensions: one per swept parameter, named by its path, its values the coordinate
(float64, ``inf`` as IEEE inf; words for a text setting), or with ``zip`` one
dimension ``point`` (numbered from 1) with each parameter a coordinate on it; then
the outputs' own dimensions ``link``, ``link_mode``, ``arm_mode``, ``joint``, each
numbered from 1. Units are in each variable's and coordinate's ``attrs["units"]``;
fixed parameters are in the Dataset's ``attrs`` as ``"fixed: PATH"``.

The CSV is long form, one row per point x variable x index, columns::

    point, <each swept parameter by its path>, variable, link, mode, joint, value, unit

``point`` counts from 1 in grid order (last parameter fastest); ``link``, ``mode``
(``link_mode`` or ``arm_mode``) and ``joint`` count from 1 and are empty where the
variable has no such dimension; NaN padding (a link or drive with fewer modes) is left
out, a NaN metric (a move that never settles) is kept as ``nan``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._typing import FloatArray
from flexarm._version import __version__
from flexarm.io.netcdf import require_xarray
from flexarm.sweep.spec import SweepSpec

__all__ = ["CSV_COLUMNS", "build_dataset", "write_csv"]

#: The CSV's columns after the parameters' (the parameters' come after ``point``).
CSV_COLUMNS = ("variable", "link", "mode", "joint", "value", "unit")
_INDEX_DIMS = ("link", "link_mode", "arm_mode", "joint")
_FLAGS = ("release_success", "move_success")


def _coordinate(values: tuple[object, ...], text: bool) -> np.ndarray:
    if text:
        return np.array([str(x) for x in values], dtype=str)
    return np.array([float(x) for x in values], dtype=np.float64)  # type: ignore[arg-type]


def _used_modes(arrays: Mapping[str, FloatArray], spec: SweepSpec) -> int:
    """How many ``arm_mode`` entries any point filled (the tail all NaN is cut)."""
    used = 1
    for name, (dims, _, _) in spec.variables.items():
        if "arm_mode" in dims:
            filled = ~np.isnan(arrays[name]).reshape(-1, arrays[name].shape[-1])
            cols = np.flatnonzero(filled.any(axis=0))
            if cols.size:
                used = max(used, int(cols[-1]) + 1)
    return used


def build_dataset(spec: SweepSpec, arrays: Mapping[str, FloatArray]) -> Any:
    """The Dataset of a finished sweep.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    arrays : mapping
        Variable -> array of shape ``(len(spec), *own dimensions)`` in point order.

    Returns
    -------
    xarray.Dataset
    """
    xr = require_xarray()
    shape = spec.shape
    coords: dict[str, Any] = {}
    for p in spec.swept:
        values = _coordinate(p.values, p.text)
        attrs = {"units": p.unit, "spacing": p.spacing or ""}
        dim = "point" if spec.zip else p.path
        coords[p.path] = xr.Variable((dim,), values, attrs=attrs)
    if spec.zip:
        coords["point"] = xr.Variable(
            ("point",), np.arange(1, shape[0] + 1), attrs={"units": "1"}
        )
    sizes = dict(spec.sizes)
    sizes["arm_mode"] = _used_modes(arrays, spec)
    used = {d for dims, _, _ in spec.variables.values() for d in dims}
    for d in (d for d in _INDEX_DIMS if d in used):
        coords[d] = xr.Variable((d,), np.arange(1, sizes[d] + 1), attrs={"units": "1"})
    data: dict[str, Any] = {}
    for name, (dims, unit, description) in spec.variables.items():
        arr = np.asarray(arrays[name])
        if "arm_mode" in dims:
            arr = arr[..., : sizes["arm_mode"]]
        arr = arr.reshape(*shape, *arr.shape[1:])
        if name in _FLAGS:
            arr = arr.astype(np.int8)
        data[name] = xr.Variable(
            (*spec.dims, *dims), arr, attrs={"units": unit, "description": description}
        )
    meta: dict[str, Any] = {
        "title": f"flexarm sweep of {spec.arm.name}",
        "flexarm_version": __version__,
        "arm": spec.arm.name,
        "outputs": ",".join(spec.outputs),
        "zip": int(spec.zip),
    }
    for p in spec.fixed:
        value = p.values[0]
        meta[f"fixed: {p.path}"] = str(value) if p.text else float(value)  # type: ignore[arg-type]
    return xr.Dataset(data, coords=coords, attrs=meta)


def _text(x: object) -> str:
    if isinstance(x, str):
        return x
    f = float(x)  # type: ignore[arg-type]
    if math.isnan(f):
        return "nan"
    if math.isinf(f):
        return "inf" if f > 0 else "-inf"
    return repr(f)


def write_csv(ds: Any, path: str | Path) -> Path:
    """Write ``ds`` (from :func:`build_dataset`) as long-form CSV (module docstring).

    Returns
    -------
    Path
    """
    grid_dims = [
        d for d in ds.dims if d not in _INDEX_DIMS
    ]  # the parameters' dimensions (or "point"), in order
    params = [
        c for c in ds.coords if c not in _INDEX_DIMS and c != "point"
    ]  # swept parameters, in order
    shape = tuple(ds.sizes[d] for d in grid_dims)
    n_points = math.prod(shape)
    out = Path(path)
    variables = [(name, ds[name]) for name in ds.data_vars]
    values = {name: np.asarray(var.values) for name, var in variables}
    with out.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["point", *params, *CSV_COLUMNS])
        for flat in range(n_points):
            at = np.unravel_index(flat, shape)
            row_params = []
            for c in params:
                coord = ds[c]
                k = at[grid_dims.index(coord.dims[0])]
                row_params.append(_text(coord.values[k]))
            head = [str(flat + 1), *row_params]
            for name, var in variables:
                own = [d for d in var.dims if d not in grid_dims]
                block = values[name][at]
                unit = var.attrs.get("units", "")
                if not own:
                    w.writerow([*head, name, "", "", "", _text(block), unit])
                    continue
                for idx in np.ndindex(block.shape):
                    x = float(block[idx])
                    if math.isnan(x):
                        continue  # padding
                    cols = {"link": "", "mode": "", "joint": ""}
                    for d, k in zip(own, idx, strict=True):
                        cols["mode" if d.endswith("_mode") else d] = str(k + 1)
                    w.writerow(
                        [*head, name, cols["link"], cols["mode"], cols["joint"],
                         _text(x), unit]
                    )  # fmt: skip
    return out
