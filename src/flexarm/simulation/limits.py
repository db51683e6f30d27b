"""How many output samples a run can hold in memory or write to disk, checked up front.

A run samples ``duration * sample_rate + 1`` times. In memory (:func:`simulate`
returning a :class:`~flexarm.simulation.solution.Solution`) every sample holds the
state, the inputs and, once a table is made, every derived column, so the count is
bounded by :data:`flexarm._validate.MAX_SAMPLES` and by the memory available. Streamed
to a CSV file (:func:`~flexarm.simulation.run.simulate_to_csv`, ``flexarm simulate
--out``) the memory stays flat and the bound is the free space of the output's disk,
at about :data:`CSV_BYTES_PER_VALUE` bytes per value. A run past either bound is
refused before it starts, with one line naming the flags and the limit.
"""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

from flexarm._validate import MAX_SAMPLES, sample_count
from flexarm.exceptions import ParameterError

__all__ = [
    "CSV_BYTES_PER_VALUE",
    "available_memory",
    "check_output_size",
    "free_disk",
    "memory_per_sample",
]

#: Bytes per value of a CSV row (``%.10g`` and a comma): 12 is the low end of what
#: the paper's runs write (11.8-14.7 measured), so a refused run would not fit.
CSV_BYTES_PER_VALUE = 12


def available_memory() -> int | None:
    """Memory available to new allocations [bytes] (Linux ``MemAvailable``) or None."""
    try:  # one raw read: a text file's line iteration costs a short run's 0.1 ms
        fd = os.open("/proc/meminfo", os.O_RDONLY)
        try:
            text = os.read(fd, 1 << 14)
        finally:
            os.close(fd)
        key = b"MemAvailable:"
        at = text.find(key)
        if at >= 0:
            return int(text[at + len(key) :].split(None, 1)[0]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def free_disk(path: str | Path) -> int:
    """Free bytes on the disk of ``path``'s directory."""
    return int(shutil.disk_usage(Path(path).resolve().parent).free)


def memory_per_sample(n_q: int, n_links: int, n_columns: int) -> int:
    """Bytes one output sample takes in memory: the integrator's state (2 n_q), the
    :class:`Solution` arrays (t, q, qd, u, hold torques) and a table of its columns."""
    return 8 * (2 + 4 * n_q + 2 * n_links + n_columns)


def _size(n: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} B"


def check_output_size(
    n_q: int,
    n_links: int,
    n_columns: int,
    duration: float,
    sample_rate: float | None,
    *,
    n_samples: int | None = None,
    out: str | Path | None = None,
    in_memory: bool = True,
    rate_name: str = "sample_rate",
    out_name: str = "out",
    stream_hint: str = "stream them to a file with `simulate_to_csv`",
) -> int:
    """Refuse, before a run, more output samples than memory or disk can take.

    Parameters
    ----------
    n_q, n_links, n_columns : int
        Coordinates, links and CSV columns of the model.
    duration : float
        Length of the run [s], > 0.
    sample_rate : float or None
        Output rate [Hz]; None with explicit times (``n_samples``).
    n_samples : int, optional
        The count of explicit output times (default ``duration * sample_rate + 1``).
    out : str or Path, optional
        The CSV file the samples go to (its disk is checked).
    in_memory : bool
        The samples are also held in memory (a :class:`Solution`): at most
        :data:`~flexarm._validate.MAX_SAMPLES` and the memory available.
    rate_name, out_name : str
        How the rate and the output are called in messages (``"--sample-rate"``,
        ``"--out"`` for the command line).
    stream_hint : str
        What to do instead when memory is short (in the message).

    Returns
    -------
    int
        The number of samples.

    Raises
    ------
    ParameterError
        One line naming ``rate_name`` (and ``out_name``), its largest value for
        this duration and the limit.
    """
    rate = sample_rate
    if n_samples is None:
        if rate is None:
            raise ValueError("give sample_rate or n_samples")
        if in_memory:
            sample_count(rate_name, duration, rate)  # MAX_SAMPLES
        n = duration * rate + 1.0
    else:
        n = float(n_samples)
        if in_memory and n > MAX_SAMPLES:
            raise ParameterError(
                f"`t_eval` must have at most {MAX_SAMPLES:,} times; got {n_samples:,}"
            )

    def refuse(capacity: float, why: str) -> None:
        # capacity: samples that fit
        if rate is not None:
            most = max(capacity - 1.0, 0.0) / duration
            head = (
                f"`{rate_name}` must be at most {most:.4g} Hz for a duration of "
                f"{duration:g} s"
            )
            tail = f"; got {rate:g}"
        else:
            head = f"`t_eval` must have at most {math.floor(capacity):,} times"
            tail = f"; got {int(n):,}"
        raise ParameterError(f"{head} ({why}){tail}")

    if in_memory:
        avail = available_memory()
        per = memory_per_sample(n_q, n_links, n_columns)
        if avail is not None and n * per > avail:
            refuse(
                avail / per,
                f"in memory: {n:.4g} samples x {per} bytes need about {_size(n * per)}"
                f", {_size(avail)} are available; {stream_hint}",
            )
    if out is not None:
        free = free_disk(out)
        per = n_columns * CSV_BYTES_PER_VALUE
        if n * per > free:
            where = Path(out).resolve().parent
            refuse(
                free / per,
                f"`{out_name}` in {where}: {n:.4g} samples x {n_columns} columns need "
                f"about {_size(n * per)} of CSV, {_size(free)} are free there",
            )
    return int(n)
