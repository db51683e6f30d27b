"""Dimensionless maps: beta l over s and the tip ratios, whole-arm f(sigma)/f(inf)."""

from __future__ import annotations

import argparse
import json

from flexarm import _validate as v
from flexarm.cli import _args
from flexarm.exceptions import ParameterError
from flexarm.io.netcdf import require_xarray

__all__ = ["add_args", "run"]

#: Most points of one axis (``--points``).
MAX_POINTS = 2000


def _points(name: str, value: object) -> int:
    """An integer number of grid points in [2, MAX_POINTS]."""
    out = v.as_float(name, value)
    if not out.is_integer() or not 2 <= out <= MAX_POINTS:
        raise ParameterError(f"`{name}` must be an integer in [2, {MAX_POINTS}]")
    return int(out)


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the arguments of ``flexarm maps`` on ``parser``."""
    parser.description = (
        "Write the dimensionless maps (MODEL.md §2, the paper's future work) into "
        "DIR: beta_l.nc (Omega = beta l over s = sigma l / EI from 0 to inf and the "
        "tip mass, inertia and coupling ratios mu, j, c), whole_arm_ratio.nc (the "
        "whole-arm ratios f(sigma)/f(inf) of the paper's Table 1 arm, shafts held "
        "and free), and their figures beta_l.png and whole_arm_ratio.png. Needs the "
        'sweep extra: pip install "flexarm[sweep]".'
    )
    parser.add_argument(
        "--out",
        "-o",
        default="maps",
        metavar="DIR",
        help="output directory (default: maps/)",
    )
    parser.add_argument(
        "--modes",
        type=_args.mode_count("--modes"),
        default=3,
        metavar="K",
        help="modes of the beta l map, and assumed modes per link of the whole arm "
        f"({_args.MODES_ALLOWED}; default 3)",
    )
    parser.add_argument(
        "--points",
        type=_args.number("--points", _points, f"an integer in [2, {MAX_POINTS}]"),
        default=25,
        metavar="N",
        help="log points of s and of sigma (plus the exact 0 and inf) and linear "
        "points of mu over [0, 2] (default 25)",
    )
    parser.add_argument(
        "--j",
        type=_args.number_list("--j", v.non_negative, "numbers >= 0"),
        default=(0.0, 0.1, 0.5),
        metavar="J1[,J2..]",
        help="tip inertia ratios J_L / (rho l^3), increasing (default 0,0.1,0.5)",
    )
    parser.add_argument(
        "--c",
        type=_args.number_list("--c", v.finite, "finite numbers"),
        default=(0.0,),
        metavar="C1[,C2..]",
        help="tip coupling ratios MD / (rho l^2), increasing; points with "
        "mu j < c^2 (no such body) are NaN (default 0)",
    )
    parser.add_argument(
        "--json", action="store_true", help="print a JSON summary on stdout"
    )


def run(args: argparse.Namespace) -> int:
    """Run ``flexarm maps``; return the exit status."""
    require_xarray()  # before the work: a missing extra is one line, exit 2
    from flexarm.simulation.progress import StepProgress
    from flexarm.study.maps import dimensionless_maps

    bar = StepProgress("maps")  # stderr, a terminal only, after 1 s
    result = dimensionless_maps(
        args.out,
        modes=args.modes,
        points=args.points,
        j=args.j,
        c=args.c,
        progress=bar,
    )
    bar.close()
    summary = result.summary()
    if args.json:
        print(json.dumps(summary))
        return 0
    for name, path in summary["files"].items():
        print(f"{name}: {path}")
    limits = summary["beta_l_limits_mu0_j0_c0"]
    for end, values in limits.items():
        text = ", ".join(f"{x:.6f}" for x in values)
        print(f"beta l at the {end} (mu = j = c = 0): {text}")
    return 0
