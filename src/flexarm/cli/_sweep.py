"""A grid of arms and run settings, to NetCDF and CSV: `flexarm sweep`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from flexarm.cli import _args
from flexarm.exceptions import ParameterError

__all__ = ["add_args", "run"]

_PARAM_HELP = (
    "a parameter and its values, PATH=SPEC (repeat the flag): PATH an arm-file key "
    "path (links and joints numbered from 1, * for all: joints.1.stiffness, "
    "joints.*.stiffness, links.2.length, links.1.modes, payload.mass, ...) or a run "
    "setting (servo.kp.N, servo.kd.N [gains], shafts held|servo|free, damping "
    "none|paper|modal:Z, damping.modal [zeta], kinematics, shaper "
    "none|zv|zvd|zvdd|ei, shaper.modes, move.target.N [rad], move.time [s], "
    "duration [s], tolerance [m]); SPEC lin:A:B:N | log:A:B:N (both ends "
    "included) | list:V1,V2,.. (inf allowed) | V (one value: fixed, no dimension)"
)
_OUTPUTS_HELP = (
    "comma-separated outputs: link_frequencies, whole_arm_held, whole_arm_free, "
    "whole_arm_servo (needs servo.kp.*, servo.kd.*), and the metrics of the paper's "
    "release (peak_tip_deflection, final_tip_deflection, or release for both) and of "
    "a move (residual_vibration, settling_time, peak_torque, move_end, or move for "
    "all; needs move.target.*, move.time); default link_frequencies"
)


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm sweep`` arguments on ``parser``."""
    _args.add_arm(parser)
    parser.add_argument(
        "--param",
        action="append",
        required=True,
        metavar="PATH=SPEC",
        help=_PARAM_HELP,
    )
    parser.add_argument(
        "--zip",
        action="store_true",
        help="zip the swept parameters (equal lengths, one dimension `point`) "
        "instead of their product",
    )
    parser.add_argument(
        "--outputs", default="link_frequencies", metavar="NAMES", help=_OUTPUTS_HELP
    )
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: every core; 1 runs in this process)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster of this scheduler, tcp://HOST:PORT (extra "
        "`dask`)",
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="FILE.nc",
        help="the NetCDF file (h5netcdf); FILE.nc.partial/ keeps finished points "
        "until the sweep is complete: run the same command again to resume",
    )
    parser.add_argument(
        "--csv",
        metavar="FILE.csv",
        help="also write long-form CSV: point, <parameters>, variable, link, mode, "
        "joint, value, unit",
    )
    parser.add_argument(
        "--chunk-size",
        type=int,
        metavar="K",
        help="points per chunk (default about 1/32 of the grid, at most 64 modal or "
        "4 simulated points)",
    )
    _args.add_figure(
        parser,
        "draw the first output variable: a map over two swept parameters, lines "
        "over one",
    )
    parser.add_argument(
        "--plot-mode",
        type=int,
        default=1,
        metavar="K",
        help="the mode (from 1) the figure shows (default 1; of link 1 for "
        "link_frequencies)",
    )


def _params(items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        path, sep, spec = item.partition("=")
        if not sep or not path.strip():
            raise ParameterError(
                f"`--param` must be PATH=SPEC, e.g. joints.1.stiffness=log:1:1e5:50; "
                f"got {item!r}"
            )
        if path.strip() in out:
            raise ParameterError(f"`--param` {path.strip()} is given twice")
        out[path.strip()] = spec
    return out


def _require_extras() -> None:
    from flexarm._optional import optional_import

    try:
        for module in ("xarray", "h5netcdf", "h5py"):
            optional_import(module, "sweep")
    except ModuleNotFoundError as err:
        raise ParameterError(str(err)) from None


def _plot(ds: Any, path: str, mode: int) -> None:
    from flexarm.sweep.plot import plot_dataset

    plot_dataset(ds, path, mode=mode)


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm sweep``; return the exit status (0 = success)."""
    _require_extras()
    from flexarm.io.arm_file import load_arm
    from flexarm.sweep.run import partial_dir, points_kept, run_sweep
    from flexarm.sweep.spec import SweepSpec

    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"`--workers` must be an integer >= 1; got {args.workers}")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise ParameterError(
            f"`--chunk-size` must be an integer >= 1; got {args.chunk_size}"
        )
    if args.plot_mode < 1:
        raise ParameterError(
            f"`--plot-mode` must be an integer >= 1; got {args.plot_mode}"
        )
    _args.check_output_dirs(
        ("--out", args.out), ("--csv", args.csv), ("--plot", args.plot)
    )
    arm = load_arm(args.arm)
    spec = SweepSpec.build(arm, _params(args.param), args.outputs, zip=args.zip)
    kept = points_kept(args.out, spec)  # refuses another spec's points
    if kept is not None:
        print(
            f"resuming: {kept[0]} of {kept[1]} points kept in {partial_dir(args.out)}",
            file=sys.stderr,
        )
    try:
        ds = run_sweep(
            spec,
            workers=args.workers,
            scheduler=args.scheduler,
            out=args.out,
            csv=args.csv,
            chunk_size=args.chunk_size,
            progress=True,
        )
    except KeyboardInterrupt:
        kept = points_kept(args.out)
        done = f"{kept[0]} of {kept[1]} points" if kept else "the finished points"
        print(
            f"flexarm: error: interrupted; {done} kept in {partial_dir(args.out)}: "
            "run the same command again to resume",
            file=sys.stderr,
        )
        return 130
    except Exception:
        kept = points_kept(args.out)
        if kept is not None and kept[0]:
            print(
                f"flexarm: {kept[0]} of {kept[1]} points kept in "
                f"{partial_dir(args.out)}: run the same command again to resume",
                file=sys.stderr,
            )
        raise
    dims = ", ".join(f"{d}: {n}" for d, n in ds.sizes.items())
    print(f"{len(spec)} points ({dims}); variables: {', '.join(ds.data_vars)}")
    print(f"wrote {Path(args.out)}")
    if args.csv:
        print(f"wrote {args.csv}")
    if args.plot:
        _plot(ds, args.plot, args.plot_mode)
        print(f"wrote {args.plot}")
    sys.stdout.flush()
    return 0
