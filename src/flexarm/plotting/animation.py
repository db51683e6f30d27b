"""The arm in motion: an animation of the deformed arm from point positions per frame.

Takes arrays only (what a stage computed: joints and points along the links, per
frame) and draws them on a fixed axis range, so that a point [m] lands on the same
pixel in every frame (:meth:`ArmAnimation.pixel`). Writes a GIF through Pillow
(matplotlib's ``PillowWriter``), an MP4 through ffmpeg where it is found (otherwise a
:class:`~flexarm.exceptions.FlexarmWarning` and the GIF beside it), or an HTML page
of :meth:`ArmAnimation.to_jshtml` for notebooks.
"""

from __future__ import annotations

import math
import shutil
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from flexarm.exceptions import FlexarmWarning, ParameterError

if TYPE_CHECKING:
    from matplotlib.animation import FuncAnimation
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "ANIMATION_SUFFIXES",
    "HUB_COLOR",
    "LINK_COLOR",
    "TIP_COLOR",
    "TRACE_COLOR",
    "ArmAnimation",
    "animate_arm",
    "frame_count",
]

#: Colour of the links (the deformed centre lines).
LINK_COLOR = "#1f5fa8"
#: Colour of the hub markers (joints 1..n; hub 1 sits on the fixed base).
HUB_COLOR = "#00a000"
#: Colour of the tip (payload) marker.
TIP_COLOR = "#ff0000"
#: Colour of the tip trace.
TRACE_COLOR = "#ff9900"
#: Colour of the undeformed (rigid) arm drawn under the deformed one.
_REFERENCE_COLOR = "#a0a0a0"

#: The file types :meth:`ArmAnimation.save` writes.
ANIMATION_SUFFIXES = (".gif", ".mp4", ".html")

#: Figure width [in]; margins around the axes [in]: left, right, bottom, top.
_WIDTH = 6.4
_MARGINS = (0.8, 0.25, 0.55, 0.45)
#: Smallest and largest height of the axes box [in].
_HEIGHTS = (1.6, 6.0)


def frame_count(duration: float, fps: float) -> int:
    """Frames of an animation of ``duration`` [s] at ``fps`` per simulated second.

    ``floor(duration * fps) + 1``: a frame at ``t_0 + k / fps`` for every ``k`` with
    ``k / fps <= duration`` (a relative 1e-9 allowance for round-off in ``duration``).

    Examples
    --------
    >>> frame_count(1.0, 30.0), frame_count(0.5, 24.0), frame_count(0.0, 30.0)
    (31, 13, 1)
    """
    if not (math.isfinite(fps) and fps > 0.0):
        raise ParameterError(f"`fps` must be a finite number > 0; got {fps!r}")
    if not (math.isfinite(duration) and duration >= 0.0):
        raise ParameterError(f"`duration` must be finite and >= 0 s; got {duration!r}")
    return math.floor(duration * fps * (1.0 + 1e-9) + 1e-9) + 1


