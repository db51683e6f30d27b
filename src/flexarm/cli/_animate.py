"""The arm in motion from a run's CSV: `flexarm animate`."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from flexarm.cli import _args
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError

__all__ = ["add_args", "run"]


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm animate`` arguments on ``parser``."""
    parser.add_argument(
        "run_csv",
        metavar="RUN.csv",
        help="a run written by `flexarm simulate --out` (or `flexarm move --out`)",
    )
    parser.add_argument(
        "--arm",
        metavar="ARM.toml",
        required=True,
        help="the arm file of the run (link lengths and mode shapes)",
    )
    parser.add_argument(
        "--out",
        metavar="FILE.gif|FILE.mp4",
        required=True,
        help="the animation: .gif (Pillow), .mp4 (ffmpeg; without ffmpeg a warning "
        "and the .gif beside it) or .html (a JavaScript player)",
    )
    _args.add_positive(
        parser,
        "--fps",
        "N",
        "frames per second of simulated time, > 0 (default 30): frames at "
        "t_0 + k/N, floor(duration N) + 1 of them, interpolated from the CSV",
        allowed="a number > 0",
        default=30.0,
    )
    _args.add_positive(
        parser,
        "--scale",
        "S",
        "deflection scale, > 0 (default 1): every modal coordinate times S before "
        "the kinematics; written on the frames",
        allowed="a number > 0",
        default=1.0,
    )
    parser.add_argument("--trace", action="store_true", help="draw the tip's path")
    _args.add_stiffness(
        parser,
        help="coupling stiffness of every joint [N m/rad] (overrides the file; must "
        "be the run's)",
    )
    _args.add_modes(parser)
    parser.add_argument(
        "--kinematics",
        choices=("small-slope", "consistent"),
        default=None,
        help="kinematics of the drawing (default: the run's, from RUN.meta.json; "
        "else small-slope, MODEL.md §3)",
    )
    _args.add_positive(
        parser,
        "--dpi",
        "D",
        "resolution of the frames [pixel/in], the frames being 6.4 in wide "
        "(default 100)",
        allowed="a number > 0",
        default=100.0,
    )


def _stiffness_text(values: list[float]) -> str:
    return "[" + ", ".join("inf" if math.isinf(s) else f"{s:g}" for s in values) + "]"


def _check_sidecar(meta: dict[str, Any] | None, arm: ArmDescription, csv: str) -> None:
    """The run's recorded stiffness and modes must be the arm's (else other shapes)."""
    if meta is None:
        return
    recorded = meta.get("stiffness")
    if isinstance(recorded, list):
        run_sigma = [float(s) for s in recorded]  # float("inf") reads "inf"
        arm_sigma = [float(j.stiffness) for j in arm.joints]
        same = len(run_sigma) == len(arm_sigma) and all(
            a == b or math.isclose(a, b, rel_tol=1e-12)
            for a, b in zip(run_sigma, arm_sigma, strict=True)
        )
        if not same:
            raise ParameterError(
                f"the run {csv} used sigma = {_stiffness_text(run_sigma)} N m/rad "
                f"(its .meta.json), the arm has {_stiffness_text(arm_sigma)}: its "
                "mode shapes differ; give `--stiffness` or the run's arm file"
            )


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm animate``; return the exit status (0 = success)."""
    from flexarm._jit import interpreted
    from flexarm.modal.analysis import modal_analysis
    from flexarm.plotting.animation import ANIMATION_SUFFIXES
    from flexarm.simulation.animation import arm_frames, read_run, run_coordinates
    from flexarm.simulation.progress import ProgressBar
    from flexarm.simulation.solution import metadata_path

    out = Path(args.out)
    if out.suffix.lower() not in ANIMATION_SUFFIXES:
        raise ParameterError(
            f"`--out` must end in {', '.join(ANIMATION_SUFFIXES)}; got {out.name!r}"
        )
    _args.check_output_dirs(("--out", out))
    arm = _args.load_arm(args)
    table = read_run(args.run_csv, metadata_path(args.run_csv))
    q, qd = run_coordinates(table, arm.modes_per_link)
    _check_sidecar(table.metadata, arm, args.run_csv)
    meta = table.metadata or {}
    kinematics = args.kinematics or str(meta.get("kinematics", "small-slope"))
    with (
        interpreted()
    ):  # as `flexarm simulate` builds them (MODEL.md §2, _args.assemble)
        modes = modal_analysis(arm)
    bar = ProgressBar(0, 1, label="drawing", counter="frame")

    def report(k: int, total: int) -> None:
        bar.t_end = float(total)
        bar(float(k))

    frames = arm_frames(
        table.t,
        q,
        modes,
        qd=qd,
        fps=args.fps,
        scale=args.scale,
        kinematics=kinematics,
        progress=report,
    )
    shafts = meta.get("shafts")
    title = arm.name + (f": shafts {shafts}" if shafts else "")
    anim = frames.animate(trace=args.trace, dpi=args.dpi, title=title)
    bar.label = "rendering"
    try:
        written = anim.save(out, progress=lambda k, total: report(k + 1, total))
    finally:
        bar.close()
    duration = float(frames.times[-1] - frames.times[0])
    w, h = anim.size
    print(
        f"{frames.n_frames} frames at {args.fps:g} fps over {duration:g} s of "
        f"{table.t.size} samples ({w}x{h} px, deflection x {args.scale:g}, "
        f"kinematics {kinematics})"
    )
    print(f"wrote {written}")
    sys.stdout.flush()
    return 0
