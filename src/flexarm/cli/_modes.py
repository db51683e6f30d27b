"""Link natural frequencies and mode shapes of an arm file: `flexarm modes`."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from flexarm.cli import _args
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.modal.shapes import LinkModes

__all__ = ["add_args", "modes_report", "run"]

#: Frequencies below this [Hz] are reported as exactly 0 (mechanism modes).
_ZERO_HZ = 1e-6


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm modes`` arguments on ``parser``."""
    _args.add_arm(parser)
    _args.add_stiffness(
        parser,
        help="coupling stiffness of every joint [N m/rad]: a number >= 0, 0 = hinge, "
        "inf = clamped (overrides the file)",
    )
    _args.add_modes(parser)
    parser.add_argument(
        "--theta-ref",
        metavar="A,B,...",
        type=_args.angles(),
        help="reference joint angles for the tip loads [rad], one per link "
        "(default: fully stretched)",
    )
    parser.add_argument(
        "--no-coupling",
        action="store_true",
        help="leave out the tip first-moment term MD (as De Luca & Siciliano 1991 do)",
    )
    _args.add_json(parser)
    _args.add_figure(
        parser,
        "draw the link mode shapes to this file; with --whole-arm, the whole-arm "
        "modes as the deformed arm (one panel per mode) and the link modes to "
        "FILE_links.png",
    )
    parser.add_argument(
        "--whole-arm",
        action="store_true",
        help="also the natural frequencies of the assembled arm (undamped, at "
        "theta_ref)",
    )
    parser.add_argument(
        "--shafts",
        choices=("free", "held"),
        default=None,
        help="with --whole-arm: actuator shafts free (u = 0) or held; default held",
    )
    _args.add_basis(
        parser,
        help="with --whole-arm: the link mode basis, paper (default, MODEL.md §2), "
        "hub (the joint's hub inertia in the link's base condition), pinned or "
        "shaft (each link's rotation against its shaft a coordinate, with hinged or "
        "spring modes) or auto (the one of the drive: held hub, free pinned)",
    )
    parser.set_defaults(basis=None)


def _json_float(x: float) -> float | str:
    return "inf" if math.isinf(x) else float(x)


def modes_report(
    arm: ArmDescription, link_modes: Sequence[LinkModes]
) -> dict[str, Any]:
    """The JSON-ready report of ``flexarm modes --json``.

    Parameters
    ----------
    arm : ArmDescription
        The arm analysed.
    link_modes : sequence of LinkModes
        Its link modes, link 1 first.

    Returns
    -------
    dict
        ``{"arm": name, "links": [{"index", "stiffness", "tip_mass", "tip_inertia",
        "tip_coupling", "frequencies_hz", "beta_l"}, ...]}``; ``index`` is 1-based,
        ``stiffness`` [N m/rad] is the string ``"inf"`` when clamped, tip values in kg,
        kg m^2, kg m.
    """
    links = []
    for i, lm in enumerate(link_modes):
        links.append(
            {
                "index": i + 1,
                "stiffness": _json_float(lm.stiffness),
                "tip_mass": float(lm.tip.mass),
                "tip_inertia": float(lm.tip.inertia),
                "tip_coupling": float(lm.tip.coupling),
                "frequencies_hz": [float(f) for f in lm.frequencies_hz],
                "beta_l": [float(b) for b in lm.beta_l],
            }
        )
    return {"arm": arm.name, "links": links}


def _whole_arm(
    arm: ArmDescription,
    link_modes: Sequence[LinkModes],
    shafts: str,
    theta_ref: list[float] | None,
    basis: str = "paper",
) -> tuple[dict[str, Any], tuple[Any, Any]]:
    import numpy as np

    from flexarm.analysis.whole_arm import whole_arm_modes
    from flexarm.dynamics.assemble import assemble_model

    model = assemble_model(arm, tuple(link_modes), damping="none")
    result = whole_arm_modes(model, shafts=shafts, theta_ref=theta_ref)
    freqs = np.sort(np.asarray(result.frequencies_hz, dtype=float))
    out = [0.0 if abs(f) < _ZERO_HZ else float(f) for f in freqs]
    return {"shafts": shafts, "basis": basis, "frequencies_hz": out}, (result, model)


def _links_path(path: str) -> Path:
    """``arm.png`` -> ``arm_links.png``: the link modes beside the whole-arm figure."""
    p = Path(path)
    return p.with_name(f"{p.stem}_links{p.suffix}")