class ArmAnimation:
    """An animation of the arm, one frame per entry of ``times``.

    Built by :func:`animate_arm`; ``figure`` is not attached to pyplot.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure (fixed layout: the axes never move between frames).
    axes : matplotlib.axes.Axes
        The one panel, metres on both axes, equal aspect.
    animation : matplotlib.animation.FuncAnimation
        The underlying animation.
    times : ndarray, shape (n_frames,)
        Simulated time of each frame [s].
    fps : float
        Frames per second of playback (and per simulated second).
    dpi : float
        Resolution of the written frames [pixel/in].
    """

    def __init__(
        self,
        figure: Figure,
        axes: Axes,
        animation: FuncAnimation,
        times: np.ndarray,
        fps: float,
        dpi: float,
        draw: Callable[[int], Any],
    ) -> None:
        self.figure = figure
        self.axes = axes
        self.animation = animation
        self.times = times
        self.fps = float(fps)
        self.dpi = float(dpi)
        self._draw = draw

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.times.size)

    @property
    def size(self) -> tuple[int, int]:
        """Width and height of a written frame [pixel]."""
        w, h = self.figure.get_size_inches() * self.dpi
        return round(float(w)), round(float(h))

    def pixel(self, points: ArrayLike) -> np.ndarray:
        """Where points [m] are drawn in a written frame: (column, row) [pixel].

        Parameters
        ----------
        points : array_like, shape (k, 2) or (2,)
            Positions in the base frame [m].

        Returns
        -------
        ndarray, shape (k, 2) or (2,)
            Column and row of the pixel centre, counted from the top-left corner of
            the image (as Pillow indexes it); fractional.
        """
        p = np.asarray(points, dtype=float)
        self.figure.set_dpi(self.dpi)
        self.axes.apply_aspect()
        xy = self.axes.transData.transform(np.atleast_2d(p))
        out = np.column_stack([xy[:, 0] - 0.5, self.size[1] - xy[:, 1] - 0.5])
        return out[0] if p.ndim == 1 else out

    def draw_frame(self, k: int) -> Figure:
        """Draw frame ``k`` (0-based) on :attr:`figure` and return the figure."""
        if not 0 <= k < self.n_frames:
            raise ParameterError(f"`k` must be in [0, {self.n_frames - 1}]; got {k}")
        self._draw(k)
        return self.figure

    def save_frame(self, k: int, path: str | Path) -> Path:
        """Write frame ``k`` as a still image (PNG, SVG, ... by the suffix)."""
        self.draw_frame(k).savefig(path, dpi=self.dpi)
        return Path(path)

    def to_jshtml(self) -> str:
        """The animation as an HTML/JavaScript player (for Jupyter notebooks)."""
        rate: Any = self.fps  # matplotlib takes any number (its stubs say int)
        return str(self.animation.to_jshtml(fps=rate))

    def _repr_html_(self) -> str:
        return self.to_jshtml()

    def save(
        self,
        path: str | Path,
        *,
        progress: Callable[[int, int], None] | None = None,
    ) -> Path:
        """Write the animation; the format follows the suffix of ``path``.

        Parameters
        ----------
        path : str or Path
            ``.gif`` (Pillow), ``.mp4`` (ffmpeg) or ``.html`` (:meth:`to_jshtml`).
        progress : callable, optional
            ``progress(frame, n_frames)``, called after each frame is drawn.

        Returns
        -------
        Path
            The file written: ``path``, or for an ``.mp4`` without ffmpeg on the
            ``PATH`` the ``.gif`` beside it.

        Warns
        -----
        FlexarmWarning
            An ``.mp4`` was asked for and ffmpeg is not found: the GIF is written.

        Raises
        ------
        ParameterError
            Another suffix.
        """
        from matplotlib.animation import FFMpegWriter, PillowWriter

        target = Path(path)
        suffix = target.suffix.lower()
        if suffix not in ANIMATION_SUFFIXES:
            raise ParameterError(
                f"`path` must end in {', '.join(ANIMATION_SUFFIXES)}; "
                f"got {target.name!r}"
            )
        if suffix == ".html":
            target.write_text(self.to_jshtml())
            return target
        writer: Any
        rate: Any = self.fps  # matplotlib takes any number (its stubs say int)
        if suffix == ".mp4":
            if shutil.which("ffmpeg") is not None:
                writer = FFMpegWriter(fps=rate)
            else:
                gif = target.with_suffix(".gif")
                warnings.warn(
                    f"ffmpeg is not found on the PATH, so no MP4: wrote {gif} "
                    "instead (install ffmpeg for MP4)",
                    FlexarmWarning,
                    stacklevel=2,
                )
                target, writer = gif, PillowWriter(fps=rate)
        else:
            writer = PillowWriter(fps=rate)
        self.figure.set_dpi(self.dpi)
        self.animation.save(
            str(target), writer=writer, dpi=self.dpi, progress_callback=progress
        )
        return target


