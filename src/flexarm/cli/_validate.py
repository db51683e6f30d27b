"""Assumed modes against the finite-element reference: `flexarm validate`."""

from __future__ import annotations

import argparse
import math
import time
from typing import TYPE_CHECKING, Any

from flexarm._validate import MAX_MODES, MIN_MODES
from flexarm.cli import _args
from flexarm.exceptions import ParameterError

if TYPE_CHECKING:
    from flexarm.simulation.progress import StepProgress

__all__ = ["add_args", "run"]


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm validate`` arguments on ``parser``."""
    _args.add_arm(parser)
    parser.add_argument(
        "--modes-max",
        metavar="M",
        default="8",
        type=_args.mode_count("--modes-max"),
        help=f"largest number of assumed modes per link, {MIN_MODES}..{MAX_MODES} "
        "(default 8)",
    )
    parser.add_argument(
        "--out",
        metavar="DIR",
        default="validation",
        help="output directory for frequencies.csv, responses.csv, validation.md "
        "and validation.png (default ./validation)",
    )
    _args.add_stiffness(
        parser,
        help="coupling stiffness of every joint [N m/rad], >= 0 or inf "
        "(overrides the file)",
    )
    parser.add_argument(
        "--shafts",
        choices=("both", "free", "held"),
        default="both",
        help="shaft cases to compare (MODEL.md §5; default both)",
    )
    _args.add_positive(
        parser,
        "--duration",
        "T",
        "length of the release runs [s] (default 5)",
        allowed="a positive number",
        default="5",
    )
    parser.add_argument(
        "--no-responses",
        action="store_true",
        help="frequencies only: skip the release-scenario simulations",
    )
    parser.add_argument(
        "--kinematics",
        choices=("both", "small-slope", "consistent"),
        default="both",
        help="kinematics of the simulated release runs: small-slope (MODEL.md §3), "
        "consistent (second order in the slopes) or both side by side (default)",
    )
    _args.add_basis(parser)
    parser.add_argument("--no-plot", action="store_true", help="do not draw the plot")


def _study(
    args: argparse.Namespace, arm: Any, shafts: tuple[str, ...], bar: StepProgress
) -> Any:
    from flexarm.study.validation import validation_study

    return validation_study(
        arm,
        modes_max=args.modes_max,
        shafts=shafts,
        responses=not args.no_responses,
        duration=args.duration,
        kinematics=(
            ("small-slope", "consistent")
            if args.kinematics == "both"
            else (args.kinematics,)
        ),
        progress=bar,
        basis=args.basis,
    )


def run(args: argparse.Namespace) -> int:
    """Execute ``flexarm validate``; return the exit status."""
    arm = _args.load_arm(args)
    if arm.gravity != 0.0:
        raise ParameterError(
            f"`gravity` must be 0 for `flexarm validate` (the FE reference is "
            f"linear, horizontal plane); got {arm.gravity:g}"
        )
    shafts = ("free", "held") if args.shafts == "both" else (args.shafts,)
    start = time.perf_counter()
    from flexarm.simulation.progress import StepProgress

    bar = StepProgress("validate")  # stderr, a terminal only, after 1 s
    try:
        study = _study(args, arm, shafts, bar)
    finally:
        bar.close()
    files = study.write(args.out, plot=not args.no_plot)
    elapsed = time.perf_counter() - start
    for case, conv in study.frequencies.items():
        reach1 = conv.modes_to_reach(1e-2)
        reach01 = conv.modes_to_reach(1e-3)

        def text(reach: list[int | None], top: int = conv.modes[-1]) -> str:
            return ", ".join(f">{top}" if r is None else str(r) for r in reach)

        if args.basis != "paper":  # auto: the drive's basis (docs/modal.md §9)
            from flexarm.modal.moment_free import auto_basis

            name = auto_basis(case) if args.basis == "auto" else args.basis
            print(f"shafts {case}: basis {name}")
        print(
            f"shafts {case}: FE f [Hz] = "
            + ", ".join(f"{w / (2 * math.pi):.5g}" for w in conv.reference)
        )
        print(f"  modes per link for 1 %: {text(reach1)}; for 0.1 %: {text(reach01)}")
    for r in study.responses:
        print(
            f"release, shafts {r.shafts}, {r.modes} modes, {r.kinematics}, "
            f"y1(l1) = {r.tip_deflection:g} m: dominant "
            f"{r.simulated_fit.dominant_frequency / (2 * math.pi):.5g} Hz vs FE "
            f"{r.reference_dominant / (2 * math.pi):.5g} Hz "
            f"({r.frequency_error:+.2%})"
            + ("" if r.basis == "paper" else f", basis {r.basis}")
        )
    if not args.no_responses and not study.responses:
        print("release scenario skipped: joint 1 has sigma = 0 (no static deflection)")
    print(f"wrote {', '.join(str(f) for f in files)} in {elapsed:.1f} s")
    return 0
