"""A text progress bar for long runs, drawn on stderr when it is a terminal."""

from __future__ import annotations

import math
import sys
import time
from typing import TextIO

__all__ = ["ProgressBar", "StepProgress"]


class _TerminalLine:
    """One line on ``stream`` (default stderr) that is drawn only on a terminal (or
    with ``force``) and only once the run has taken ``delay`` seconds of wall time,
    so that short runs and redirected output stay clean."""

    def __init__(self, stream: TextIO | None, delay: float, force: bool) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.delay = float(delay)
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = force or bool(isatty is not None and isatty())
        self._t0 = time.perf_counter()
        self.drawn = False

    def _elapsed(self) -> float | None:
        """Wall seconds since the start, or None while the line is not to be drawn."""
        if not self.enabled:
            return None
        elapsed = time.perf_counter() - self._t0
        return None if elapsed < self.delay else elapsed

    def _draw(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        """End the line if anything was drawn."""
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()


class ProgressBar(_TerminalLine):
    """Progress of a simulation in simulated time, as a one-line bar.

    Call it with the simulated time reached; it draws only if ``stream`` is a
    terminal (or ``force``) and the run has taken longer than ``delay`` seconds of
    wall time, so that short runs and redirected output stay clean.

    Parameters
    ----------
    t_start, t_end : float
        Simulated time span [s].
    stream : file, optional
        Where to draw; default ``sys.stderr``.
    delay : float
        Wall time [s] before the bar first appears.
    width : int
        Characters of the bar itself.
    force : bool
        Draw even if ``stream`` is not a terminal (tests).
    label : str
        The word before the bar (``"simulating"``; ``"rendering"`` for frames).
    counter : str, optional
        Count items instead of simulated time: ``"frame"`` reads
        ``frame 12/31`` where a simulation reads ``t = 0.5/1 s``.
    """

    def __init__(
        self,
        t_start: float,
        t_end: float,
        *,
        stream: TextIO | None = None,
        delay: float = 1.0,
        width: int = 30,
        force: bool = False,
        label: str = "simulating",
        counter: str | None = None,
    ) -> None:
        super().__init__(stream, delay, force)
        self.t_start = float(t_start)
        self.t_end = float(t_end)
        self.width = int(width)
        self.label = label
        self.counter = counter
        self._first: tuple[float, float] | None = None  # (fraction, wall s)

    def fraction(self, t: float) -> float:
        """Fraction of the span done at simulated time ``t``, in [0, 1]."""
        span = self.t_end - self.t_start
        return min(1.0, max(0.0, (t - self.t_start) / span)) if span > 0 else 1.0

    def left(self, f: float, elapsed: float) -> float:
        """Wall seconds [s] still to go at the fraction ``f`` done after ``elapsed``
        s: at the rate since the first report (:meth:`__call__`), so that what came
        before it (a first run's compile of the kernels, 30-60 s) does not count;
        NaN until a report after the first."""
        if f >= 1.0:
            return 0.0
        f0, e0 = self._first if self._first is not None else (0.0, 0.0)
        if f > f0 and elapsed > e0:
            return (elapsed - e0) * (1.0 - f) / (f - f0)
        return math.nan

    def render(self, t: float, elapsed: float) -> str:
        """The bar text for simulated time ``t`` after ``elapsed`` wall seconds."""
        f = self.fraction(t)
        full = round(f * self.width)
        eta = self.left(f, elapsed)
        to_go = f"~{eta:.1f} s left" if math.isfinite(eta) else "~? s left"
        where = (
            f"t = {t:.3g}/{self.t_end:.3g} s"
            if self.counter is None
            else f"{self.counter} {t:.0f}/{self.t_end:.0f}"
        )
        return (
            f"\r{self.label} [{'#' * full}{'.' * (self.width - full)}] {100 * f:5.1f}% "
            f"{where}, {elapsed:.1f} s elapsed, {to_go}"
        )

    def __call__(self, t: float) -> None:
        """Report that the integration has reached simulated time ``t`` [s]."""
        if self._first is None:
            self._first = (self.fraction(t), time.perf_counter() - self._t0)
        elapsed = self._elapsed()
        if elapsed is not None:
            self._draw(self.render(t, elapsed))


class StepProgress(_TerminalLine):
    """Progress of a run made of steps of unknown number, as one rewritten line.

    Call it with each step's message: on a terminal (or ``force``), once the run
    has taken ``delay`` seconds, it draws ``label: step k: message, 12.3 s elapsed``
    over the previous line; elsewhere it stays silent.

    Parameters
    ----------
    label : str
        The run's name (``"validate"``).
    stream : file, optional
        Where to draw; default ``sys.stderr``.
    delay : float
        Wall time [s] before the line first appears.
    force : bool
        Draw even if ``stream`` is not a terminal (tests).
    """

    def __init__(
        self,
        label: str,
        *,
        stream: TextIO | None = None,
        delay: float = 1.0,
        force: bool = False,
    ) -> None:
        super().__init__(stream, delay, force)
        self.label = label
        self.steps = 0
        self._width = 0

    def __call__(self, message: str) -> None:
        """Report that the step ``message`` begins."""
        self.steps += 1
        elapsed = self._elapsed()
        if elapsed is None:
            return
        text = f"{self.label}: step {self.steps}: {message}, {elapsed:.1f} s elapsed"
        self._draw("\r" + text.ljust(self._width))
        self._width = max(self._width, len(text))