def _limits(
    points: np.ndarray, limits: ArrayLike | None
) -> tuple[float, float, float, float]:
    if limits is not None:
        lim = tuple(float(v) for v in np.asarray(limits, dtype=float).ravel())
        if (
            len(lim) != 4
            or not all(math.isfinite(v) for v in lim)
            or not (lim[0] < lim[1] and lim[2] < lim[3])
        ):
            raise ParameterError(
                "`limits` must be (x_min, x_max, y_min, y_max) [m], finite, each min "
                f"< max; got {limits!r}"
            )
        return lim  # type: ignore[return-value]
    lo = points.min(axis=0)
    hi = points.max(axis=0)
    reach = float(np.max(np.hypot(points[:, 0], points[:, 1])))
    pad = 0.08 * max(reach, float(np.max(hi - lo)), 1e-3)
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def _fit_box(
    lim: tuple[float, float, float, float], width: float
) -> tuple[tuple[float, float, float, float], float]:
    """Limits widened so that an equal-aspect box ``width`` [in] wide fits; its height.

    The box height [in] is between :data:`_HEIGHTS`; the limits grow about their
    centre in y (a flat arm) or in x (a tall one) to keep one metre the same length
    across and up.
    """
    x0, x1, y0, y1 = lim
    height = width * (y1 - y0) / (x1 - x0)
    if height < _HEIGHTS[0]:  # widen y about its centre
        half = 0.5 * _HEIGHTS[0] / width * (x1 - x0)
        mid = 0.5 * (y0 + y1)
        y0, y1, height = mid - half, mid + half, _HEIGHTS[0]
    elif height > _HEIGHTS[1]:  # widen x about its centre
        half = 0.5 * width / _HEIGHTS[1] * (y1 - y0)
        mid = 0.5 * (x0 + x1)
        x0, x1, height = mid - half, mid + half, _HEIGHTS[1]
    return (x0, x1, y0, y1), height


