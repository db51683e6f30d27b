"""NetCDF files of xarray Datasets (the ``sweep`` extra): one writer, one reader.

xarray, h5netcdf and h5py come with the ``sweep`` extra (``pip install
"flexarm[sweep]"``) and are imported lazily through
:func:`flexarm._optional.optional_import`. Files are NetCDF-4 (HDF5) written by the
h5netcdf engine; ``inf`` is stored as the IEEE value.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from flexarm._optional import optional_import

__all__ = ["read_netcdf", "require_xarray", "write_netcdf"]


def require_xarray() -> Any:
    """The ``xarray`` module, once it and the NetCDF engine (h5netcdf, h5py) are
    importable; MissingExtraError naming the ``sweep`` extra otherwise."""
    xr = optional_import("xarray", "sweep")
    optional_import("h5netcdf", "sweep")
    optional_import("h5py", "sweep")
    return xr


def write_netcdf(dataset: Any, path: str | Path) -> Path:
    """Write ``dataset`` (an ``xarray.Dataset``) to ``path`` as NetCDF-4; return it.

    Raises
    ------
    MissingExtraError
        xarray, h5netcdf or h5py missing (the message names ``flexarm[sweep]``).
    OSError
        The file cannot be written.
    """
    require_xarray()
    p = Path(path)
    dataset.to_netcdf(p, engine="h5netcdf")
    return p


def read_netcdf(path: str | Path) -> Any:
    """The ``xarray.Dataset`` stored at ``path``, loaded into memory (file closed)."""
    xr = require_xarray()
    with xr.open_dataset(Path(path), engine="h5netcdf") as ds:
        return ds.load()
