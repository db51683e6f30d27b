"""Joint torque inputs: piecewise-linear tables (compiled) and Python callables.

Every built-in input — zero, constant, step, bang-bang and a table read from CSV — is a
:class:`TorqueTable`: a piecewise-linear function of time through knots, with jumps
where a knot time repeats, held constant before the first and after the last knot.
Between two consecutive knot times it is linear, so the compiled integrator stops at
the knots and evaluates the torque inside its kernel exactly
(:meth:`TorqueTable.segments`). Any Python callable ``u(t, q, qd)`` is accepted as a
:class:`TorqueFunction` and integrated by SciPy instead.

Torque spec grammar (CLI ``--torque SPEC``; ``U`` lists have one value per joint, in
N m; times in s)::

    zero                        u = 0 (the default)
    constant:U1,U2,...          u = U for all t
    step:T:U1,U2,...            u = 0 for t < T, U for t >= T
    bang-bang:TS:TE:A1,A2,...   u = +A on [0, TS), -A on [TS, TE), 0 for t >= TE
    table:FILE.csv              piecewise linear through the rows of FILE.csv
                                (header t,u_1,..,u_n; t strictly increasing)
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm._validate import finite_vector
from flexarm.exceptions import ParameterError

__all__ = [
    "TorqueFunction",
    "TorqueInput",
    "TorqueTable",
    "as_torque",
    "bang_bang_torque",
    "constant_torque",
    "parse_torque_spec",
    "read_torque_table",
    "step_torque",
    "zero_torque",
]


@dataclass(frozen=True, kw_only=True, eq=False)
class TorqueTable:
    """Piecewise-linear joint torques ``u(t)`` [N m].

    Attributes
    ----------
    times : ndarray, shape (k,)
        Knot times [s], non-decreasing; a time given twice is a jump (the second
        value holds from that time on). No time may appear three times.
    values : ndarray, shape (k, n)
        Torques at the knots [N m], by knot then joint.
    description : str
        How the input was specified (its spec string), for reports.
    """

    times: FloatArray
    values: FloatArray
    description: str = "table"

    def __post_init__(self) -> None:
        t = np.array(self.times, dtype=float).ravel()
        v = np.array(self.values, dtype=float)
        if v.ndim == 1:
            v = v[:, None]
        if t.size == 0 or v.ndim != 2 or v.shape[0] != t.size:
            raise ParameterError(
                f"`values` must have one row per knot time: got {t.size} times and "
                f"values of shape {v.shape}"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ParameterError(
                "`times` and `values` of a torque table must be finite"
            )
        dt = np.diff(t)
        if np.any(dt < 0):
            raise ParameterError("`times` of a torque table must be non-decreasing")
        if np.any((dt[:-1] == 0) & (dt[1:] == 0)):
            raise ParameterError("`times` of a torque table may repeat at most twice")
        t.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "values", v)

    @property
    def n_joints(self) -> int:
        """Number of joint torques n."""
        return int(self.values.shape[1])

    def __call__(
        self, t: float, q: ArrayLike | None = None, qd: ArrayLike | None = None
    ) -> FloatArray:
        """Torques at time ``t`` [N m], shape (n,) (right-continuous at jumps)."""
        return self.evaluate(np.array([float(t)]))[0]

    def evaluate(self, t: ArrayLike) -> FloatArray:
        """Torques at times ``t`` [N m], shape (len(t), n), right-continuous."""
        tt = np.asarray(t, dtype=float).ravel()
        k = self.times.size
        out = np.empty((tt.size, self.n_joints))
        if k == 1:  # a constant (zero torque, n constants): no search, no masks
            out[:] = self.values[0]
            return out
        i = np.searchsorted(self.times, tt, side="right") - 1
        before = i < 0
        after = i >= k - 1
        inner = ~(before | after)
        out[before] = self.values[0]
        out[after] = self.values[-1]
        ii = i[inner]
        t0, t1 = self.times[ii], self.times[ii + 1]
        w = ((tt[inner] - t0) / (t1 - t0))[:, None]
        out[inner] = (1.0 - w) * self.values[ii] + w * self.values[ii + 1]
        return out

    def segments(
        self, t0: float, t1: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The input on [t0, t1] as linear pieces between its knots.

        Returns
        -------
        stops : ndarray, shape (s - 1,)
            Knot times strictly inside (t0, t1) [s]: where the integrator must stop.
        start : ndarray, shape (s,)
            Start time of each piece [s] (``t0``, then the stops).
        value : ndarray, shape (s, n)
            Torque at the start of each piece (right limit) [N m].
        slope : ndarray, shape (s, n)
            Rate of change on each piece [N m/s].
        """
        if self.times.size == 1 and not t0 < self.times[0] < t1:
            # a constant (zero torque, n constants): one piece, what the fit gives
            value = self.values.copy()
            return np.zeros(0), np.array([float(t0)]), value, np.zeros_like(value)
        # sorted distinct knots (not np.unique: it imports numpy.ma, ~50 ms of start)
        inner = np.array(sorted(set(self.times[(self.times > t0) & (self.times < t1)])))
        edges = np.concatenate([[t0], inner, [t1]])
        a, b = edges[:-1], edges[1:]
        # the function is linear on each piece: fit the line through two inner points
        # (the second as 2 (b - a) / 3: it rounds unlike 2 * third), both in one call
        third = (b - a) / 3.0
        u = self.evaluate(np.concatenate([a + third, a + 2.0 * (b - a) / 3.0]))
        ua, ub = u[: a.size], u[a.size :]
        slope = (ub - ua) / third[:, None]
        value = ua - slope * third[:, None]
        return (
            np.ascontiguousarray(inner),
            np.ascontiguousarray(a),
            np.ascontiguousarray(value),
            np.ascontiguousarray(slope),
        )

    def is_zero_on(self, joint: int) -> bool:
        """True if joint ``joint`` (0-based) never gets a torque."""
        return bool((self.values[:, joint] == 0.0).all())


