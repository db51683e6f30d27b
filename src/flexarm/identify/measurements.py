"""Measurements to fit: whole-arm frequencies and time responses, read from CSV.

Two kinds of data (issue 12, item 4):

* **frequencies** — columns ``mode,frequency_hz`` and optionally ``std_hz``: mode
  ``k`` is the k-th lowest *non-zero* whole-arm frequency [Hz] (the rigid modes of
  free shafts are not counted, MODEL.md §5), ``std_hz`` its standard deviation [Hz];
* **response** — a column ``t`` [s] and a signal column named as in the CSV of
  ``flexarm simulate`` (:meth:`flexarm.simulation.Solution.columns`: ``tip_y``,
  ``beta_2``, ``tip_deflection``, ...), in that column's unit.

Every problem (a missing column, a value that is not a finite number, a negative or
zero frequency, a repeated mode, times that do not increase) raises
:class:`~flexarm.exceptions.ParameterError` naming the file, the row and the column.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexarm._typing import FloatArray
from flexarm.exceptions import ParameterError

__all__ = [
    "FrequencyMeasurement",
    "ResponseMeasurement",
    "frequency_measurement",
    "read_frequencies",
    "read_response",
    "response_measurement",
]


@dataclass(frozen=True, kw_only=True, eq=False)
class FrequencyMeasurement:
    """Measured whole-arm natural frequencies.

    Attributes
    ----------
    modes : ndarray of int, shape (m,)
        Mode numbers, from 1 (the lowest non-zero frequency), distinct, ascending.
    frequency_hz : ndarray, shape (m,)
        Measured frequencies [Hz], > 0.
    std_hz : ndarray, shape (m,), or None
        Their standard deviations [Hz], > 0; None when not given (the fit then
        estimates the noise from its residual).
    source : str
        Where the data came from (the file name), for messages and reports.
    """

    modes: np.ndarray
    frequency_hz: FloatArray
    std_hz: FloatArray | None
    source: str = ""

    def __len__(self) -> int:
        return int(self.modes.size)


@dataclass(frozen=True, kw_only=True, eq=False)
class ResponseMeasurement:
    """A measured time response of one signal.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Sample times [s], >= 0, strictly increasing (the run starts at t = 0).
    values : ndarray, shape (m,)
        The signal at those times (its unit: the ``flexarm simulate`` column's).
    signal : str
        The column name, e.g. ``"tip_y"``.
    source : str
        Where the data came from.
    """

    t: FloatArray
    values: FloatArray
    signal: str
    source: str = ""

    def __len__(self) -> int:
        return int(self.t.size)


def _number(text: str, where: str, column: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{where}: `{column}` must be a number; got {text!r}"
        ) from None
    if not math.isfinite(value):
        raise ParameterError(f"{where}: `{column}` must be finite; got {text!r}")
    return value


def _read_table(
    path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> tuple[list[str], list[dict[str, str]], str]:
    """Header and rows of a CSV file, its required columns checked."""
    p = Path(path)
    with p.open(newline="") as fh:  # FileNotFoundError: the CLI's exit 2
        reader = csv.reader(fh)
        rows = [r for r in reader if any(c.strip() for c in r)]
    if not rows:
        raise ParameterError(
            f"{p}: empty file; expected a header row with columns "
            f"{', '.join(required + optional)}"
        )
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise ParameterError(
            f"{p}: missing column(s) {', '.join(missing)}; the file has "
            f"{', '.join(header) or 'no columns'}, expected "
            f"{', '.join(required)}"
            + (f" (optional: {', '.join(optional)})" if optional else "")
        )
    if len(set(header)) != len(header):
        raise ParameterError(f"{p}: repeated column names in {header}")
    out = []
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ParameterError(
                f"{p}, row {k}: {len(row)} values for {len(header)} columns"
            )
        out.append({h: c.strip() for h, c in zip(header, row, strict=True)})
    if not out:
        raise ParameterError(f"{p}: no data rows below the header")
    return header, out, str(p)


def frequency_measurement(
    modes: object,
    frequency_hz: object,
    std_hz: object = None,
    *,
    source: str = "frequencies",
) -> FrequencyMeasurement:
    """A checked :class:`FrequencyMeasurement` from arrays.

    Parameters
    ----------
    modes : array_like of int, shape (m,)
        Mode numbers from 1, distinct (any order: sorted here).
    frequency_hz : array_like, shape (m,)
        Frequencies [Hz], finite and > 0.
    std_hz : array_like, shape (m,), optional
        Standard deviations [Hz], finite and > 0.

    Raises
    ------
    ParameterError
        Shapes that differ, a mode that is not a positive integer or repeats, a
        frequency or std that is not finite and positive.
    """
    try:
        k = np.asarray(modes, dtype=float).reshape(-1)
        f = np.asarray(frequency_hz, dtype=float).reshape(-1)
        s = None if std_hz is None else np.asarray(std_hz, dtype=float).reshape(-1)
    except (TypeError, ValueError) as err:
        raise ParameterError(
            f"{source}: modes and frequencies must be numbers"
        ) from err
    if k.size == 0 or f.shape != k.shape or (s is not None and s.shape != k.shape):
        raise ParameterError(
            f"{source}: `modes`, `frequency_hz` (and `std_hz`) must be non-empty "
            "and of the same length"
        )
    if not np.all(np.isfinite(k)) or np.any(k < 1) or np.any(k != np.round(k)):
        raise ParameterError(
            f"{source}: `mode` must be integers >= 1 (1 = the lowest non-zero "
            f"frequency); got {k.tolist()}"
        )
    if np.unique(k).size != k.size:
        raise ParameterError(f"{source}: `mode` repeats a mode; got {k.tolist()}")
    if not np.all(np.isfinite(f)) or np.any(f <= 0.0):
        raise ParameterError(
            f"{source}: `frequency_hz` must be finite and > 0 Hz; got {f.tolist()}"
        )
    if s is not None and (not np.all(np.isfinite(s)) or np.any(s <= 0.0)):
        raise ParameterError(
            f"{source}: `std_hz` must be finite and > 0 Hz; got {s.tolist()}"
        )
    order = np.argsort(k)
    return FrequencyMeasurement(
        modes=k[order].astype(int),
        frequency_hz=f[order],
        std_hz=None if s is None else s[order],
        source=source,
    )


def read_frequencies(path: str | Path) -> FrequencyMeasurement:
    """Read measured frequencies: CSV columns ``mode,frequency_hz`` [, ``std_hz``].

    Raises
    ------
    FileNotFoundError
        No such file.
    ParameterError
        Missing columns, non-numeric or non-positive values, repeated modes.
    """
    header, rows, src = _read_table(path, ("mode", "frequency_hz"), ("std_hz",))
    has_std = "std_hz" in header
    modes, freqs, stds = [], [], []
    for k, row in enumerate(rows, start=2):
        where = f"{src}, row {k}"
        mode = _number(row["mode"], where, "mode")
        if mode < 1 or not mode.is_integer():
            raise ParameterError(
                f"{where}: `mode` must be an integer >= 1 (1 = the lowest non-zero "
                f"frequency); got {row['mode']!r}"
            )
        f = _number(row["frequency_hz"], where, "frequency_hz")
        if f <= 0.0:
            raise ParameterError(
                f"{where}: `frequency_hz` must be > 0 Hz; got {row['frequency_hz']!r}"
            )
        modes.append(mode)
        freqs.append(f)
        if has_std:
            s = _number(row["std_hz"], where, "std_hz")
            if s <= 0.0:
                raise ParameterError(
                    f"{where}: `std_hz` must be > 0 Hz; got {row['std_hz']!r}"
                )
            stds.append(s)
    return frequency_measurement(modes, freqs, stds if has_std else None, source=src)


def response_measurement(
    t: object, values: object, signal: str, *, source: str = "response"
) -> ResponseMeasurement:
    """A checked :class:`ResponseMeasurement` from arrays.

    Raises
    ------
    ParameterError
        Fewer than 2 samples, non-finite values, negative or non-increasing times.
    """
    try:
        tt = np.asarray(t, dtype=float).reshape(-1)
        y = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"{source}: `t` and the signal must be numbers") from err
    if tt.size < 2 or y.shape != tt.shape:
        raise ParameterError(
            f"{source}: `t` and `{signal}` must hold the same number (>= 2) of samples"
        )
    if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(y))):
        raise ParameterError(f"{source}: `t` and `{signal}` must be finite")
    if tt[0] < 0.0 or np.any(np.diff(tt) <= 0.0):
        raise ParameterError(
            f"{source}: `t` must start at >= 0 s (the release) and increase strictly"
        )
    return ResponseMeasurement(t=tt, values=y, signal=str(signal), source=source)


def read_response(path: str | Path, signal: str | None = None) -> ResponseMeasurement:
    """Read a measured response: CSV column ``t`` [s] and the signal column.

    Parameters
    ----------
    path : str or Path
        The CSV file (e.g. written by ``flexarm simulate --out``).
    signal : str, optional
        The signal's column. Default: the only column besides ``t``, else
        ``tip_y`` if the file has it.

    Raises
    ------
    FileNotFoundError
        No such file.
    ParameterError
        A missing ``t`` or signal column, non-numeric values, bad times.
    """
    header, rows, src = _read_table(path, ("t",))
    others = [h for h in header if h != "t"]
    if signal is None:
        if len(others) == 1:
            signal = others[0]
        elif "tip_y" in others:
            signal = "tip_y"
        else:
            raise ParameterError(
                f"{src}: name the signal column with `--signal`; the file has "
                f"{', '.join(others) or 'no column besides t'}"
            )
    if signal not in header or signal == "t":
        raise ParameterError(
            f"{src}: missing column {signal!r} (the signal); the file has "
            f"{', '.join(header)}"
        )
    t = [_number(r["t"], f"{src}, row {k}", "t") for k, r in enumerate(rows, 2)]
    y = [_number(r[signal], f"{src}, row {k}", signal) for k, r in enumerate(rows, 2)]
    return response_measurement(t, y, signal, source=src)