def _plot_whole_arm(arm: ArmDescription, result: Any, model: Any, path: str) -> None:
    """The whole-arm modes as the deformed arm, one panel per mode (MODEL.md §3)."""
    import numpy as np

    from flexarm.analysis.whole_arm import mode_outlines
    from flexarm.plotting.modes import plot_arm_modes

    drawn = mode_outlines(result, model)
    labels = [
        f"mode {j + 1}: " + ("0 Hz (mechanism)" if abs(f) < _ZERO_HZ else f"{f:.4g} Hz")
        for j, f in enumerate(drawn.frequencies_hz)
    ]
    fig = plot_arm_modes(
        drawn.undeformed.links,
        np.stack([d.links for d in drawn.deformed]),
        labels=labels,
        title=f"{arm.name}: whole-arm modes, shafts {drawn.shafts}",
    )
    fig.savefig(path, dpi=120)


def _format_table(
    arm: ArmDescription, report: dict[str, Any], coupling: bool, theta: str
) -> str:
    lines = [
        f"{arm.name}",
        f"link modes (MODEL.md §2): tip coupling MD {'on' if coupling else 'off'}, "
        f"reference configuration {theta}",
        "",
        f"{'link':>4} {'sigma [N m/rad]':>15} {'M_L [kg]':>10} {'J_L [kg m^2]':>13} "
        f"{'MD [kg m]':>10} {'mode':>5} {'beta*l [-]':>11} {'f [Hz]':>11}",
    ]
    for link in report["links"]:
        sigma = link["stiffness"]
        s_text = "inf" if sigma == "inf" else f"{sigma:g}"
        for k, (b, f) in enumerate(
            zip(link["beta_l"], link["frequencies_hz"], strict=True)
        ):
            head = (
                f"{link['index']:>4} {s_text:>15} {link['tip_mass']:>10.5g} "
                f"{link['tip_inertia']:>13.5g} {link['tip_coupling']:>10.5g}"
                if k == 0
                else " " * 56
            )
            lines.append(f"{head} {k + 1:>5} {b:>11.6f} {f:>11.4f}")
    whole = report.get("whole_arm")
    if whole is not None:
        lines += [
            "",
            f"whole arm, shafts {whole['shafts']}, basis {whole['basis']} (undamped, "
            "linearised at the reference configuration):",
            "  f [Hz]: " + ", ".join(f"{f:.4f}" for f in whole["frequencies_hz"]),
        ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Execute ``flexarm modes``; return the exit status."""
    if args.shafts is not None and not args.whole_arm:
        raise ParameterError("`--shafts` needs `--whole-arm`")
    if args.basis is not None and not args.whole_arm:
        raise ParameterError("`--basis` needs `--whole-arm`")
    arm = _args.load_arm(args)
    basis, drive = _args.model_basis(args.basis or "paper", args.shafts or "held", arm)
    theta = _args.theta_ref(args.theta_ref, arm.n_links)
    coupling = not args.no_coupling

    from flexarm._jit import interpreted
    from flexarm.modal.analysis import modal_analysis

    # one arm's link modes take milliseconds as Python: no numba start-up for them
    # (issue 11, instant start); the compiled kernels agree to rounding
    with interpreted():
        if basis in ("pinned", "shaft"):  # built for the drive (docs/modal.md §9)
            from flexarm.modal.moment_free import drive_modal_analysis

            link_modes = drive_modal_analysis(
                arm, basis=basis, shafts=drive, theta_ref=theta, coupling=coupling
            )
        else:
            link_modes = modal_analysis(
                arm, theta_ref=theta, coupling=coupling, basis=basis
            )
    report = modes_report(arm, link_modes)
    if args.whole_arm:
        report["basis"] = basis  # the link modes below are of this basis
    _args.check_output_dirs(("--plot", args.plot))
    links_plot = args.plot
    if args.whole_arm:
        report["whole_arm"], (result, model) = _whole_arm(
            arm, link_modes, args.shafts or "held", theta, basis
        )
        if args.plot:  # the whole arm in FILE, the link modes beside it
            _plot_whole_arm(arm, result, model, args.plot)
            links_plot = str(_links_path(args.plot))
    if args.plot:
        from flexarm.plotting.modes import plot_mode_shapes

        fig = plot_mode_shapes(link_modes, title=arm.name)
        fig.savefig(links_plot, dpi=120)

    if args.json:
        import json

        sys.stdout.write(json.dumps(report, allow_nan=False) + "\n")
    else:
        theta_text = "fully stretched" if theta is None else f"theta_ref = {theta} rad"
        print(_format_table(arm, report, coupling, theta_text))
        if args.plot and args.whole_arm:
            print(f"whole-arm mode shapes written to {args.plot}")
        if args.plot:
            print(f"mode shapes written to {links_plot}")
    return 0
