"""The linear model of an arm file for python-control or MATLAB: `flexarm linearize`."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from flexarm.cli import _args
from flexarm.exceptions import ParameterError

__all__ = ["add_args", "run"]

#: Points of the frequency axis drawn by ``--bode``.
_BODE_POINTS = 600
#: ``--input`` choices: the input names they select are ``NAME_i``.
_BODE_INPUTS = ("u", "theta_ref")


def _bode_inputs(inputs: tuple[str, ...], kind: str | None) -> list[int]:
    """Columns of ``B`` drawn by ``--bode``: all, or the inputs ``KIND_i``."""
    if kind is None:
        return list(range(len(inputs)))
    prefix = f"{kind}_"
    picked = [
        k
        for k, name in enumerate(inputs)
        if name.startswith(prefix) and name[len(prefix) :].isdigit()
    ]
    if not picked:
        needs = "--shafts free" if kind == "u" else "--shafts servo"
        raise ParameterError(
            f"`--input {kind}` selects the inputs {kind}_i of `{needs}`; this "
            f"model's inputs are {', '.join(inputs)}"
        )
    return picked


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm linearize`` arguments on ``parser``."""
    _args.add_arm(parser)
    _args.add_stiffness(parser)
    _args.add_modes(parser)
    _args.add_drive(
        parser,
        help="drive (MODEL.md §7): free (inputs: joint torques u_i, default), held "
        "(inputs: shaft accelerations theta_i_ddot) or servo (a PD loop; inputs: "
        "theta_ref_i, theta_ref_i_dot)",
    )
    _args.add_damping(parser)
    _args.add_kinematics(parser)
    _args.add_basis(parser)
    parser.add_argument(
        "--outputs",
        metavar="NAMES",
        help="comma-separated outputs among theta_i, beta_i, tip_x, tip_y, "
        "tip_deflection, y_i_tip, root_moment_i and the state names, or 'states'; "
        "default tip_y and the shaft angles (held: tip_deflection)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--out",
        metavar="FILE.mat|FILE.json|FILE.npz",
        help="write the model: MATLAB (for ss(A,B,C,D,'StateName',StateName,..)), "
        "JSON or NumPy",
    )
    _args.add_figure(
        parser,
        "draw the Bode diagram (magnitude and phase of each output over each input) "
        "to this file",
        flag="--bode",
    )
    parser.add_argument(
        "--input",
        choices=_BODE_INPUTS,
        default=None,
        help="with --bode: draw only over the joint torques u_i (--shafts free) or "
        "the servo references theta_ref_i (--shafts servo); default every input",
    )


def _bode_axis(freqs: Any) -> Any:
    import numpy as np

    f = np.asarray(freqs, dtype=float)
    f = f[f > 0.0]
    lo = f.min() / 10.0 if f.size else 0.1
    hi = f.max() * 3.0 if f.size else 100.0
    return np.logspace(math.log10(lo), math.log10(hi), _BODE_POINTS)


def _summary(lin: Any) -> str:
    lines = [
        f"{lin.name}: linear model, shafts {lin.shafts}, basis {lin.basis}, "
        f"{lin.n_states} states, "
        f"{len(lin.inputs)} inputs, {len(lin.outputs)} outputs",
        "  inputs:  "
        + ", ".join(
            f"{n} [{u}]" for n, u in zip(lin.inputs, lin.input_units, strict=True)
        ),
        "  outputs: "
        + ", ".join(
            f"{n} [{u}]" for n, u in zip(lin.outputs, lin.output_units, strict=True)
        ),
    ]
    if lin.damping_ratios is None:
        lines.append(
            "  undamped frequencies [Hz]: "
            + ", ".join(f"{f:.4f}" for f in lin.frequencies_hz)
        )
    else:
        lines.append("  closed-loop modes: f [Hz] (zeta)")
        lines += [
            f"    {f:10.4f} ({z:.4f})"
            for f, z in zip(lin.frequencies_hz, lin.damping_ratios, strict=True)
        ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm linearize``; return the exit status (0 = success)."""
    from flexarm.analysis.export import EXPORT_SUFFIXES
    from flexarm.analysis.linearization import linearize
    from flexarm.dynamics import assemble_model

    arm = _args.load_arm(args)
    n = arm.n_links
    kp, kd = _args.servo_gains(args, n)
    out = Path(args.out) if args.out else None
    if out is not None and out.suffix.lower() not in EXPORT_SUFFIXES:
        raise ParameterError(
            f"`--out` must end in .mat, .json or .npz; got {out.name!r}"
        )
    if args.input is not None and not args.bode:
        raise ParameterError("`--input` chooses the inputs of `--bode`; give `--bode`")
    _args.check_output_dirs(("--out", out), ("--bode", args.bode))
    model = assemble_model(
        arm, damping=args.damping, kinematics=args.kinematics, basis=args.basis
    )
    lin = linearize(model, shafts=args.shafts, kp=kp, kd=kd, outputs=args.outputs)
    columns = _bode_inputs(lin.inputs, args.input) if args.bode else []
    notices = sys.stderr if args.json else sys.stdout
    if args.json:
        sys.stdout.write(json.dumps(lin.as_dict(), allow_nan=False) + "\n")
    else:
        print(_summary(lin))
    if out is not None:
        lin.save(out)
        print(f"wrote {out}", file=notices)
    if args.bode:
        from flexarm.plotting.bode import plot_bode

        f = _bode_axis(lin.frequencies_hz)
        plot_bode(
            f,
            lin.frequency_response(f)[:, columns],
            inputs=[lin.inputs[k] for k in columns],
            outputs=lin.outputs,
            input_units=[lin.input_units[k] for k in columns],
            output_units=lin.output_units,
            title=f"{lin.name}, shafts {lin.shafts}",
            path=args.bode,
        )
        print(f"wrote {args.bode}", file=notices)
    sys.stdout.flush()
    return 0
