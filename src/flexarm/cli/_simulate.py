"""Time response of an arm file: `flexarm simulate`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from flexarm import _validate as v
from flexarm.cli import _args
from flexarm.exceptions import SimulationError

__all__ = ["add_args", "run"]

_TORQUE_HELP = (
    "joint torques [N m], one value per joint: zero | constant:U1,U2 | "
    "step:T:U1,U2 (0 before T s) | bang-bang:TS:TE:A1,A2 (+A until TS, -A until TE, "
    "then 0) | table:FILE.csv (columns t,u_1..u_n, piecewise linear); default zero; "
    "with --shafts servo it is added to the loop's torque"
)


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm simulate`` arguments on ``parser``."""
    _args.add_arm(parser)
    _args.add_positive(
        parser,
        "--duration",
        "T",
        "simulated time [s], > 0",
        allowed="a time > 0 s",
        required=True,
    )
    _args.add_stiffness(parser)
    parser.add_argument(
        "--scenario",
        choices=("paper", "rest"),
        default="rest",
        help="initial state: paper = link 1 bent statically to a 0.01 m tip "
        "deflection by a tip force, then released (MODEL.md §5); rest (default)",
    )
    _args.add_drive(
        parser,
        help="actuator shafts free (driven by the torque, default), held "
        "(theta fixed; a joint with sigma = 0 still swings on its hinge) or servo "
        "(a PD loop to theta = 0: u = kp (0 - theta) + kd (0 - theta_dot); needs "
        "--kp and --kd)",
    )
    _args.add_damping(parser)
    parser.add_argument("--torque", default="zero", metavar="SPEC", help=_TORQUE_HELP)
    _args.add_run(
        parser,
        "write the samples as CSV (+ FILE.meta.json with units and settings); "
        "written also, partially, if the run fails",
        kinematics_help="small-slope (default, MODEL.md §3) or consistent: exact "
        "rotation of the link-tip frames and axial foreshortening, second order in "
        "the slopes",
    )
    _args.add_figure(parser, "draw the response to this file")


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm simulate``; return the exit status (0 = success)."""
    from flexarm.simulation import (
        DEFAULT_ATOL,
        DEFAULT_RTOL,
        DEFAULT_SAMPLE_RATE,
        Solution,
        parse_torque_spec,
        simulate,
        simulate_to_csv,
    )
    from flexarm.simulation.limits import check_output_size
    from flexarm.simulation.solution import column_count

    fs = DEFAULT_SAMPLE_RATE if args.sample_rate is None else args.sample_rate
    # streamed to --out (without --plot, which needs every sample in memory)
    stream = bool(args.out) and not args.plot
    if not stream:
        v.sample_count("--sample-rate", args.duration, fs)
    rtol = DEFAULT_RTOL if args.rtol is None else args.rtol
    atol = DEFAULT_ATOL if args.atol is None else args.atol
    arm = _args.load_arm(args)
    kp, kd = _args.servo_gains(args, arm.n_links)
    torque = parse_torque_spec(args.torque, arm.n_links)
    model = _args.assemble(args, arm, time_domain=True, interpreted_modes=True)
    out = Path(args.out) if args.out else None
    _args.check_output_dirs(("--out", out), ("--plot", args.plot))  # before the run
    servo = args.shafts == "servo"  # --torque is then added to the loop's torque
    options = {
        "torque": None if servo else torque,
        "feedforward": torque if servo else None,
        "shafts": args.shafts,
        "kp": kp,
        "kd": kd,
        "sample_rate": fs,
        "rtol": rtol,
        "atol": atol,
        "method": args.method,
        "scenario": args.scenario,
        "progress": True,
    }
    check_output_size(
        model.n_q, model.n_links,
        column_count(model.n_links, model.n_q, args.shafts == "held"), args.duration,
        fs,
        out=out, in_memory=not stream, rate_name="--sample-rate", out_name="--out",
        stream_hint="give `--out FILE.csv` (without `--plot`) to stream them to a file",
    )  # fmt: skip
    if stream and out is not None:
        run = simulate_to_csv(model, args.duration, out, **options)
        print(run.summary())
        print(f"wrote {out} and {out.with_name(out.stem + '.meta.json')}")
        sys.stdout.flush()
        return 0
    try:
        sol = simulate(model, args.duration, out=out, **options)
    except SimulationError as err:
        part = err.partial
        if args.plot and isinstance(part, Solution) and part.t.size > 1:
            part.plot(args.plot)
        raise
    print(sol.summary())
    if out is not None:
        print(f"wrote {out} and {out.with_name(out.stem + '.meta.json')}")
    if args.plot:
        sol.plot(args.plot)
        print(f"wrote {args.plot}")
    sys.stdout.flush()
    return 0
