"""NetCDF files of xarray Datasets (the ``sweep`` extra): one writer, one reader.

xarray and h5netcdf come with the ``sweep`` extra (``pip install "flexarm[sweep]"``)
and are imported lazily through :func:`flexarm._optional.optional_import`. h5netcdf
(NetCDF-4) writes through h5py; where h5py is absent (h5netcdf >= 1.7 makes it an
option), the file is written as NetCDF-3 by SciPy's engine instead, which every
NetCDF reader opens as well. ``inf`` is stored as the IEEE value in either format.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

from flexarm._optional import optional_import

__all__ = ["netcdf_engine", "read_netcdf", "require_xarray", "write_netcdf"]


def require_xarray() -> Any:
    """The ``xarray`` module, or ModuleNotFoundError naming the ``sweep`` extra."""
    xr = optional_import("xarray", "sweep")
    optional_import("h5netcdf", "sweep")
    return xr


def netcdf_engine() -> str:
    """``"h5netcdf"`` when it can write (h5py installed), else ``"scipy"``."""
    require_xarray()
    return "h5netcdf" if importlib.util.find_spec("h5py") is not None else "scipy"


def write_netcdf(dataset: Any, path: str | Path) -> Path:
    """Write ``dataset`` (an ``xarray.Dataset``) to ``path``; return the path.

    Raises
    ------
    ModuleNotFoundError
        xarray or h5netcdf missing (the message names ``flexarm[sweep]``).
    OSError
        The file cannot be written.
    """
    p = Path(path)
    dataset.to_netcdf(p, engine=netcdf_engine())
    return p


def read_netcdf(path: str | Path) -> Any:
    """The ``xarray.Dataset`` stored at ``path``, loaded into memory (file closed)."""
    xr = require_xarray()
    # the engine from the file's signature: NetCDF-4 (HDF5) or NetCDF-3
    with xr.open_dataset(Path(path)) as ds:
        return ds.load()
