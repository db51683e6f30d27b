"""A rest-to-rest move of an arm file, shaped or not: `flexarm move`."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from flexarm import _validate as v
from flexarm.cli import _args
from flexarm.exceptions import ParameterError, SimulationError

__all__ = ["add_args", "run"]

_SHAPERS = ("zv", "zvd", "zvdd", "ei", "none")


def _shaper_type(text: str) -> str:
    kind = text.strip().lower()
    if kind not in _SHAPERS:
        raise argparse.ArgumentTypeError(
            f"`--shaper` must be one of {', '.join(_SHAPERS)}; got {text!r}"
        )
    return kind


def _count(text: str) -> int:
    try:
        k = int(text)
    except ValueError:
        k = 0
    if k < 1:
        raise argparse.ArgumentTypeError(
            f"`--shaper-modes` must be an integer >= 1; got {text!r}"
        )
    return k


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm move`` arguments on ``parser``."""
    _args.add_arm(parser)
    parser.add_argument(
        "--move",
        required=True,
        metavar="A1,A2,..",
        type=_args.angles("--move"),
        help="absolute target shaft angles [rad], one per joint (the move starts at "
        "rest at theta = 0)",
    )
    _args.add_positive(
        parser,
        "--move-time",
        "T",
        "duration of the (unshaped) move [s], > 0",
        allowed="a time > 0 s",
        required=True,
    )
    parser.add_argument(
        "--profile",
        choices=("bang-bang", "cycloidal"),
        default="bang-bang",
        help="move profile: bang-bang (constant acceleration for T/2, then its "
        "opposite; default) or cycloidal",
    )
    _args.add_drive(
        parser,
        help="drive: held (the shafts follow the reference exactly, default), servo "
        "(a PD loop tracks it; needs --kp and --kd) or free (open loop: the rigid "
        "arm's feed-forward torque)",
        choices=("held", "servo", "free"),
        default="held",
    )
    parser.add_argument(
        "--shaper",
        type=_shaper_type,
        default="none",
        metavar="|".join(_SHAPERS),
        help="input shaper designed from the model (default none)",
    )
    parser.add_argument(
        "--shaper-modes",
        type=_count,
        default=1,
        metavar="N",
        help="design modes the shaper covers, lowest first (default 1)",
    )
    parser.add_argument(
        "--design-stiffness",
        metavar="S",
        type=_args.stiffness("--design-stiffness"),
        help="design the shaper on the arm with this coupling stiffness at every "
        "joint [N m/rad] (inf: the clamped model); default the simulated arm",
    )
    parser.add_argument(
        "--design-frequencies",
        metavar="F1,..",
        type=_args.number_list(
            "--design-frequencies", v.positive, "frequencies > 0 [Hz]"
        ),
        help="design the shaper at these undamped frequencies [Hz] instead",
    )
    parser.add_argument(
        "--design-damping",
        metavar="Z1,..",
        type=_args.number_list("--design-damping", v.damping_ratio, "ratios in [0, 1)"),
        help="damping ratios [-] in [0, 1) of --design-frequencies, one each "
        "(default 0)",
    )
    _args.add_positive(
        parser,
        "--duration",
        "T",
        "simulated time [s] (default: the end of the shaped reference + 3 s)",
        allowed="a time > 0 s",
    )
    _args.add_stiffness(parser)
    _args.add_damping(parser)
    _args.add_positive(
        parser,
        "--tolerance",
        "M",
        "settling band around the target point [m] (default 1e-3)",
        allowed="a distance > 0 m",
        default=1e-3,
    )
    _args.add_run(
        parser,
        "write the samples as CSV: the simulate columns, then theta_ref_i "
        "(+ FILE.meta.json)",
    )
    _args.add_figure(parser, "draw the unshaped and shaped tip responses to this file")
    _args.add_json(parser)


def _design(args: argparse.Namespace) -> dict[str, Any]:
    """The shaper arguments of :func:`flexarm.control.move`, checked."""
    freqs, damping = args.design_frequencies, args.design_damping
    if args.shaper == "none":
        given = [
            flag
            for flag, value in (
                ("--design-stiffness", args.design_stiffness),
                ("--design-frequencies", freqs),
                ("--design-damping", damping),
            )
            if value is not None
        ]
        if given:
            raise ParameterError(
                f"`{given[0]}` needs a shaper type (`--shaper zv|zvd|zvdd|ei`)"
            )
        return {"shaper": None}
    if damping is not None:
        if freqs is None:
            raise ParameterError("`--design-damping` needs `--design-frequencies`")
        if len(damping) != len(freqs):
            raise ParameterError(
                f"`--design-damping` must give one damping ratio per design "
                f"frequency ({len(freqs)}); got {len(damping)}"
            )
    if freqs is not None and args.design_stiffness is not None:
        raise ParameterError(
            "give `--design-frequencies` or `--design-stiffness`, not both"
        )
    return {
        "shaper": args.shaper,
        "shaper_modes": args.shaper_modes,
        "design_stiffness": args.design_stiffness,
        "design_frequencies": None if freqs is None else list(freqs),
        "design_damping": None if damping is None else list(damping),
    }


