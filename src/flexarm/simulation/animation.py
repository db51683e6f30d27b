"""The arm in motion: frames of the deformed arm from a run (a Solution or its CSV).

A run's coordinates ``q(t) = [theta, delta]`` are interpolated to one frame per
``1 / fps`` s of simulated time (cubic Hermite with the rates ``qd`` the run
recorded, so exact at the samples and C1 between them), and each frame is turned
into points by the kinematics of MODEL.md §3 (:func:`flexarm.dynamics.kinematics.
arm_outline`: the joints ``r_i`` and ``p_i(x) = r_i + W_i [x, y_i(x)]^T`` along each
link, ``y_i(x) = sum_j phi_ij(x) delta_ij``, (6)). A ``scale`` S multiplies every
modal coordinate before the kinematics, so the arm is drawn with its deflections
``S y_i(x)`` and stays connected (the next link starts where the scaled link ends,
turned by the scaled tip slope); ``S = 1`` is the arm itself. Drawing is
:mod:`flexarm.plotting.animation`'s.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._typing import FloatArray
from flexarm.dynamics.kinematics import arm_outline, kinematics_flags
from flexarm.exceptions import ParameterError
from flexarm.modal.shapes import LinkModes
from flexarm.plotting.animation import ArmAnimation, animate_arm, frame_count

__all__ = [
    "ArmFrames",
    "RunTable",
    "arm_frames",
    "coordinate_columns",
    "frame_times",
    "read_run",
    "run_coordinates",
]

#: Default frames per simulated second.
DEFAULT_FPS = 30.0
#: Points drawn along each link.
POINTS_PER_LINK = 41
#: Most frames one animation may have (10 min of video at 30 fps).
MAX_FRAMES = 18_000


def coordinate_columns(modes_per_link: Sequence[int]) -> tuple[str, ...]:
    """CSV names of ``q``: ``theta_1..theta_n, delta_1_1..delta_n_mn`` (as written).

    Examples
    --------
    >>> coordinate_columns([2, 1])
    ('theta_1', 'theta_2', 'delta_1_1', 'delta_1_2', 'delta_2_1')
    """
    n = len(modes_per_link)
    names = [f"theta_{i + 1}" for i in range(n)]
    for i, m in enumerate(modes_per_link):
        names += [f"delta_{i + 1}_{j + 1}" for j in range(m)]
    return tuple(names)


def frame_times(t_start: float, t_end: float, fps: float) -> FloatArray:
    """Frame times ``t_start + k / fps`` [s], ``k`` from 0 to
    ``floor((t_end - t_start) fps)``.

    There are :func:`flexarm.plotting.animation.frame_count` of them; the last is at
    most ``t_end`` (clipped against round-off).
    """
    n_frames = frame_count(t_end - t_start, fps)
    if n_frames > MAX_FRAMES:
        raise ParameterError(
            f"`fps` {fps:g} over {t_end - t_start:g} s gives {n_frames} frames; at "
            f"most {MAX_FRAMES} (lower `fps`)"
        )
    return np.minimum(t_start + np.arange(n_frames) / fps, t_end)


@dataclass(frozen=True, kw_only=True, eq=False)
class RunTable:
    """The columns of a run's CSV and its JSON sidecar.

    Attributes
    ----------
    path : Path
        The CSV file.
    columns : dict of str to ndarray, each shape (n_t,)
        Every column by its header name.
    metadata : dict or None
        The sidecar (``RUN.meta.json``), None if there is none.
    """

    path: Path
    columns: dict[str, FloatArray]
    metadata: dict[str, Any] | None

    @property
    def t(self) -> FloatArray:
        """Sample times [s], shape (n_t,)."""
        return self.columns["t"]


def read_run(path: str | Path, sidecar: str | Path | None = None) -> RunTable:
    """Read a CSV written by ``flexarm simulate``/``move`` (:meth:`Solution.to_csv`).

    ``sidecar``: its JSON metadata (``flexarm.simulation.metadata_path(path)``),
    read if the file exists.

    Raises
    ------
    FileNotFoundError
        No such file.
    ParameterError
        No header, no ``t`` column, fewer than one row, a value that is not a number,
        times that do not increase.
    """
    p = Path(path)
    with p.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows or not rows[0]:
        raise ParameterError(f"{p}: empty file, not a run's CSV")
    header = [h.strip() for h in rows[0]]
    if "t" not in header:
        raise ParameterError(f"{p}: no column `t`; not a run's CSV (flexarm simulate)")
    body = [r for r in rows[1:] if r]
    if not body:
        raise ParameterError(f"{p}: no samples")
    try:
        data = np.array(body, dtype=float)
    except ValueError as err:
        raise ParameterError(f"{p}: a value is not a number ({err})") from None
    if data.ndim != 2 or data.shape[1] != len(header):
        raise ParameterError(f"{p}: rows must have {len(header)} values each")
    columns = {h: data[:, k] for k, h in enumerate(header)}
    t = columns["t"]
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
        raise ParameterError(f"{p}: column `t` must increase strictly")
    meta = None
    if sidecar is not None and Path(sidecar).is_file():
        try:
            meta = json.loads(Path(sidecar).read_text())
        except json.JSONDecodeError as err:
            raise ParameterError(f"{sidecar}: not JSON ({err})") from None
    return RunTable(path=p, columns=columns, metadata=meta)


def run_coordinates(
    table: RunTable, modes_per_link: Sequence[int]
) -> tuple[FloatArray, FloatArray | None]:
    """``q`` (and ``qd`` if every rate column is there) of a run, by the arm's modes.

    Parameters
    ----------
    table : RunTable
        The run (:func:`read_run`).
    modes_per_link : sequence of int
        Modes of each link of the arm the run is drawn with.

    Returns
    -------
    q : ndarray, shape (n_q, n_t)
        ``[theta_1..theta_n, delta_1_1..]`` [rad, m].
    qd : ndarray, shape (n_q, n_t), or None
        The rates ``*_dot`` [rad/s, m/s], None if any is missing.

    Raises
    ------
    ParameterError
        The CSV has no modal coordinates (``delta_i_j``), or its links or modes do not
        match ``modes_per_link``.
    """
    cols = table.columns
    n = len(modes_per_link)
    have_links = sum(1 for k in cols if k.startswith("theta_") and k[6:].isdigit())
    have: dict[int, int] = {}
    for name in cols:
        parts = name.split("_")
        if (
            len(parts) == 3
            and parts[0] == "delta"
            and all(p.isdigit() for p in parts[1:])
        ):
            i = int(parts[1])
            have[i] = max(have.get(i, 0), int(parts[2]))
    if not have:
        raise ParameterError(
            f"{table.path} has no modal coordinates (columns delta_i_j), so the "
            "deformed arm cannot be drawn; write the run with `flexarm simulate --out`"
        )
    found = [have.get(i + 1, 0) for i in range(max(have_links, max(have)))]
    if have_links != n or found != list(modes_per_link):
        raise ParameterError(
            f"{table.path} has {have_links} links with modes {found} (columns "
            f"theta_i, delta_i_j), the arm {n} links with modes "
            f"{list(modes_per_link)}; give the arm file (and --modes) of the run"
        )
    names = coordinate_columns(modes_per_link)
    q = np.array([cols[k] for k in names])
    rates = [f"{k}_dot" for k in names]
    qd = np.array([cols[k] for k in rates]) if all(k in cols for k in rates) else None
    if not np.all(np.isfinite(q)):
        raise ParameterError(f"{table.path}: the coordinates must be finite")
    return q, qd


@dataclass(frozen=True, kw_only=True, eq=False)
class ArmFrames:
    """The arm drawn frame by frame: times and points.

    Attributes
    ----------
    times : ndarray, shape (n_f,)
        Frame times [s].
    q : ndarray, shape (n_q, n_f)
        Coordinates at the frames [rad, m] (not scaled).
    joints : ndarray, shape (n_f, n + 1, 2)
        Joints ``r_1..r_(n+1)`` [m] of the arm drawn (deflections times ``scale``).
    links : ndarray, shape (n_f, n, k, 2)
        Points along each link [m], deflections times ``scale``.
    reference : ndarray, shape (n_f, n + 1, 2)
        Joints of the undeformed arm (same ``theta``, ``delta = 0``) [m].
    scale : float
        Deflection scale S [-].
    fps : float
        Frames per second of simulated time [1/s].
    """

    times: FloatArray
    q: FloatArray
    joints: FloatArray
    links: FloatArray
    reference: FloatArray
    scale: float
    fps: float

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.times.size)

    @property
    def tip(self) -> FloatArray:
        """The drawn tip ``r_(n+1)`` [m], shape (n_f, 2)."""
        return self.joints[:, -1]

    def animate(
        self,
        *,
        trace: bool = False,
        dpi: float = 100.0,
        limits: Sequence[float] | None = None,
        title: str | None = None,
    ) -> ArmAnimation:
        """Draw the frames (:func:`flexarm.plotting.animation.animate_arm`)."""
        return animate_arm(
            self.times,
            self.joints,
            self.links,
            reference=self.reference,
            scale=self.scale,
            trace=trace,
            fps=self.fps,
            dpi=dpi,
            limits=limits,
            title=title,
        )


def _interpolate(
    t: FloatArray, q: FloatArray, qd: FloatArray | None, times: FloatArray
) -> FloatArray:
    if t.size == 1:
        return np.repeat(q, times.size, axis=1)
    if qd is None:
        return np.array([np.interp(times, t, row) for row in q])
    from scipy.interpolate import CubicHermiteSpline

    return np.asarray(CubicHermiteSpline(t, q, qd, axis=1)(times))


def arm_frames(
    t: FloatArray,
    q: FloatArray,
    modes: Sequence[LinkModes],
    *,
    qd: FloatArray | None = None,
    fps: float = DEFAULT_FPS,
    scale: float = 1.0,
    kinematics: str = "small-slope",
    n_points: int = POINTS_PER_LINK,
    progress: Callable[[int, int], None] | None = None,
) -> ArmFrames:
    """The deformed arm at one frame per ``1 / fps`` s of a run.

    Parameters
    ----------
    t : ndarray, shape (n_t,)
        Sample times of the run [s], increasing.
    q : ndarray, shape (n_q, n_t)
        Coordinates at the samples [rad, m].
    modes : sequence of LinkModes
        The links' modes (those the run was computed with).
    qd : ndarray, shape (n_q, n_t), optional
        Rates [rad/s, m/s]: cubic Hermite interpolation; without, linear.
    fps : float, default 30
        Frames per second of simulated time: frames at ``t_0 + k / fps``,
        ``floor((t_end - t_0) fps) + 1`` of them (:func:`frame_times`).
    scale : float, default 1
        Deflection scale S > 0: every ``delta`` times S before the kinematics.
    kinematics : str, default "small-slope"
        The run's kinematics (MODEL.md §3, or the consistent option).
    n_points : int
        Points drawn along each link.
    progress : callable, optional
        ``progress(frame, n_frames)`` after each frame.

    Returns
    -------
    ArmFrames
    """
    kinematics_flags(kinematics)  # refuse a bad value before the work
    for name, value in (("fps", fps), ("scale", scale)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ParameterError(f"`{name}` must be a finite number > 0; got {value!r}")
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    n = len(modes)
    n_q = n + sum(lm.n_modes for lm in modes)
    if q.shape != (n_q, t.size) or t.size < 1:
        raise ParameterError(f"`q` must have shape ({n_q}, {t.size}); got {q.shape}")
    times = frame_times(float(t[0]), float(t[-1]), float(fps))
    qf = _interpolate(t, q, None if qd is None else np.asarray(qd, float), times)
    stretch = np.concatenate([np.ones(n), np.full(n_q - n, float(scale))])
    joints = np.zeros((times.size, n + 1, 2))
    links = np.zeros((times.size, n, n_points, 2))
    reference = np.zeros((times.size, n + 1, 2))
    rigid = np.zeros(n_q)
    for k in range(times.size):
        outline = arm_outline(
            stretch * qf[:, k], modes, kinematics=kinematics, n_points=n_points
        )
        joints[k], links[k] = outline
        rigid[:n] = qf[:n, k]
        reference[k] = arm_outline(rigid, modes, kinematics=kinematics, n_points=2)[0]
        if progress is not None:
            progress(k + 1, times.size)
    return ArmFrames(
        times=times,
        q=qf,
        joints=joints,
        links=links,
        reference=reference,
        scale=float(scale),
        fps=float(fps),
    )