@dataclass(frozen=True, kw_only=True, eq=False)
class TorqueFunction:
    """A torque law given as a Python callable ``u(t, q, qd)`` [N m].

    Attributes
    ----------
    function : callable
        ``function(t, q, qd) -> array_like, shape (n,)``; ``t`` [s], ``q`` (n_q,),
        ``qd`` (n_q,). Entries for held joints have no effect.
    n_joints : int
        Number of joints n (the length the callable must return).
    description : str
        For reports.
    """

    function: Callable[[float, FloatArray, FloatArray], ArrayLike]
    n_joints: int
    description: str = field(default="callable")

    def __call__(self, t: float, q: FloatArray, qd: FloatArray) -> FloatArray:
        """Torques [N m], shape (n,); checked for shape."""
        u = np.asarray(self.function(t, q, qd), dtype=float).reshape(-1)
        if u.shape != (self.n_joints,):
            raise ParameterError(
                f"`torque` callable must return {self.n_joints} values (one per "
                f"joint); got shape {u.shape}"
            )
        return u


TorqueInput = TorqueTable | TorqueFunction


def _vector(name: str, values: ArrayLike, n_joints: int) -> FloatArray:
    return finite_vector(name, values, n_joints, "one per joint")


def _time(name: str, value: object, *, positive: bool = False) -> float:
    try:
        t = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise ParameterError(f"`{name}` must be a time in s; got {value!r}") from err
    if not math.isfinite(t) or t < 0 or (positive and t == 0):
        bound = "> 0" if positive else ">= 0"
        raise ParameterError(f"`{name}` must be finite and {bound} s; got {value!r}")
    return t


def zero_torque(n_joints: int) -> TorqueTable:
    """``u = 0`` for all t, shape (n,) (one immutable table per ``n``, shared)."""
    return _zero_torque(n_joints)


@cache
def _zero_torque(n_joints: int) -> TorqueTable:
    return TorqueTable(
        times=np.zeros(1), values=np.zeros((1, n_joints)), description="zero"
    )


