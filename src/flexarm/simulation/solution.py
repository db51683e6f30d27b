"""The result of a simulation: time series, derived outputs, CSV export with units."""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flexarm._typing import FloatArray

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from flexarm.dynamics.model import ArmModel
    from flexarm.plotting.animation import ArmAnimation

__all__ = [
    "CSV_ROWS_PER_WRITE",
    "CsvWriter",
    "Solution",
    "column_count",
    "contract_columns",
    "metadata_path",
    "write_csv",
]

#: Rows formatted and written at a time (bounds the memory of writing a CSV).
CSV_ROWS_PER_WRITE = 20_000


def contract_columns(n_links: int) -> tuple[str, ...]:
    """The columns every CSV of :meth:`Solution.to_csv` starts with, in order.

    ``t, theta_1..theta_n, beta_2..beta_n, tip_deflection, tip_x, tip_y, energy``
    (a contract of the CLI; more columns follow).
    """
    return (
        "t",
        *(f"theta_{i + 1}" for i in range(n_links)),
        *(f"beta_{i + 1}" for i in range(1, n_links)),
        "tip_deflection",
        "tip_x",
        "tip_y",
        "energy",
    )


def column_count(n_links: int, n_q: int, held: bool) -> int:
    """How many columns :meth:`Solution.columns` has (the CSV's width).

    The contract (:func:`contract_columns`), ``kinetic_energy``,
    ``potential_energy``, ``beta_1``, ``y_i_tip`` (n), the modal coordinates
    (``n_q - n``), the rates (``n_q``), ``u_i`` (n) and, if a shaft is ``held``,
    ``hold_torque_i`` (n).
    """
    n = n_links
    return len(contract_columns(n)) + 3 + n + (n_q - n) + n_q + n + (n if held else 0)


def metadata_path(csv_path: str | Path) -> Path:
    """The sidecar of a CSV file: ``run.csv`` -> ``run.meta.json``."""
    p = Path(csv_path)
    return p.with_name(p.stem + ".meta.json")


def _open_raw(path: Path) -> Any:
    """The unbuffered binary file a :class:`CsvWriter` writes (replaced in tests)."""
    return open(path, "wb", buffering=0)


