"""Coupling stiffness (and damping) from measurements: `flexarm identify`."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from flexarm.cli import _args
from flexarm.exceptions import ParameterError

__all__ = ["add_args", "run"]


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm identify`` arguments on ``parser``."""
    _args.add_arm(parser)
    parser.add_argument(
        "--fit",
        required=True,
        metavar="PATHS",
        help="parameters to fit, comma-separated: arm-file key paths (joints numbered "
        "from 1: joints.*.stiffness, joints.2.stiffness, payload.mass, ...) and "
        "damping:modal (the modal damping ratio; --response only)",
    )
    data = parser.add_mutually_exclusive_group(required=True)
    data.add_argument(
        "--frequencies",
        metavar="MEAS.csv",
        help="measured whole-arm frequencies: CSV columns mode,frequency_hz[,std_hz] "
        "(mode 1 = the lowest non-zero frequency)",
    )
    data.add_argument(
        "--response",
        metavar="MEAS.csv",
        help="a measured time response: CSV columns t and the signal (a `flexarm "
        "simulate` column)",
    )
    _args.add_drive(
        parser,
        help="the shafts during the measurement: held (default; theta fixed, sigma "
        "matters), free (with massless shafts sigma is not identifiable, MODEL.md §5) "
        "or servo (needs --kp and --kd)",
        default="held",
    )
    start = parser.add_mutually_exclusive_group()
    start.add_argument(
        "--scenario",
        choices=("paper",),
        default=None,
        help="--response: released from the paper's static deflection of link 1 "
        "(0.01 m at its tip, MODEL.md §5; the default)",
    )
    start.add_argument(
        "--initial",
        metavar="STATE.json",
        help='--response: the initial state, JSON {"q0": [...], "qd0": [...]} in the '
        "model's coordinates (theta_1..theta_n, delta_1_1.. [rad, m]; rates)",
    )
    parser.add_argument(
        "--signal",
        metavar="NAME",
        help="--response: the column fitted (default: the file's only signal column, "
        "or tip_y)",
    )
    _args.add_modes(parser)
    _args.add_damping(parser)
    _args.add_json(parser)
    parser.add_argument(
        "--out",
        metavar="DIR",
        help="write the fit report: DIR/identification.md, .png (measured against "
        "fitted) and .json",
    )


def _initial(path: str) -> tuple[Any, Any]:
    try:
        data = json.loads(Path(path).read_text())
    except json.JSONDecodeError as err:
        raise ParameterError(f"`--initial` {path}: not JSON ({err.msg})") from None
    if not isinstance(data, dict) or "q0" not in data:
        raise ParameterError(
            f'`--initial` {path}: expected a JSON object {{"q0": [...], "qd0": [...]}}'
        )
    try:
        import numpy as np

        q0 = np.asarray(data["q0"], dtype=float)
        qd0 = None if data.get("qd0") is None else np.asarray(data["qd0"], dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"`--initial` {path}: q0 and qd0 must be numbers"
        ) from None
    return q0, qd0


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm identify``; return the exit status (0 = success)."""
    from flexarm.identify import identify, write_report

    if args.frequencies is not None and (
        args.scenario is not None or args.initial is not None or args.signal is not None
    ):
        raise ParameterError(
            "`--scenario`, `--initial` and `--signal` are for `--response`"
        )
    arm = _args.load_arm(args)
    kp, kd = _args.servo_gains(args, arm.n_links)
    if args.out is not None:
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise ParameterError(f"`--out` must be a directory; {out} is a file")
        _args.check_output_dirs(("--out", out))
    initial = _initial(args.initial) if args.initial else None
    from flexarm.simulation.progress import StepProgress

    bar = StepProgress("identify")  # stderr, a terminal only, after 1 s
    result = identify(
        arm,
        args.fit,
        frequencies=args.frequencies,
        response=args.response,
        shafts=args.shafts,
        kp=kp,
        kd=kd,
        scenario=args.scenario,
        initial=initial,
        signal=args.signal,
        damping=args.damping,
        progress=bar,
    )
    bar.close()
    written = write_report(result, args.out) if args.out is not None else None
    if args.json:
        sys.stdout.write(result.to_json_text() + "\n")
    else:
        print(result.summary())
        if written:
            print(f"wrote {written['report']}, {written['figure']}, {written['json']}")
    if written and args.json:
        print(f"flexarm: wrote the report to {args.out}", file=sys.stderr)
    sys.stdout.flush()
    return 0
