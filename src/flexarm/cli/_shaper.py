"""Input-shaper impulse sequences and their sensitivity: `flexarm shaper`."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import numpy as np

from flexarm import _validate as v
from flexarm.cli import _args
from flexarm.control.shapers import SHAPER_TYPES, Shaper, design_shaper
from flexarm.exceptions import ParameterError

__all__ = ["add_args", "run", "shaper_report"]

#: Points of the sensitivity curve drawn by ``--plot``.
_PLOT_POINTS = 2001


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the ``flexarm shaper`` arguments on ``parser``."""
    parser.add_argument(
        "--type",
        required=True,
        metavar="|".join(SHAPER_TYPES),
        help="shaper type: zero vibration (zv), ZV and derivative (zvd), ZV and two "
        "derivatives (zvdd), extra-insensitive (ei)",
    )
    parser.add_argument(
        "--frequency",
        required=True,
        metavar="F1[,F2..]",
        type=_args.number_list("--frequency", v.positive, "frequencies > 0 [Hz]"),
        help="undamped natural frequencies of the modes [Hz], each > 0; several "
        "modes are shaped by convolution",
    )
    parser.add_argument(
        "--damping",
        metavar="Z1[,Z2..]",
        type=_args.number_list("--damping", v.damping_ratio, "ratios in [0, 1)"),
        help="damping ratios of the modes [-] in [0, 1), one per frequency (default 0)",
    )
    parser.add_argument(
        "--vtol",
        metavar="V",
        type=_args.number("--vtol", v.vibration_tolerance, "a number in (0, 1)"),
        help="vibration tolerance of an EI shaper [-] in (0, 1) (default 0.05)",
    )
    _args.add_json(parser)
    _args.add_figure(
        parser, "draw the sensitivity curve (residual vibration against frequency)"
    )


def _build(args: argparse.Namespace) -> Shaper:
    kind = str(args.type).strip().lower()
    if kind not in SHAPER_TYPES:
        raise ParameterError(
            f"`--type` must be one of {', '.join(SHAPER_TYPES)}; got {args.type!r}"
        )
    freqs = list(args.frequency)
    damping = None if args.damping is None else list(args.damping)
    if damping is not None:
        if len(damping) != len(freqs):
            raise ParameterError(
                f"`--damping` must give one damping ratio per frequency "
                f"({len(freqs)}); got {len(damping)}"
            )
    vtol = 0.05
    if args.vtol is not None:
        if kind != "ei":
            raise ParameterError(f"`--vtol` applies to `--type ei` only; got {kind}")
        vtol = args.vtol
    return design_shaper(kind, freqs, damping, vtol=vtol)


def shaper_report(shaper: Shaper) -> dict[str, Any]:
    """The JSON-ready report of ``flexarm shaper --json``.

    Parameters
    ----------
    shaper : Shaper

    Returns
    -------
    dict
        ``{"type", "times", "amplitudes", "duration", "design_frequencies_hz",
        "design_damping", "vtol"}``: times [s] from 0, amplitudes [-] summing to 1,
        duration [s] (the last time), design frequencies [Hz] and damping ratios
        [-] one per mode, ``vtol`` [-] (null unless EI).
    """
    return shaper.to_dict()


def _band_text(shaper: Shaper, f: float, z: float, level: float) -> str:
    try:
        band = shaper.insensitivity(level, frequency_hz=f, damping=z)
    except ParameterError:
        return "(no band)"
    return f"f/f_k in [{band.low:.4f}, {band.high:.4f}], width {band.width:.4f}"


def _format_table(shaper: Shaper) -> str:
    level = 0.05
    modes = ", ".join(
        f"{f:g} Hz (zeta {z:g})"
        for f, z in zip(
            shaper.design_frequencies_hz, shaper.design_damping, strict=True
        )
    )
    head = f"{shaper.type.upper()} shaper"
    if shaper.vtol is not None:
        head += f" (vtol {shaper.vtol:g})"
    lines = [
        f"{head}: {shaper.n_impulses} impulses, duration {shaper.duration:.6f} s",
        f"design modes: {modes}",
        "",
        f"{'k':>4} {'time [s]':>12} {'amplitude [-]':>14}",
    ]
    for k, (t, a) in enumerate(zip(shaper.times, shaper.amplitudes, strict=True)):
        lines.append(f"{k + 1:>4} {t:>12.6f} {a:>14.6f}")
    lines += ["", f"{100 * level:g} % insensitivity (residual vibration <= {level:g}):"]
    for k, (f, z) in enumerate(
        zip(shaper.design_frequencies_hz, shaper.design_damping, strict=True)
    ):
        lines.append(f"  mode {k + 1} ({f:g} Hz): {_band_text(shaper, f, z, level)}")
    return "\n".join(lines)


def _plot(shaper: Shaper, path: str) -> None:
    from flexarm.plotting.shaper import plot_sensitivity

    f_max = 2.0 * max(shaper.design_frequencies_hz)
    freqs = np.linspace(0.0, f_max, _PLOT_POINTS)
    z = min(shaper.design_damping)
    fig = plot_sensitivity(
        freqs,
        shaper.sensitivity(freqs, damping=z),
        design_frequencies_hz=shaper.design_frequencies_hz,
        level=0.05,
        label=f"{shaper.type.upper()}, mode damping {z:g}",
        title=f"{shaper.type.upper()} shaper sensitivity",
    )
    fig.savefig(path, dpi=120)


def run(args: argparse.Namespace) -> int:
    """Execute ``flexarm shaper``; return the exit status."""
    shaper = _build(args)
    if args.plot:
        _plot(shaper, args.plot)
    if args.json:
        sys.stdout.write(json.dumps(shaper_report(shaper), allow_nan=False) + "\n")
    else:
        print(_format_table(shaper))
        if args.plot:
            print(f"sensitivity curve written to {args.plot}")
    return 0