def constant_torque(values: ArrayLike) -> TorqueTable:
    """``u = values`` [N m] for all t."""
    v = np.array(values, dtype=float).reshape(-1)
    u = _vector("torque", v, v.size)
    return TorqueTable(
        times=np.zeros(1),
        values=u[None, :],
        description="constant:" + ",".join(f"{x:g}" for x in u),
    )


def step_torque(time: float, values: ArrayLike) -> TorqueTable:
    """``u = 0`` before ``time`` [s], ``values`` [N m] from then on."""
    v = np.array(values, dtype=float).reshape(-1)
    u = _vector("torque", v, v.size)
    t = _time("step time", time)
    return TorqueTable(
        times=np.array([t, t]),
        values=np.vstack([np.zeros_like(u), u]),
        description=f"step:{t:g}:" + ",".join(f"{x:g}" for x in u),
    )


def bang_bang_torque(
    switch_time: float, end_time: float, amplitude: ArrayLike
) -> TorqueTable:
    """``+amplitude`` on [0, switch_time), ``-amplitude`` until ``end_time``, then 0.

    Parameters
    ----------
    switch_time, end_time : float
        Switching and end times [s], ``0 < switch_time < end_time``.
    amplitude : array_like, shape (n,)
        Torque amplitude of each joint [N m].
    """
    a = np.array(amplitude, dtype=float).reshape(-1)
    a = _vector("torque", a, a.size)
    ts = _time("switch time", switch_time, positive=True)
    te = _time("end time", end_time, positive=True)
    if not te > ts:
        raise ParameterError(
            f"bang-bang `end time` must be after the `switch time`; got {ts:g}, {te:g}"
        )
    z = np.zeros_like(a)
    return TorqueTable(
        times=np.array([0.0, ts, ts, te, te]),
        values=np.vstack([a, a, -a, -a, z]),
        description=f"bang-bang:{ts:g}:{te:g}:" + ",".join(f"{x:g}" for x in a),
    )


def read_torque_table(path: str | Path, n_joints: int) -> TorqueTable:
    """Read a piecewise-linear torque table from CSV.

    Parameters
    ----------
    path : str or Path
        CSV file with a header row ``t,u_1,..,u_n`` and one row per knot: time [s]
        strictly increasing, torques [N m]. ``#`` starts a comment line.
    n_joints : int
        Number of joints n (the number of ``u`` columns required).

    Returns
    -------
    TorqueTable

    Raises
    ------
    ParameterError
        Wrong columns, non-numeric entries, non-increasing time.
    FileNotFoundError
        No such file.
    """
    p = Path(path)
    with p.open(newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ParameterError(f"`torque table` {p.name} is empty")
    header = [h.strip() for h in rows[0]]
    expected = ["t"] + [f"u_{i + 1}" for i in range(n_joints)]
    if header != expected:
        raise ParameterError(
            f"`torque table` {p.name} must have the columns {','.join(expected)} "
            f"({n_joints + 1} columns); got {','.join(header)}"
        )
    data = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(expected):
            raise ParameterError(
                f"`torque table` {p.name} row {line} must have {len(expected)} "
                f"columns; got {len(row)}"
            )
        try:
            data.append([float(x) for x in row])
        except ValueError as err:
            raise ParameterError(
                f"`torque table` {p.name} row {line} must be numbers; got {row}"
            ) from err
    if not data:
        raise ParameterError(f"`torque table` {p.name} has no data rows")
    arr = np.array(data)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"`torque table` {p.name} must hold finite numbers")
    bad = np.nonzero(np.diff(arr[:, 0]) <= 0)[0]
    if bad.size:
        raise ParameterError(
            f"`torque table` {p.name}: `t` must be strictly increasing; row "
            f"{bad[0] + 3} has t = {arr[bad[0] + 1, 0]:g} after {arr[bad[0], 0]:g}"
        )
    return TorqueTable(times=arr[:, 0], values=arr[:, 1:], description=f"table:{p}")


