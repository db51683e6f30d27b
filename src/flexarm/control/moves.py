"""Rest-to-rest moves, shaped moves and the rigid feed-forward torque (MODEL.md §7).

A move starts at ``t = 0`` at rest at ``start`` (default: stretched, ``theta = 0``)
and reaches ``target`` at rest at ``t = T``, with the normalised profile ``s(tau)``,
``tau = t / T``, ``theta_ref(t) = start + (target - start) s(t / T)``:

- ``"bang-bang"``: ``s = 2 tau^2`` for ``tau <= 1/2``, ``1 - 2 (1 - tau)^2`` after
  (acceleration ``+4 D / T^2`` for ``T/2``, then ``-4 D / T^2``;
  ``D = target - start``);
- ``"cycloidal"``: ``s = tau - sin(2 pi tau) / (2 pi)``.

``s = 0`` before ``t = 0`` and ``1`` after ``T``; the acceleration is taken
right-continuous where it jumps (``+4 D / T^2`` at ``t = 0``). A shaped move
(:func:`shaped`) is ``sum_k A_k theta_ref(t - t_k)``, ending at
``move_end = T + t_last``; :func:`reference_data` packs either for the compiled
evaluator :func:`flexarm.simulation._reference.reference_at`.

With free shafts a move is driven open loop by
:func:`flexarm.control.feedforward.rigid_feedforward`, the torque the rigid,
undeformed arm needs to follow the reference.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from flexarm import _validate as v
from flexarm._typing import ArrayLike, FloatArray
from flexarm.control._equality import FieldsEqual
from flexarm.control.impulses import Shaper
from flexarm.exceptions import ParameterError
from flexarm.simulation._reference import (
    KIND_CYCLOIDS,
    KIND_PIECEWISE,
    ReferenceData,
)

__all__ = [
    "PROFILES",
    "MoveProfile",
    "ShapedMove",
    "reference_data",
    "shaped",
]

#: The move profiles (MODEL.md §7).
PROFILES = ("bang-bang", "cycloidal")

#: Breakpoints closer than this fraction of ``move_end`` are merged.
_BREAK_RTOL = 1e-12


def _angles(name: str, value: ArrayLike, size: int | None = None) -> FloatArray:
    out = np.array(value, dtype=float)
    if out.ndim != 1 or out.size == 0:
        raise ParameterError(f"`{name}` must be a 1-D array of angles; got {out!r}")
    if size is not None and out.size != size:
        raise ParameterError(f"`{name}` must have {size} entries; got {out.size}")
    if not np.all(np.isfinite(out)):
        raise ParameterError(f"`{name}` must be finite; got {out.tolist()}")
    out.setflags(write=False)
    return out


def _profile(tau: FloatArray, profile: str, order: int) -> FloatArray:
    """``d^order s / d tau^order`` of the normalised profile at ``tau`` (any shape)."""
    inside = (tau >= 0.0) & (tau < 1.0)
    if profile == "bang-bang":
        first = tau <= 0.5
        if order == 0:
            val = np.where(first, 2.0 * tau**2, 1.0 - 2.0 * (1.0 - tau) ** 2)
        elif order == 1:
            val = np.where(first, 4.0 * tau, 4.0 * (1.0 - tau))
        else:
            val = np.where(tau < 0.5, 4.0, -4.0)
    else:
        arg = 2.0 * math.pi * tau
        if order == 0:
            val = tau - np.sin(arg) / (2.0 * math.pi)
        elif order == 1:
            val = 1.0 - np.cos(arg)
        else:
            val = 2.0 * math.pi * np.sin(arg)
    after = 1.0 if order == 0 else 0.0
    return np.where(inside, val, np.where(tau >= 1.0, after, 0.0))


@dataclass(frozen=True, kw_only=True, eq=False)
class MoveProfile(FieldsEqual):
    """A rest-to-rest move of the shaft angles (MODEL.md §7), validated.

    Attributes
    ----------
    target : ndarray, shape (n,)
        Absolute target shaft angles ``A`` [rad] (read-only).
    move_time : float
        Duration ``T`` [s], > 0.
    profile : str
        ``"bang-bang"`` or ``"cycloidal"``.
    start : ndarray, shape (n,)
        Shaft angles [rad] at ``t <= 0`` (default zeros: the stretched arm).

    Examples
    --------
    >>> m = MoveProfile(target=[0.2, 0.1], move_time=1.0)
    >>> m.theta(0.5).tolist(), m.theta_ddot(0.25).tolist()
    ([0.1, 0.05], [0.8, 0.4])
    """

    target: FloatArray
    move_time: float
    profile: str = "bang-bang"
    start: FloatArray | None = None

    def __post_init__(self) -> None:
        target = _angles("target", self.target)
        start = np.zeros(target.size) if self.start is None else self.start
        start = _angles("start", start, target.size)
        if self.profile not in PROFILES:
            raise ParameterError(
                f"`profile` must be one of {', '.join(PROFILES)}; got {self.profile!r}"
            )
        object.__setattr__(self, "target", target)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "move_time", v.positive("move_time", self.move_time))

    @property
    def n_joints(self) -> int:
        """Number of shafts n."""
        return int(self.target.size)

    @property
    def move_end(self) -> float:
        """When the reference reaches the target [s] (``T``)."""
        return self.move_time

    def _eval(self, t: ArrayLike, order: int) -> FloatArray:
        tt = np.asarray(t, dtype=float)
        T = self.move_time
        s = _profile(tt / T, self.profile, order) / T**order
        d = (self.target - self.start).reshape((-1,) + (1,) * tt.ndim)  # type: ignore[operator]
        out = d * s
        if order == 0:
            out = out + self.start.reshape(d.shape)  # type: ignore[union-attr]
        return out

    def theta(self, t: ArrayLike) -> FloatArray:
        """Reference shaft angles [rad]: shape (n,) for scalar ``t``, else
        ``(n, *t.shape)``."""
        return self._eval(t, 0)

    def theta_dot(self, t: ArrayLike) -> FloatArray:
        """Reference rates [rad/s], shaped as :meth:`theta`."""
        return self._eval(t, 1)

    def theta_ddot(self, t: ArrayLike) -> FloatArray:
        """Reference accelerations [rad/s^2], shaped as :meth:`theta`.

        Bang-bang: ``+4 D / T^2`` on ``[0, T/2)``, ``-4 D / T^2`` on ``[T/2, T)``
        (right-continuous at the jumps), zero elsewhere.
        """
        return self._eval(t, 2)


@dataclass(frozen=True, kw_only=True, eq=False)
class ShapedMove(FieldsEqual):
    """A move convolved with an input shaper: ``sum_k A_k theta_ref(t - t_k)``.

    Attributes
    ----------
    move : MoveProfile
        The unshaped move.
    shaper : Shaper
        The impulse sequence ``(t_k, A_k)``.
    """

    move: MoveProfile
    shaper: Shaper

    def __post_init__(self) -> None:
        if not isinstance(self.move, MoveProfile):
            raise ParameterError(f"`move` must be a MoveProfile; got {self.move!r}")
        if not isinstance(self.shaper, Shaper):
            raise ParameterError(f"`shaper` must be a Shaper; got {self.shaper!r}")

    @property
    def n_joints(self) -> int:
        """Number of shafts n."""
        return self.move.n_joints

    @property
    def target(self) -> FloatArray:
        """Target shaft angles [rad], shape (n,)."""
        return self.move.target

    @property
    def start(self) -> FloatArray:
        """Start shaft angles [rad], shape (n,)."""
        return self.move.start  # type: ignore[return-value]

    @property
    def move_end(self) -> float:
        """When the shaped reference ends [s]: ``T + t_last``."""
        return self.move.move_time + self.shaper.duration

    def _conv(self, fn: Callable[[FloatArray], FloatArray], t: ArrayLike) -> FloatArray:
        tt = np.asarray(t, dtype=float)
        out = np.zeros((self.n_joints, *tt.shape))
        for a_k, t_k in zip(self.shaper.amplitudes, self.shaper.times, strict=True):
            out = out + a_k * fn(tt - t_k)
        return out

    def theta(self, t: ArrayLike) -> FloatArray:
        """Shaped reference angles [rad]: shape (n,) or ``(n, *t.shape)``."""
        return self._conv(self.move.theta, t)

    def theta_dot(self, t: ArrayLike) -> FloatArray:
        """Shaped reference rates [rad/s], shaped as :meth:`theta`."""
        return self._conv(self.move.theta_dot, t)

    def theta_ddot(self, t: ArrayLike) -> FloatArray:
        """Shaped reference accelerations [rad/s^2], shaped as :meth:`theta`."""
        return self._conv(self.move.theta_ddot, t)


def shaped(move: MoveProfile, shaper: Shaper | None) -> MoveProfile | ShapedMove:
    """The move convolved with ``shaper`` (``move`` itself for ``None``).

    Parameters
    ----------
    move : MoveProfile
    shaper : Shaper or None

    Returns
    -------
    ShapedMove or MoveProfile
        ``sum_k A_k theta_ref(t - t_k)`` and its rates; ``move_end = T + t_last``.
    """
    if not isinstance(move, MoveProfile):
        raise ParameterError(f"`move` must be a MoveProfile; got {move!r}")
    return move if shaper is None else ShapedMove(move=move, shaper=shaper)


def check_reference(reference: object) -> MoveProfile | ShapedMove:
    """``reference`` if it is a move (shaped or not), else ``ParameterError``."""
    if not isinstance(reference, MoveProfile | ShapedMove):
        raise ParameterError(
            f"`reference` must be a MoveProfile or a ShapedMove; got {reference!r}"
        )
    return reference


def reference_data(reference: MoveProfile | ShapedMove) -> ReferenceData:
    """Pack a (shaped) move as arrays for the compiled evaluator.

    Parameters
    ----------
    reference : MoveProfile or ShapedMove

    Returns
    -------
    ReferenceData
        Bang-bang: the exact piecewise-quadratic form (breakpoints at ``t_k``,
        ``t_k + T/2``, ``t_k + T``; coincident ones merged). Cycloidal: the impulses,
        ``T``, ``start`` and ``target``. Evaluate it with
        :func:`flexarm.simulation._reference.reference_at`.
    """
    ref = check_reference(reference)
    move = ref.move if isinstance(ref, ShapedMove) else ref
    if isinstance(ref, ShapedMove):
        times, amps = ref.shaper.times.copy(), ref.shaper.amplitudes.copy()
    else:
        times, amps = np.zeros(1), np.ones(1)
    n, T = move.n_joints, move.move_time
    start = np.array(move.start, dtype=float)
    target = np.array(move.target, dtype=float)
    if move.profile == "bang-bang":
        pts = np.concatenate([times, times + 0.5 * T, times + T])
    else:
        pts = np.concatenate([times, times + T])
    pts = np.sort(pts)
    keep = np.concatenate(([True], np.diff(pts) > _BREAK_RTOL * ref.move_end))
    breaks = pts[keep]
    breaks[-1] = max(breaks[-1], ref.move_end)
    if move.profile == "bang-bang":
        left, mid = breaks[:-1], 0.5 * (breaks[:-1] + breaks[1:])
        theta0 = np.ascontiguousarray(ref.theta(left).T)
        theta_dot0 = np.ascontiguousarray(ref.theta_dot(left).T)
        theta_ddot = np.ascontiguousarray(ref.theta_ddot(mid).T)
        kind = KIND_PIECEWISE
    else:
        theta0 = theta_dot0 = theta_ddot = np.zeros((0, n))
        kind = KIND_CYCLOIDS
    return ReferenceData(
        kind=kind,
        start=start,
        target=target,
        move_time=float(T),
        times=np.ascontiguousarray(times, dtype=float),
        amplitudes=np.ascontiguousarray(amps, dtype=float),
        breaks=np.ascontiguousarray(breaks, dtype=float),
        theta0=theta0,
        theta_dot0=theta_dot0,
        theta_ddot=theta_ddot,
    )