def animate_arm(
    times: ArrayLike,
    joints: ArrayLike,
    links: ArrayLike,
    *,
    reference: ArrayLike | None = None,
    scale: float = 1.0,
    trace: bool = False,
    fps: float = 30.0,
    dpi: float = 100.0,
    limits: ArrayLike | None = None,
    title: str | None = None,
) -> ArmAnimation:
    """Animate the arm: links as curves, hubs and tip as markers, a time label.

    Parameters
    ----------
    times : array_like, shape (n_f,)
        Simulated time of each frame [s].
    joints : array_like, shape (n_f, n + 1, 2)
        Joint positions ``r_1 .. r_(n+1)`` per frame [m]; hubs at ``r_1 .. r_n``
        (hub 1 on the base), the tip (payload) at ``r_(n+1)``.
    links : array_like, shape (n_f, n, k, 2)
        Points along each link per frame [m], base to tip.
    reference : array_like, shape (n_f, n + 1, 2), optional
        Joints of the undeformed arm per frame [m], drawn dashed underneath.
    scale : float
        The factor the deflections were drawn with [-]; written on every frame.
    trace : bool
        Draw the path of the tip up to the current frame.
    fps : float
        Frames per second of playback [1/s].
    dpi : float
        Resolution of the written frames [pixel/in] (the figure is 6.4 in wide).
    limits : array_like, shape (4,), optional
        ``(x_min, x_max, y_min, y_max)`` [m]; default: every frame's points with a
        margin. Either way widened where needed for an equal-aspect box that fits.
    title : str, optional
        Title over the panel.

    Returns
    -------
    ArmAnimation
        ``save(path)``, ``to_jshtml()``, ``pixel(points)``, ``save_frame(k, path)``.
    """
    from matplotlib.animation import FuncAnimation
    from matplotlib.figure import Figure

    t = np.asarray(times, dtype=float)
    r = np.asarray(joints, dtype=float)
    pts = np.asarray(links, dtype=float)
    n_f = t.size
    if t.ndim != 1 or n_f < 1 or not np.all(np.isfinite(t)):
        raise ParameterError("`times` must be at least one finite time [s]")
    if r.ndim != 3 or r.shape[0] != n_f or r.shape[1] < 2 or r.shape[2] != 2:
        raise ParameterError(
            f"`joints` must have shape ({n_f}, n + 1, 2); got {r.shape}"
        )
    n = r.shape[1] - 1
    if pts.ndim != 4 or pts.shape[:2] != (n_f, n) or pts.shape[3] != 2:
        raise ParameterError(
            f"`links` must have shape ({n_f}, {n}, k, 2); got {pts.shape}"
        )
    ref = None if reference is None else np.asarray(reference, dtype=float)
    if ref is not None and ref.shape != r.shape:
        raise ParameterError(f"`reference` must have shape {r.shape}; got {ref.shape}")
    for name, value in (("scale", scale), ("fps", fps), ("dpi", dpi)):
        if not (math.isfinite(value) and value > 0.0):
            raise ParameterError(f"`{name}` must be a finite number > 0; got {value!r}")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(pts))):
        raise ParameterError("`joints` and `links` must be finite")

    every = [r.reshape(-1, 2), pts.reshape(-1, 2)]
    if ref is not None:
        every.append(ref.reshape(-1, 2))
    left, right, bottom, top = _MARGINS
    # whole pixels across and up, so that a frame is exactly `size` and `pixel` exact
    fig_w = round(_WIDTH * dpi) / dpi
    box_w = fig_w - left - right
    lim, box_h = _fit_box(_limits(np.concatenate(every), limits), box_w)
    fig_h = math.ceil((box_h + bottom + top) * dpi) / dpi
    # the base canvas draws nothing itself: each frame is drawn once, when written
    fig = Figure(figsize=(fig_w, fig_h), dpi=dpi)
    ax = fig.add_axes((left / fig_w, bottom / fig_h, box_w / fig_w, box_h / fig_h))
    ax.set_xlim(lim[0], lim[1])
    ax.set_ylim(lim[2], lim[3])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.25)
    if title:
        ax.set_title(title, fontsize="medium")

    (ref_line,) = ax.plot([], [], color=_REFERENCE_COLOR, lw=1.0, ls="--", zorder=1)
    (trace_line,) = ax.plot([], [], color=TRACE_COLOR, lw=1.2, zorder=2)
    link_lines = [
        ax.plot([], [], color=LINK_COLOR, lw=2.2, solid_capstyle="round", zorder=3)[0]
        for _ in range(n)
    ]
    (hubs,) = ax.plot(
        [], [], ls="none", marker="o", ms=7, color=HUB_COLOR, mec=HUB_COLOR, zorder=4
    )
    (tip,) = ax.plot(
        [], [], ls="none", marker="o", ms=8, color=TIP_COLOR, mec=TIP_COLOR, zorder=5
    )
    digits = max(3, math.ceil(math.log10(fps)) + 1)
    clock = ax.text(0.02, 0.96, "", transform=ax.transAxes, va="top", ha="left")
    ax.text(
        0.98,
        0.96,
        f"deflection x {scale:g}" + (" (true scale)" if scale == 1.0 else ""),
        transform=ax.transAxes,
        va="top",
        ha="right",
    )
    artists = [ref_line, trace_line, *link_lines, hubs, tip, clock]

    def draw(k: int) -> list[Any]:
        if ref is not None:
            ref_line.set_data(ref[k, :, 0], ref[k, :, 1])
        if trace:
            trace_line.set_data(r[: k + 1, n, 0], r[: k + 1, n, 1])
        for i, line in enumerate(link_lines):
            line.set_data(pts[k, i, :, 0], pts[k, i, :, 1])
        hubs.set_data(r[k, :n, 0], r[k, :n, 1])
        tip.set_data(r[k, n : n + 1, 0], r[k, n : n + 1, 1])
        clock.set_text(f"t = {t[k]:.{digits}f} s")
        return artists

    anim = FuncAnimation(
        fig,
        draw,
        frames=n_f,
        init_func=lambda: draw(0),
        interval=1000.0 / fps,
        blit=False,
        repeat=True,
        cache_frame_data=False,
    )
    draw(0)
    # frame 0 is drawn: no "deleted without rendering" warning for a still or a pixel
    anim._draw_was_started = True  # type: ignore[attr-defined]
    return ArmAnimation(fig, ax, anim, t, fps, dpi, draw)