def parse_torque_spec(
    spec: str, n_joints: int, *, base_dir: str | Path | None = None
) -> TorqueTable:
    """Parse a torque spec string (grammar in the module docstring).

    Parameters
    ----------
    spec : str
        ``zero``, ``constant:U1,..``, ``step:T:U1,..``, ``bang-bang:TS:TE:A1,..`` or
        ``table:FILE.csv``.
    n_joints : int
        Number of joints n.
    base_dir : str or Path, optional
        Directory that a relative table path is taken from (default: the current one).

    Returns
    -------
    TorqueTable
        For ``table:FILE.csv``, that of :func:`read_torque_table`, whose errors
        (a bad table, no such file) it raises too.

    Raises
    ------
    ParameterError
        A spec that does not parse, or the wrong number of values.
    """
    if not isinstance(spec, str):
        raise ParameterError(f"`torque` spec must be a string; got {spec!r}")
    text = spec.strip()
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    grammar = (
        "zero | constant:U1,.. | step:T:U1,.. | bang-bang:TS:TE:A1,.. | table:FILE.csv"
    )

    def values(s: str) -> FloatArray:
        parts = [p.strip() for p in s.split(",")]
        try:
            v = np.array([float(p) for p in parts])
        except ValueError as err:
            raise ParameterError(
                f"`torque` values must be {n_joints} comma-separated numbers (N m); "
                f"got {s!r}"
            ) from err
        return _vector("torque", v, n_joints)

    if kind == "zero" and not rest:
        return zero_torque(n_joints)
    if kind == "constant" and rest:
        out = constant_torque(values(rest))
    elif kind == "step" and rest.count(":") == 1:
        t, u = rest.split(":")
        out = step_torque(_time("torque step time", t), values(u))
    elif kind == "bang-bang" and rest.count(":") == 2:
        ts, te, a = rest.split(":")
        out = bang_bang_torque(
            _time("torque switch time", ts, positive=True),
            _time("torque end time", te, positive=True),
            values(a),
        )
    elif kind == "table" and rest.strip():
        p = Path(rest.strip())
        if base_dir is not None and not p.is_absolute():
            p = Path(base_dir) / p
        out = read_torque_table(p, n_joints)
    else:
        raise ParameterError(f"`torque` spec must be one of {grammar}; got {spec!r}")
    return TorqueTable(times=out.times, values=out.values, description=text)


def as_torque(torque: object, n_joints: int) -> TorqueInput:
    """Normalise the ``torque`` argument of :func:`~flexarm.simulation.run`.

    Parameters
    ----------
    torque : None, str, array_like, TorqueTable, TorqueFunction or callable
        ``None`` = zero; a spec string; n numbers = constant torques [N m]; a table;
        a callable ``u(t, q, qd)``.
    n_joints : int
        Number of joints n.

    Returns
    -------
    TorqueTable or TorqueFunction
    """
    if torque is None:
        return zero_torque(n_joints)
    if isinstance(torque, str):
        return parse_torque_spec(torque, n_joints)
    if isinstance(torque, TorqueTable):
        if torque.n_joints != n_joints:
            raise ParameterError(
                f"`torque` table must have {n_joints} columns (one per joint); "
                f"got {torque.n_joints}"
            )
        return torque
    if isinstance(torque, TorqueFunction):
        if torque.n_joints != n_joints:
            raise ParameterError(f"`torque` function must give {n_joints} values")
        return torque
    if callable(torque):
        name = getattr(torque, "__name__", type(torque).__name__)
        return TorqueFunction(
            function=torque, n_joints=n_joints, description=f"callable:{name}"
        )
    if isinstance(torque, Sequence | np.ndarray):
        return constant_torque(_vector("torque", torque, n_joints))
    raise ParameterError(
        "`torque` must be None, a spec string, n numbers, a TorqueTable or a callable "
        f"u(t, q, qd); got {type(torque).__name__}"
    )