class CsvWriter:
    """A CSV file written a block of rows at a time, cut at a whole row on failure.

    The text is that of :func:`write_csv`: a header row of the names, then one row
    per sample (``%.10g``, ``\\r\\n``). When a write fails (a full disk, ``OSError``
    ``ENOSPC``), the file is truncated after the last row written in full, so it
    stays a valid CSV of the samples before; the error is raised again.

    Parameters
    ----------
    path : str or Path
        The CSV file (created or replaced).

    Attributes
    ----------
    rows : int
        Rows written in full (without the header).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.rows = 0
        self._fh = _open_raw(self.path)
        self._size = 0  # bytes written in full rows

    def header(self, names: list[str]) -> None:
        """Write the header row."""
        buf = io.StringIO(newline="")
        csv.writer(buf).writerow(names)
        self._write(buf.getvalue().encode(), 0)

    def write(self, columns: dict[str, tuple[FloatArray, str, str]]) -> None:
        """Append the rows of ``columns`` (name -> (values (k,), unit, description))."""
        table = np.column_stack([c for c, _, _ in columns.values()])
        if not table.shape[0]:
            return
        row_format = ",".join(["%.10g"] * table.shape[1])  # = f"{x:.10g}"
        for i0 in range(0, table.shape[0], CSV_ROWS_PER_WRITE):
            block = table[i0 : i0 + CSV_ROWS_PER_WRITE].tolist()
            text = "".join(row_format % tuple(r) + "\r\n" for r in block)
            self._write(text.encode(), len(block))

    def _write(self, data: bytes, rows: int) -> None:
        view = memoryview(data)
        done = 0
        try:
            while done < len(data):
                k = self._fh.write(view[done:])
                done += len(data) - done if k is None else k
        except OSError:
            # keep the rows written in full: cut after the last complete one
            whole = data.rfind(b"\n", 0, done) + 1
            self._size += whole
            self.rows += data.count(b"\n", 0, whole) if rows else 0
            try:
                self._fh.truncate(self._size)
            finally:
                self.close()
            raise
        self._size += len(data)
        self.rows += rows

    def close(self) -> None:
        """Close the file (again: no-op)."""
        if not self._fh.closed:
            self._fh.close()


def write_csv(
    path: str | Path,
    columns: dict[str, tuple[FloatArray, str, str]],
    metadata: dict[str, Any] | None = None,
) -> Path:
    """Write ``columns`` (name -> (values (n_t,), unit, description)) as CSV.

    A header row of the names, then one row per sample (``%.10g``, ``\\r\\n``), none
    when the columns are empty (:class:`CsvWriter`, a block of rows at a time);
    with ``metadata``, also :func:`metadata_path` ``(path)``: ``metadata`` as
    indented JSON. Returns the CSV path.

    Raises
    ------
    OSError
        The file cannot be written (``ENOSPC``: the disk is full; the CSV then holds
        the rows written in full, see :class:`CsvWriter`).
    """
    p = Path(path)
    writer = CsvWriter(p)
    try:
        writer.header(list(columns))
        writer.write(columns)
    finally:
        writer.close()
    if metadata is not None:
        write_metadata(p, metadata)
    return p


def write_metadata(csv_path: str | Path, metadata: dict[str, Any]) -> Path:
    """Write the sidecar :func:`metadata_path` ``(csv_path)``: indented JSON."""
    side = metadata_path(csv_path)
    side.write_text(json.dumps(metadata, indent=2) + "\n")
    return side


def _shafts_label(held: tuple[bool, ...], free: np.ndarray) -> str:
    n = len(held)
    if not any(held):
        return "free"
    if all(held):
        soft = [i + 1 for i in range(n) if free[i]]
        if soft:
            joints = ",".join(map(str, soft))
            return f"held (joints {joints} at sigma = 0 swing on their hinge)"
        return "held"
    joints = ",".join(str(i + 1) for i in range(n) if held[i])
    return f"mixed (held: joints {joints})"


@dataclass(frozen=True, kw_only=True, eq=False)
class Solution:
    """Time response of an arm, sampled at the output times.

    Index order of every array is by quantity, then time (like SciPy's ``y``).

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Sample times [s].
    q : ndarray, shape (n_q, n_t)
        Coordinates ``[theta_1..theta_n, delta_11..]`` [rad, m].
    qd : ndarray, shape (n_q, n_t)
        Rates [rad/s, m/s].
    u : ndarray, shape (n, n_t)
        Input torques at the joints [N m] (not the reactions of held shafts).
    model : ArmModel
        The model that was integrated.
    held : tuple of bool, shape (n,)
        Joints whose shaft was requested held.
    free : ndarray of bool, shape (n_q,)
        Coordinates that were free (a held joint at ``sigma = 0`` stays free).
    torque : str
        Description of the torque input (its spec).
    scenario : str
        Name of the initial condition (``"paper"``, ``"rest"``, ``"custom"``).
    rtol, atol : float
        Tolerances of the integrator.
    method : str
        Integrator used: ``"radau-numba"``, ``"dop853-numba"``, ``"scipy-Radau"`` or
        ``"scipy-DOP853"``.
    status : int
        1 = success, negative = failure (see ``message``).
    message : str
        Integrator status text.
    nfev, n_steps, n_rejected : int
        Right-hand-side evaluations, accepted and rejected steps.
    wall_time : float
        Wall-clock time of the integration [s].
    drive : str
        ``"free"``, ``"held"``, ``"servo"`` or ``"mixed"``; empty: from ``held``.
    kp, kd : ndarray, shape (n,), or None
        Servo gains [N m/rad, N m s/rad] (zero at ``sigma = 0``); None unless servo.
    hold_torque : ndarray, shape (n, n_t), or None
        Torque the actuators of held shafts supply [N m] (zero on free joints);
        None if no shaft was held.
    reference : str
        How ``theta_ref`` was given (``"none"``, ``"initial angles"``, ...).
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    u: FloatArray
    model: ArmModel
    held: tuple[bool, ...]
    free: np.ndarray
    torque: str = "zero"
    scenario: str = "custom"
    rtol: float = math.nan
    atol: float = math.nan
    method: str = "radau-numba"
    status: int = 1
    message: str = ""
    nfev: int = 0
    n_steps: int = 0
    n_rejected: int = 0
    wall_time: float = 0.0
    drive: str = ""
    kp: FloatArray | None = None
    kd: FloatArray | None = None
    hold_torque: FloatArray | None = None
    reference: str = "none"
    _extra: dict[str, Any] = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------ basics
    @property
    def success(self) -> bool:
        """True if the whole time span was integrated."""
        return self.status == 1

    @property
    def n_links(self) -> int:
        """Number of links n."""
        return self.model.n_links

    @property
    def x(self) -> FloatArray:
        """State ``[q, qd]``, shape (2 n_q, n_t)."""
        return np.vstack([self.q, self.qd])

    @property
    def shafts(self) -> str:
        """``"free"``, ``"held"``, ``"servo"`` or ``"mixed (...)"``: the drive."""
        if self.drive == "servo":
            return "servo"
        return _shafts_label(self.held, self.free)

    @property
    def damping(self) -> str:
        """The damping rule of the model (``"none"``, ``"paper"``, ``"modal:ZETA"``)."""
        return self.model.damping

    def _deltas(self, i: int) -> FloatArray:
        off = self.n_links + sum(self.model.modes_per_link[:i])
        return self.q[off : off + self.model.modes_per_link[i]]

    # -------------------------------------------------------- derived outputs
    @cached_property
    def link_deflections(self) -> FloatArray:
        """Tip deflection ``y_i(l_i)`` of every link [m], shape (n, n_t)."""
        return np.array(
            [lm.tip_value @ self._deltas(i) for i, lm in enumerate(self.model.modes)]
        ).reshape(self.n_links, -1)

    @property
    def tip_deflection(self) -> FloatArray:
        """Tip deflection of the last link ``y_n(l_n)`` [m], shape (n_t,)."""
        return self.link_deflections[-1]

    @cached_property
    def relative_angles(self) -> FloatArray:
        """``beta_i = theta_i + y_i'(0)`` [rad], shape (n, n_t) — (5)."""
        return np.array(
            [
                self.q[i] + lm.base_slope @ self._deltas(i)
                for i, lm in enumerate(self.model.modes)
            ]
        ).reshape(self.n_links, -1)

    @cached_property
    def joint_positions(self) -> FloatArray:
        """Joint and tip positions ``r_1..r_(n+1)`` [m], shape (n + 1, 2, n_t).

        Kinematics (2) of MODEL.md §3, vectorised over time in complex form:
        ``W_i = exp(i Theta_i) prod_(k<i) (1 + i y_k'(l_k))`` and
        ``r_(i+1) = r_i + W_i (l_i + i y_i(l_i))``; with the model's
        ``kinematics="consistent"`` option, the positions of that option.
        """
        n = self.n_links
        if self.model.kinematics != "small-slope":
            r = self.model.kernels.joint_positions_series_entry(
                np.ascontiguousarray(self.q), self.model.kernel_params
            )
            return np.stack([r.real, r.imag], axis=1)
        W = np.exp(1j * np.cumsum(self.q[:n], axis=0))  # exp(i Theta_i), (n, n_t)
        r = np.zeros((n + 1, self.t.size), dtype=complex)
        stretch = np.ones(self.t.size, dtype=complex)
        for i, lm in enumerate(self.model.modes):
            d = self._deltas(i)
            Wi = W[i] * stretch
            r[i + 1] = r[i] + Wi * (lm.length + 1j * (lm.tip_value @ d))
            stretch = stretch * (1.0 + 1j * (lm.tip_slope @ d))
        return np.stack([r.real, r.imag], axis=1)

    @property
    def tip_position(self) -> FloatArray:
        """Tip position ``r_(n+1)`` [m], shape (2, n_t)."""
        return self.joint_positions[-1]

    @cached_property
    def kinetic_energy(self) -> FloatArray:
        """``T = 1/2 qd^T M(q) qd`` [J], shape (n_t,) (MODEL.md §4)."""
        from flexarm.simulation._arm_rhs import entry

        if self.t.size == 0:
            return np.zeros(0)
        energies = entry(self.model.kernels, "kinetic_energies")
        return energies(
            np.ascontiguousarray(self.q),
            np.ascontiguousarray(self.qd),
            self.model.kernel_params,
        )

    @cached_property
    def potential_energy(self) -> FloatArray:
        """``V = 1/2 q^T K q`` (+ gravity) [J], shape (n_t,) — (19)."""
        K = self.model.stiffness_matrix
        V = 0.5 * np.einsum("it,ij,jt->t", self.q, K, self.q)
        if self.model.arm.gravity != 0.0:
            from flexarm.dynamics.energy import gravity_potential

            V = V + np.array(
                [
                    gravity_potential(
                        self.q[:, k],
                        self.model.modes,
                        self.model.arm,
                        kinematics=self.model.kinematics,
                    )
                    for k in range(self.t.size)
                ]
            )
        return V

    @property
    def energy(self) -> FloatArray:
        """Total mechanical energy ``T + V`` [J], shape (n_t,)."""
        return self.kinetic_energy + self.potential_energy

    # --------------------------------------------------------------- tables
    def columns(self) -> dict[str, tuple[FloatArray, str, str]]:
        """Every output column: name -> (values (n_t,), unit, description).

        The first columns are the CSV contract ``t, theta_1..theta_n, beta_2..beta_n,
        tip_deflection, tip_x, tip_y, energy``; then ``kinetic_energy,
        potential_energy, beta_1, y_i_tip, delta_i_j, theta_i_dot, delta_i_j_dot,
        u_i`` and, if a shaft was held, ``hold_torque_i``.
        """
        n = self.n_links
        cols: dict[str, tuple[FloatArray, str, str]] = {"t": (self.t, "s", "time")}
        for i in range(n):
            cols[f"theta_{i + 1}"] = (self.q[i], "rad", f"shaft angle of joint {i + 1}")
        beta = self.relative_angles
        for i in range(1, n):
            cols[f"beta_{i + 1}"] = (
                beta[i],
                "rad",
                f"relative angle between links {i} and {i + 1}, theta_{i + 1} + "
                f"y_{i + 1}'(0) (5)",
            )
        cols["tip_deflection"] = (
            self.tip_deflection,
            "m",
            f"tip deflection of the last link y_{n}(l_{n})",
        )
        tip = self.tip_position
        cols["tip_x"] = (tip[0], "m", "tip position, base frame X0")
        cols["tip_y"] = (tip[1], "m", "tip position, base frame Y0")
        cols["energy"] = (self.energy, "J", "total mechanical energy T + V")
        cols["kinetic_energy"] = (self.kinetic_energy, "J", "kinetic energy T (18)")
        cols["potential_energy"] = (
            self.potential_energy,
            "J",
            "potential energy V (19): elastic + coupling springs (+ gravity)",
        )
        cols["beta_1"] = (beta[0], "rad", "angle of link 1 base, theta_1 + y_1'(0)")
        for i in range(n):
            cols[f"y_{i + 1}_tip"] = (
                self.link_deflections[i],
                "m",
                f"tip deflection of link {i + 1}, y_{i + 1}(l_{i + 1})",
            )
        labels = [lab.split(" ")[0] for lab in self.model.coordinate_labels]
        for k in range(n, self.model.n_q):
            cols[labels[k]] = (self.q[k], "m", f"modal coordinate {labels[k]}")
        for k in range(self.model.n_q):
            unit = "rad/s" if k < n else "m/s"
            cols[f"{labels[k]}_dot"] = (self.qd[k], unit, f"rate of {labels[k]}")
        for i in range(n):
            cols[f"u_{i + 1}"] = (self.u[i], "N m", f"input torque at joint {i + 1}")
        if self.hold_torque is not None:
            for i in range(n):
                cols[f"hold_torque_{i + 1}"] = (
                    self.hold_torque[i],
                    "N m",
                    f"torque the actuator of held shaft {i + 1} supplies (0 if free)",
                )
        return cols

    def __getitem__(self, name: str) -> FloatArray:
        """A column of :meth:`columns` by name, shape (n_t,)."""
        cols = self.columns()
        if name not in cols:
            raise KeyError(f"no column {name!r}; have {', '.join(cols)}")
        return cols[name][0]

    def metadata(self) -> dict[str, Any]:
        """Run description and column units, as written to the JSON sidecar."""
        from flexarm._version import __version__

        arm = self.model.arm
        cols = self.columns()
        return {
            "flexarm_version": __version__,
            "arm": arm.name,
            "n_links": self.n_links,
            "modes_per_link": list(self.model.modes_per_link),
            "stiffness": [
                "inf" if math.isinf(s) else float(s) for s in self.model.joint_stiffness
            ],
            "gravity": arm.gravity,
            "shafts": self.shafts,
            "held": list(self.held),
            "damping": self.damping,
            "kinematics": self.model.kinematics,
            "basis": self.model.basis,
            "torque": self.torque,
            "scenario": self.scenario,
            "integrator": self.method,
            "rtol": self.rtol,
            "atol": self.atol,
            "success": self.success,
            "message": self.message,
            "t_end": float(self.t[-1]) if self.t.size else None,
            "nfev": self.nfev,
            "n_steps": self.n_steps,
            "n_rejected": self.n_rejected,
            "columns": {
                k: {"unit": u, "description": d} for k, (_, u, d) in cols.items()
            },
            **self._drive_metadata(),
            **self._extra,
        }

    def _drive_metadata(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if self.reference != "none":
            out["theta_ref"] = self.reference
        if self.kp is not None and self.kd is not None:
            out["kp"] = [float(v) for v in self.kp]
            out["kd"] = [float(v) for v in self.kd]
        return out

    def to_csv(self, path: str | Path, *, sidecar: bool = True) -> Path:
        """Write the samples as CSV, with a JSON sidecar of units and run settings.

        Parameters
        ----------
        path : str or Path
            CSV file: a header row of the column names of :meth:`columns`, then one
            row per sample (``%.10g``).
        sidecar : bool
            Also write :func:`metadata_path` ``(path)`` with :meth:`metadata`.

        Returns
        -------
        Path
            The CSV path.
        """
        return write_csv(path, self.columns(), self.metadata() if sidecar else None)

    def summary(self) -> str:
        """A few lines for a terminal: shafts, damping, input, outcome."""
        if not self.t.size:
            return self.summary_of(0, 0.0, None)
        e = self.energy
        tip = float(np.max(np.abs(self.tip_deflection)))
        return self.summary_of(self.t.size, float(self.t[-1]), (tip, e[0], e[-1]))

    def summary_of(
        self, n_samples: int, t_end: float, extremes: tuple[float, float, float] | None
    ) -> str:
        """:meth:`summary` of a run of ``n_samples`` samples to ``t_end`` [s] whose
        settings and counts are this one's; ``extremes`` = (the largest tip deflection
        magnitude [m], first and last energy [J]), None without samples (a streamed
        run's summary)."""
        sig = ", ".join(
            "inf" if math.isinf(s) else f"{s:g}" for s in self.model.joint_stiffness
        )
        lines = [
            f"arm {self.model.arm.name}: {self.n_links} links, modes "
            f"{list(self.model.modes_per_link)}, sigma = [{sig}] N m/rad",
            f"shafts: {self.shafts}{self._gains_text()}; damping: {self.damping}; "
            f"torque: {self.torque}; "
            f"initial state: {self.scenario}; kinematics: {self.model.kinematics}; "
            f"basis: {self.model.basis}",
            f"integrator: {self.method}, rtol {self.rtol:g}, atol {self.atol:g}; "
            f"{self.n_steps} steps, {self.nfev} evaluations, {self.wall_time:.3f} s",
            f"{'ok' if self.success else 'FAILED'}: {self.message}; {n_samples} "
            f"samples to t = {t_end:g} s",
        ]
        if extremes is not None:
            tip, e0, e1 = extremes
            lines.append(
                f"tip deflection max |y_n(l_n)| = {tip:.4g} m; "
                f"energy {e0:.6g} -> {e1:.6g} J"
            )
        return "\n".join(lines)

    def _gains_text(self) -> str:
        if self.kp is None or self.kd is None:
            return ""
        kp = ",".join(f"{v:g}" for v in self.kp)
        kd = ",".join(f"{v:g}" for v in self.kd)
        return f" (kp {kp} N m/rad, kd {kd} N m s/rad)"

    def plot(self, path: str | Path | None = None) -> Any:
        """Plot the response (:func:`flexarm.plotting.timeplot.plot_response`)."""
        from flexarm.plotting.timeplot import plot_response

        return plot_response(self, path=path)

    def animate(
        self,
        path: str | Path | None = None,
        *,
        fps: float = 30.0,
        scale: float = 1.0,
        trace: bool = False,
        dpi: float = 100.0,
        limits: Sequence[float] | None = None,
        title: str | None = None,
        progress: Callable[[int, int], None] | None = None,
    ) -> ArmAnimation:
        """The arm in motion: the deformed links, hubs, tip and a time label.

        One frame per ``1 / fps`` s of simulated time, ``floor(duration fps) + 1``
        frames, interpolated between the samples (cubic Hermite with the rates); the
        links drawn from their mode shapes by the kinematics of MODEL.md §3 with every
        deflection times ``scale`` (:mod:`flexarm.simulation.animation`).

        Parameters
        ----------
        path : str or Path, optional
            Also write it: ``.gif`` (Pillow), ``.mp4`` (ffmpeg; without ffmpeg a
            warning and the ``.gif`` beside it) or ``.html``.
        fps : float, default 30
            Frames per second of simulated time (and of playback).
        scale : float, default 1
            Deflection scale [-], written on every frame.
        trace : bool
            Draw the tip's path.
        dpi : float, default 100
            Resolution [pixel/in]; the frames are 6.4 in wide.
        limits : sequence of 4 float, optional
            Axis range ``(x_min, x_max, y_min, y_max)`` [m]; default: the whole run.
        title : str, optional
            Default: the arm, the shafts and the scenario.
        progress : callable, optional
            ``progress(frame, n_frames)`` while the file is written.

        Returns
        -------
        ArmAnimation
            ``to_jshtml()`` for notebooks, ``save(path)``, ``pixel(points)``.
        """
        from flexarm.simulation.animation import arm_frames

        frames = arm_frames(
            self.t,
            self.q,
            self.model.modes,
            qd=self.qd,
            fps=fps,
            scale=scale,
            kinematics=self.model.kinematics,
        )
        if title is None:
            title = (
                f"{self.model.arm.name}: shafts {self.shafts}, {self.scenario} "
                "initial state"
            )
        anim = frames.animate(trace=trace, dpi=dpi, limits=limits, title=title)
        if path is not None:
            anim.save(path, progress=progress)
        return anim
