"""The impulse sequence of an input shaper: :class:`Shaper`.

See :mod:`flexarm.control.shapers` for the designs (ZV, ZVD, ZVDD, EI) and
:mod:`flexarm.control.sensitivity` for the residual vibration (MODEL.md §7).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from flexarm import _validate as checks
from flexarm import _validate as v
from flexarm._typing import FloatArray
from flexarm.control._equality import FieldsEqual
from flexarm.control.sensitivity import (
    InsensitivityBand,
    insensitivity_band,
    residual_vibration,
)
from flexarm.exceptions import ParameterError

__all__ = ["Shaper"]

#: Relative tolerance on ``sum A_k = 1`` and for merging coincident impulse times.
_SUM_RTOL = 1e-9
_MERGE_RTOL = 1e-10


def _readonly(values: ArrayLike, name: str) -> FloatArray:
    out = np.array(values, dtype=float).reshape(-1)
    if not np.all(np.isfinite(out)):
        raise ParameterError(f"`{name}` must be finite; got {out.tolist()}")
    out.setflags(write=False)
    return out


@dataclass(frozen=True, kw_only=True, eq=False)
class Shaper(FieldsEqual):
    """An impulse sequence (input shaper), validated on construction.

    Attributes
    ----------
    type : str
        Shaper type (``"zv"``, ``"zvd"``, ``"zvdd"``, ``"ei"``, or ``"a*b"`` for a
        convolution of different types).
    times : ndarray, shape (n,)
        Impulse times [s], strictly ascending, the first exactly 0 (read-only).
    amplitudes : ndarray, shape (n,)
        Impulse amplitudes [-], summing to 1 (read-only).
    design_frequencies_hz : tuple of float
        Undamped natural frequencies [Hz] of the modes designed for, one per mode.
    design_damping : tuple of float
        Their damping ratios [-], one per mode.
    vtol : float or None
        Vibration tolerance [-] of an EI design (None for the others).
    """

    type: str
    times: FloatArray
    amplitudes: FloatArray
    design_frequencies_hz: tuple[float, ...] = ()
    design_damping: tuple[float, ...] = ()
    vtol: float | None = field(default=None)

    def __post_init__(self) -> None:
        t = _readonly(self.times, "times")
        a = _readonly(self.amplitudes, "amplitudes")
        if t.size == 0 or t.shape != a.shape:
            raise ParameterError(
                "`times` and `amplitudes` must be non-empty and of one length; got "
                f"{t.size} and {a.size}"
            )
        if abs(t[0]) > 1e-12 * max(1.0, abs(t[-1])) or np.any(np.diff(t) <= 0.0):
            raise ParameterError(
                f"`times` must ascend strictly from 0 s; got {t.tolist()}"
            )
        if abs(a.sum() - 1.0) > _SUM_RTOL:
            raise ParameterError(f"`amplitudes` must sum to 1; got {a.sum():.12g}")
        t = t.copy()
        t[0] = 0.0
        t.setflags(write=False)
        freqs = tuple(
            v.positive("design_frequencies_hz", f) for f in self.design_frequencies_hz
        )
        zetas = tuple(
            checks.damping_ratio("design_damping", z) for z in self.design_damping
        )
        if len(freqs) != len(zetas):
            raise ParameterError(
                "`design_frequencies_hz` and `design_damping` must have one entry per "
                f"mode; got {len(freqs)} and {len(zetas)}"
            )
        vtol = (
            None if self.vtol is None else checks.vibration_tolerance("vtol", self.vtol)
        )
        object.__setattr__(self, "type", str(self.type))
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "amplitudes", a)
        object.__setattr__(self, "design_frequencies_hz", freqs)
        object.__setattr__(self, "design_damping", zetas)
        object.__setattr__(self, "vtol", vtol)

    @property
    def n_impulses(self) -> int:
        """Number of impulses."""
        return int(self.times.size)

    @property
    def duration(self) -> float:
        """Time of the last impulse [s]: how much the shaper lengthens a command."""
        return float(self.times[-1])

    def convolve(self, other: Shaper) -> Shaper:
        """The shaper of both: every pair of impulses, coincident times merged.

        Parameters
        ----------
        other : Shaper

        Returns
        -------
        Shaper
            Impulses ``A_i B_j`` at ``t_i + s_j`` (times closer than 1e-10 of the
            duration merged: amplitudes added, at their amplitude-weighted mean
            time); the design modes of both, ``self``'s first. The type is the
            common type, or ``"self*other"``.
        """
        if not isinstance(other, Shaper):
            raise ParameterError(f"`other` must be a Shaper; got {type(other)!r}")
        t = np.add.outer(self.times, other.times).ravel()
        a = np.multiply.outer(self.amplitudes, other.amplitudes).ravel()
        order = np.argsort(t, kind="stable")
        t, a = t[order], a[order]
        tol = _MERGE_RTOL * max(1.0, float(t[-1]))
        starts = np.concatenate(([True], np.diff(t) > tol))
        group = np.cumsum(starts) - 1
        merged_a = np.bincount(group, weights=a)
        # a group's impulse at its amplitude-weighted mean time (the first time
        # plus the mean offset: exactly that time when all coincide): the merge
        # then changes the shaper's response by O((w dt)^2), not O(w dt); a group
        # whose amplitudes cancel keeps its first time
        first = t[starts]
        moment = np.bincount(group, weights=a * (t - first[group]))
        weight = np.bincount(group, weights=np.abs(a))
        sound = np.abs(merged_a) > 1e-9 * weight
        merged_t = first + np.divide(
            moment, merged_a, out=np.zeros_like(first), where=sound
        )
        kind = self.type if self.type == other.type else f"{self.type}*{other.type}"
        vtols = {s.vtol for s in (self, other) if s.vtol is not None}
        return Shaper(
            type=kind,
            times=merged_t,
            amplitudes=merged_a / merged_a.sum(),
            design_frequencies_hz=self.design_frequencies_hz
            + other.design_frequencies_hz,
            design_damping=self.design_damping + other.design_damping,
            vtol=vtols.pop() if len(vtols) == 1 else None,
        )

    def _default_damping(self, damping: ArrayLike | None) -> ArrayLike:
        if damping is not None:
            z = np.asarray(damping, dtype=float)
            if np.any(~(z >= 0.0) | ~(z < 1.0)):
                raise ParameterError(
                    f"`damping` must be damping ratios in [0, 1); got {z.tolist()}"
                )
            return z
        return min(self.design_damping) if self.design_damping else 0.0

    def sensitivity(
        self, frequencies_hz: ArrayLike, damping: ArrayLike | None = None
    ) -> FloatArray:
        """The residual vibration ``V`` [-] of a mode at each frequency.

        Parameters
        ----------
        frequencies_hz : array_like
            Undamped natural frequencies [Hz] of the mode driven, any shape.
        damping : array_like, optional
            Its damping ratio(s) [-] in [0, 1) (default: the smallest design damping).

        Returns
        -------
        ndarray
            ``V(omega)`` of Singer & Seering (1990) as a fraction (1 = unshaped), the
            shape of ``frequencies_hz`` broadcast against ``damping``; see
            :func:`flexarm.control.sensitivity.residual_vibration`.
        """
        f = np.asarray(frequencies_hz, dtype=float)
        if np.any(~np.isfinite(f)) or np.any(f < 0.0):
            raise ParameterError("`frequencies_hz` must be finite and >= 0")
        return residual_vibration(
            self.times, self.amplitudes, f, self._default_damping(damping)
        )

    def insensitivity(
        self,
        level: float = 0.05,
        *,
        frequency_hz: float | None = None,
        damping: float | None = None,
    ) -> InsensitivityBand:
        """The band of ``f / frequency_hz`` around 1 in which ``V <= level``.

        Parameters
        ----------
        level : float
            Vibration level [-] in (0, 1); 0.05 = the 5 % insensitivity.
        frequency_hz : float, optional
            Reference frequency [Hz] (default: the first design frequency).
        damping : float, optional
            Damping ratio [-] of the mode (default: the smallest design damping).

        Returns
        -------
        InsensitivityBand
            ``low``, ``high`` and ``width`` in ``f / frequency_hz``.
        """
        level = checks.vibration_tolerance("level", level)
        if frequency_hz is None:
            if not self.design_frequencies_hz:
                raise ParameterError("`frequency_hz` is needed (no design frequency)")
            frequency_hz = self.design_frequencies_hz[0]
        f0 = v.positive("frequency_hz", frequency_hz)
        z = float(np.asarray(self._default_damping(damping), dtype=float))
        return insensitivity_band(self.times, self.amplitudes, f0, z, level)

    def shape(self, reference: Callable[[Any], Any]) -> Callable[[Any], Any]:
        """The shaped command ``t -> sum_k A_k reference(t - t_k)``.

        Parameters
        ----------
        reference : callable
            ``reference(t)`` of a float or an array of times [s] (it must accept
            ``t < 0``: a move is at its start value there). Its values may have any
            shape that broadcasts with the time argument's (e.g. angles [rad]).

        Returns
        -------
        callable
            Vectorised like ``reference``; constant after ``T + duration`` if the
            reference is constant after ``T``.
        """
        if not callable(reference):
            raise ParameterError(f"`reference` must be callable; got {reference!r}")
        times = tuple(float(t) for t in self.times)
        amps = tuple(float(a) for a in self.amplitudes)

        def shaped(t: Any) -> Any:
            tt = np.asarray(t, dtype=float)
            out = amps[0] * np.asarray(reference(tt - times[0]), dtype=float)
            for a_k, t_k in zip(amps[1:], times[1:], strict=True):
                out = out + a_k * np.asarray(reference(tt - t_k), dtype=float)
            return out

        shaped.__doc__ = f"`reference` shaped by a {self.type} shaper."
        return shaped

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict: type, times [s], amplitudes, duration [s], modes."""
        return {
            "type": self.type,
            "times": [float(t) for t in self.times],
            "amplitudes": [float(a) for a in self.amplitudes],
            "duration": self.duration,
            "design_frequencies_hz": list(self.design_frequencies_hz),
            "design_damping": list(self.design_damping),
            "vtol": self.vtol,
        }