def _summary(res: Any) -> str:
    d = res.to_json_dict()
    sh = d["shaper"]
    if sh is None:
        shaper = "none"
    else:
        pairs = zip(sh["design_frequencies_hz"], sh["design_damping"], strict=True)
        modes = ", ".join(f"{f:.4g} Hz (zeta {z:.3g})" for f, z in pairs)
        shaper = f"{sh['type'].upper()}, {len(sh['times'])} impulses, on {modes}"
    settle = d["settling_time_s"]
    basis = res.solution.model.basis  # recorded in the CSV sidecar too
    lines = [
        f"{d['arm']}: move, shafts {d['shafts']}"
        + ("" if basis == "paper" else f", basis {basis}"),
        f"  shaper: {shaper}",
        f"  reference ends at {d['move_end_s']:.4f} s; run to {res.solution.t[-1]:g} s",
        f"  tip target: ({d['tip_target'][0]:.6f}, {d['tip_target'][1]:.6f}) m",
        f"  residual vibration after the move: {d['residual_vibration_m']:.6g} m",
        "  settling time: "
        + (
            f"{settle:.4f} s (within {res.tolerance_m:g} m)"
            if settle is not None
            else f"none in the run (band {res.tolerance_m:g} m)"
        ),
        "  peak torque [N m]: " + ", ".join(f"{x:.6g}" for x in d["peak_torque_nm"]),
    ]
    return "\n".join(lines)


def _distance(res: Any) -> Any:
    tip = np.asarray(res.solution.tip_position, dtype=float)
    return np.hypot(tip[0] - res.tip_target[0], tip[1] - res.tip_target[1])


def _plot(args: argparse.Namespace, res: Any, unshaped: Any) -> None:
    from flexarm.plotting.move import plot_tip_responses

    runs = [] if unshaped is None else [(unshaped, "unshaped")]
    label = "unshaped" if res.shaper is None else f"{res.shaper.type.upper()} shaped"
    runs.append((res, label))
    plot_tip_responses(
        [r.solution.t for r, _ in runs],
        [_distance(r) for r, _ in runs],
        labels=[text for _, text in runs],
        move_ends_s=[r.move_end_s for r, _ in runs],
        tolerance_m=res.tolerance_m,
        title=f"{res.solution.model.arm.name}: move, shafts {res.shafts}",
        path=args.plot,
    )


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm move``; return the exit status (0 = success)."""
    from flexarm.control import move
    from flexarm.simulation import DEFAULT_ATOL, DEFAULT_RTOL, DEFAULT_SAMPLE_RATE

    fs = DEFAULT_SAMPLE_RATE if args.sample_rate is None else args.sample_rate
    if args.duration is not None:
        v.sample_count("--sample-rate", args.duration, fs)
    arm = _args.load_arm(args)
    n = arm.n_links
    target = _args.theta_ref(args.move, n, "--move")
    kp, kd = _args.servo_gains(args, n)
    design = _design(args)
    out = Path(args.out) if args.out else None
    _args.check_output_dirs(("--out", out), ("--plot", args.plot))  # before the run
    model = _args.assemble(args, arm, time_domain=True, interpreted_modes=True)
    options: dict[str, Any] = {
        "target": target,
        "move_time": args.move_time,
        "profile": args.profile,
        "shafts": args.shafts,
        "kp": kp,
        "kd": kd,
        "tolerance": args.tolerance,
        "sample_rate": fs,
        "rtol": DEFAULT_RTOL if args.rtol is None else args.rtol,
        "atol": DEFAULT_ATOL if args.atol is None else args.atol,
        "method": args.method,
        "progress": True,
    }
    # the simulation writes its (partial) CSV if the run fails; on success the
    # move's CSV, with theta_ref_i, replaces it
    res = move(model, duration=args.duration, out=out, **design, **options)
    notices = sys.stderr if args.json else sys.stdout
    unshaped = None
    if args.plot and res.shaper is not None:
        try:  # the same move, unshaped, over the same time span
            unshaped = move(
                model, duration=float(res.solution.t[-1]), shaper=None, **options
            )
        except SimulationError as err:
            print(f"the unshaped comparison run failed: {err}", file=sys.stderr)
    if out is not None:
        res.to_csv(out)
    if args.json:
        sys.stdout.write(json.dumps(res.to_json_dict(), allow_nan=False) + "\n")
    else:
        print(_summary(res))
    if out is not None:
        print(f"wrote {out} and {out.with_name(out.stem + '.meta.json')}", file=notices)
    if args.plot:
        _plot(args, res, unshaped)
        print(f"wrote {args.plot}", file=notices)
    sys.stdout.flush()
    return 0
