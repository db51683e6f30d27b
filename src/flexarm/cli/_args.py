"""The CLI's shared arguments: each flag's parser written once, on flexarm._validate.

Every value flag is parsed by an argparse ``type=`` callable made here: it turns the
text into a number once and applies the rule of :mod:`flexarm._validate`. A bad value
raises :class:`argparse.ArgumentTypeError` whose message names the flag and the
allowed range (``\\`--stiffness\\` must be in [0, inf] N m/rad; got -1``); the
``flexarm`` parser prints it as one line ``flexarm: error: ...`` and exits 2. The
subcommands then receive validated values, not text.
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from flexarm import _validate as v
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError

__all__ = [
    "METHODS",
    "MODES_ALLOWED",
    "STIFFNESS_ALLOWED",
    "add_arm",
    "add_damping",
    "add_drive",
    "add_figure",
    "add_gains",
    "add_integration",
    "add_kinematics",
    "add_modes",
    "add_positive",
    "add_stiffness",
    "angles",
    "assemble",
    "check_output_dirs",
    "gains",
    "joint_gains",
    "load_arm",
    "mode_count",
    "model_basis",
    "number",
    "number_list",
    "positive",
    "servo_gains",
    "stiffness",
    "theta_ref",
]

#: What ``--stiffness`` accepts, as the messages say it.
STIFFNESS_ALLOWED = "a number in [0, inf] N m/rad (or inf)"
#: What ``--modes`` (and ``--modes-max``) accept.
MODES_ALLOWED = f"an integer in [{v.MIN_MODES}, {v.MAX_MODES}]"


def _value_type(
    flag: str, rule: Callable[[str, object], Any], allowed: str
) -> Callable[[str], Any]:
    """An argparse ``type=``: ``float(text)`` checked by ``rule`` under ``flag``."""

    def parse(text: str) -> Any:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"`{flag}` must be {allowed}; got {text!r}"
            ) from None
        try:
            return rule(flag, value)
        except ParameterError as err:
            raise argparse.ArgumentTypeError(str(err)) from None

    parse.__name__ = flag.lstrip("-").replace("-", "_")
    return parse


def stiffness(flag: str = "--stiffness") -> Callable[[str], float]:
    """Parser of a coupling stiffness [N m/rad] in [0, inf] (``inf`` = clamped)."""
    return _value_type(flag, v.stiffness, STIFFNESS_ALLOWED)


def mode_count(flag: str = "--modes") -> Callable[[str], int]:
    """Parser of a number of assumed modes per link, 1..30 (``v.MAX_MODES``)."""
    return _value_type(flag, v.mode_count, MODES_ALLOWED)


def positive(flag: str, allowed: str = "a number > 0") -> Callable[[str], float]:
    """Parser of a finite number > 0 (a duration [s], a rate [Hz], a tolerance)."""
    return _value_type(flag, v.positive, allowed)


def angles(flag: str = "--theta-ref") -> Callable[[str], tuple[float, ...]]:
    """Parser of comma- (or space-) separated finite angles [rad]."""
    one = _value_type(flag, v.finite, "comma-separated finite angles [rad]")

    def parse(text: str) -> tuple[float, ...]:
        parts = [p for p in text.replace(",", " ").split() if p]
        try:
            return tuple(one(p) for p in parts)
        except argparse.ArgumentTypeError:
            raise argparse.ArgumentTypeError(
                f"`{flag}` must be finite angles [rad], comma-separated; got {text!r}"
            ) from None

    parse.__name__ = "angles"
    return parse


def theta_ref(
    values: tuple[float, ...] | None, n_links: int, flag: str = "--theta-ref"
) -> list[float] | None:
    """``values`` if they are one angle per link (the count needs the arm file).

    Raises
    ------
    ParameterError
        If the count is not ``n_links``.
    """
    if values is None:
        return None
    if len(values) != n_links:  # each is finite: `angles` checked it
        given = ",".join(f"{x:g}" for x in values)
        raise ParameterError(
            f"`{flag}` must be {n_links} finite angles [rad], comma-separated; "
            f"got {given!r}"
        )
    return list(values)


def number(
    flag: str, rule: Callable[[str, object], float], allowed: str
) -> Callable[[str], float]:
    """Parser of one number checked by a rule of :mod:`flexarm._validate`."""
    return _value_type(flag, rule, allowed)


def number_list(
    flag: str, rule: Callable[[str, object], float], allowed: str
) -> Callable[[str], tuple[float, ...]]:
    """Parser of one or more comma- (or space-) separated numbers, each by ``rule``."""
    one = _value_type(flag, rule, allowed)

    def parse(text: str) -> tuple[float, ...]:
        parts = [p for p in text.replace(",", " ").split() if p]
        if not parts:
            raise argparse.ArgumentTypeError(
                f"`{flag}` must name at least one value; got {text!r}"
            )
        return tuple(one(p) for p in parts)

    parse.__name__ = flag.lstrip("-").replace("-", "_")
    return parse


def gains(flag: str) -> Callable[[str], tuple[float, ...]]:
    """Parser of comma- (or space-) separated numbers: gains, one per joint.

    The count and the sign need the arm: :func:`joint_gains` checks them.
    """

    def parse(text: str) -> tuple[float, ...]:
        try:
            return tuple(float(p) for p in text.replace(",", " ").split() if p)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"`{flag}` must be comma-separated gains >= 0; got {text!r}"
            ) from None

    parse.__name__ = flag.lstrip("-").replace("-", "_")
    return parse


def joint_gains(
    values: tuple[float, ...] | None, n_links: int, flag: str
) -> list[float] | None:
    """``values`` if they are ``n_links`` finite gains >= 0 (``None`` stays ``None``).

    Raises
    ------
    ParameterError
        If the count is not ``n_links`` or a gain is negative or not finite.
    """
    if values is None:
        return None
    ok = len(values) == n_links
    try:
        checked = [v.non_negative(flag, x) for x in values]
    except ParameterError:
        ok = False
    if not ok:
        given = ",".join(f"{x:g}" for x in values)
        raise ParameterError(
            f"`{flag}` must be {n_links} finite gains >= 0, one per joint; "
            f"got {given!r}"
        )
    return checked


def add_gains(parser: argparse.ArgumentParser) -> None:
    """``--kp K1,K2,..`` and ``--kd D1,D2,..``: the servo gains, one per joint."""
    parser.add_argument(
        "--kp",
        metavar="K1,K2,..",
        type=gains("--kp"),
        help="servo gains [N m/rad], one per joint, >= 0 (--shafts servo only)",
    )
    parser.add_argument(
        "--kd",
        metavar="D1,D2,..",
        type=gains("--kd"),
        help="servo rate gains [N m s/rad], one per joint, >= 0 (--shafts servo only)",
    )


def add_drive(
    parser: argparse.ArgumentParser,
    help: str,
    choices: tuple[str, ...] = ("free", "held", "servo"),
    default: str = "free",
) -> None:
    """``--shafts`` (the drive, ``help`` saying what each choice means here) and the
    servo gains of :func:`add_gains`, checked together by :func:`servo_gains`."""
    parser.add_argument("--shafts", choices=choices, default=default, help=help)
    add_gains(parser)


def servo_gains(
    args: argparse.Namespace, n_links: int
) -> tuple[list[float] | None, list[float] | None]:
    """``(kp, kd)`` of ``--kp``/``--kd``, checked against ``--shafts`` and the arm.

    Raises
    ------
    ParameterError
        A gain count other than ``n_links``, a negative gain, servo without both
        gains, or gains without servo.
    """
    kp = joint_gains(args.kp, n_links, "--kp")
    kd = joint_gains(args.kd, n_links, "--kd")
    if args.shafts == "servo":
        if kp is None or kd is None:
            raise ParameterError(
                "`--shafts servo` needs the gains `--kp` K1,K2,.. [N m/rad] and "
                "`--kd` D1,D2,.. [N m s/rad], one per joint"
            )
    elif kp is not None or kd is not None:
        raise ParameterError("`--kp` and `--kd` are for `--shafts servo` only")
    return kp, kd


def add_arm(parser: argparse.ArgumentParser, **kwargs: Any) -> None:
    """The positional arm file ``ARM.toml``."""
    kwargs.setdefault("help", "arm file (TOML)")
    parser.add_argument("arm", metavar="ARM.toml", **kwargs)


def add_stiffness(
    parser: argparse.ArgumentParser,
    help: str = (
        "coupling stiffness of every joint [N m/rad]: >= 0, 0 = hinge, "
        "inf = clamped (overrides the file)"
    ),
) -> None:
    """``--stiffness S``: every joint's coupling stiffness, overriding the file."""
    parser.add_argument("--stiffness", metavar="S", type=stiffness(), help=help)


def add_modes(parser: argparse.ArgumentParser) -> None:
    """``--modes K``: assumed modes per link, overriding the file."""
    parser.add_argument(
        "--modes",
        metavar="K",
        type=mode_count(),
        help=f"assumed modes per link, {v.MIN_MODES}..{v.MAX_MODES} (overrides the "
        "file)",
    )


def add_damping(parser: argparse.ArgumentParser) -> None:
    """``--damping none|paper|modal:ZETA``: the model's damping (text for the model)."""
    parser.add_argument(
        "--damping",
        default="paper",
        metavar="none|paper|modal:ZETA",
        help="modal damping: none, paper (D = 0.1 sqrt(K), default) or a damping "
        "ratio modal:ZETA",
    )


def add_figure(
    parser: argparse.ArgumentParser, help: str, flag: str = "--plot"
) -> None:
    """``--plot FILE.png`` (or ``flag``): draw a figure to this file."""
    parser.add_argument(flag, metavar="FILE.png", help=help)


def add_json(parser: argparse.ArgumentParser) -> None:
    """``--json``: print the result as one JSON object on stdout."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def add_kinematics(
    parser: argparse.ArgumentParser,
    help: str = "small-slope (default, MODEL.md §3) or consistent kinematics",
) -> None:
    """``--kinematics small-slope|consistent`` (default small-slope)."""
    parser.add_argument(
        "--kinematics",
        choices=("small-slope", "consistent"),
        default="small-slope",
        help=help,
    )


def add_basis(
    parser: argparse.ArgumentParser,
    help: str = "mode basis of the links: paper (default, MODEL.md §2), hub (the "
    "joint's hub inertia in the link's base condition: held shafts), pinned "
    "(hinged modes and each link's rotation against its shaft: free shafts), shaft "
    "(the spring's modes and that rotation: servo shafts) or auto (the one of the "
    "drive; docs/validation.md, Mode bases)",
) -> None:
    """``--basis paper|hub|pinned|shaft|auto`` (default paper): the link mode basis
    (:func:`flexarm.dynamics.assemble.assemble_model`)."""
    from flexarm.modal._args import MODEL_BASES

    parser.add_argument(
        "--basis", choices=(*MODEL_BASES, "auto"), default="paper", help=help
    )


def assemble(
    args: argparse.Namespace,
    arm: ArmDescription,
    *,
    time_domain: bool = False,
    interpreted_modes: bool = False,
) -> Any:
    """The ``ArmModel`` of a command: ``--damping``, ``--kinematics`` and ``--basis``
    for ``--shafts`` (:func:`model_basis`).

    ``interpreted_modes``: the link modes are computed as Python. A command assembles
    one model: its link modes take milliseconds interpreted, where loading their
    compiled kernels costs about a second in a new process (issue 11, instant
    start); the two agree to rounding (``tests/test_jit.py``). ``simulate`` and
    ``move`` take it, as ``flexarm modes`` and ``flexarm animate`` compute their link
    modes; ``flexarm linearize`` keeps the compiled ones (its matrices equal the
    library's bit for bit, ``tests/cli/test_linearize.py``).
    """
    from flexarm._jit import interpreted
    from flexarm.dynamics import assemble_model

    basis, shafts = model_basis(args.basis, args.shafts, arm, time_domain=time_domain)
    with interpreted() if interpreted_modes else contextlib.nullcontext():
        return assemble_model(
            arm,
            damping=args.damping,
            kinematics=args.kinematics,
            basis=basis,
            shafts=shafts,
        )


def model_basis(
    basis: str, shafts: str, arm: ArmDescription, *, time_domain: bool = False
) -> tuple[str, str]:
    """``(basis, shafts)`` for ``assemble_model`` from ``--basis`` and the drive.

    ``auto`` becomes the drive's basis (:func:`flexarm.modal.moment_free.auto_basis`,
    ``time_domain`` for the commands that integrate); the drive is what a drive
    basis is built for.
    """
    if basis == "auto":
        from flexarm.modal.moment_free import auto_basis

        basis = auto_basis(shafts, arm, time_domain=time_domain)
    return basis, shafts


#: The integrators ``--method`` chooses from.
METHODS = ("auto", "radau", "dop853", "modal")


def add_integration(parser: argparse.ArgumentParser) -> None:
    """``--sample-rate``, ``--rtol``, ``--atol`` and ``--method``: how a run is solved.

    All default to ``None``/``auto``: the command fills in the defaults of
    :mod:`flexarm.simulation` (``DEFAULT_SAMPLE_RATE``, ``DEFAULT_RTOL``, ...).
    """
    add_positive(
        parser,
        "--sample-rate",
        "HZ",
        "output samples per second (default 500); the integrator's steps are its own",
        allowed="a rate > 0 Hz",
    )
    add_positive(
        parser,
        "--rtol",
        "R",
        "relative tolerance (default 1e-8)",
        allowed="a number in (0, 1)",
    )
    add_positive(parser, "--atol", "A", "absolute tolerance (default 1e-10)")
    parser.add_argument(
        "--method",
        choices=METHODS,
        default="auto",
        help="integrator: radau (implicit Radau IIA, order 5, for damped stiff arms), "
        "dop853 (explicit, order 8), modal (dop853 on the exactly propagated linear "
        "modes, for undamped held arms) or auto (default: chosen from the damping of "
        "the upper spectrum)",
    )


def add_run(
    parser: argparse.ArgumentParser, out_help: str, kinematics_help: str | None = None
) -> None:
    """``--modes``, the integration flags (:func:`add_integration`), ``--kinematics``,
    ``--basis`` (:func:`add_basis`) and ``--out FILE.csv`` (the samples,
    ``out_help``), in this order: the flags of a command that simulates a run
    (``simulate``, ``move``)."""
    add_modes(parser)
    add_integration(parser)
    if kinematics_help is None:
        add_kinematics(parser)
    else:
        add_kinematics(parser, help=kinematics_help)
    add_basis(parser)
    parser.add_argument("--out", metavar="FILE.csv", help=out_help)


def add_positive(
    parser: argparse.ArgumentParser,
    flag: str,
    metavar: str,
    help: str,
    allowed: str = "a number > 0",
    **kwargs: Any,
) -> None:
    """``flag X``: a finite number > 0 (parsed by :func:`positive`)."""
    kwargs.setdefault("default", None)
    parser.add_argument(
        flag, metavar=metavar, type=positive(flag, allowed), help=help, **kwargs
    )


def check_output_dirs(*targets: tuple[str, str | Path | None]) -> None:
    """Refuse, before any work, an output file whose directory does not exist.

    Parameters
    ----------
    *targets : tuple of (str, str or Path or None)
        ``(flag, path)`` pairs; a ``None`` path (the flag not given) passes.

    Raises
    ------
    ParameterError
        ```flag` must be in an existing directory; DIR does not exist``.
    """
    for flag, target in targets:
        if target is not None and not Path(target).resolve().parent.is_dir():
            raise ParameterError(
                f"`{flag}` must be in an existing directory; "
                f"{Path(target).parent} does not exist"
            )


def load_arm(args: argparse.Namespace) -> ArmDescription:
    """The arm file ``args.arm`` with ``--stiffness`` and ``--modes`` applied.

    A namespace without those flags (or with ``None``) keeps the file's values.
    """
    from flexarm.io.arm_file import load_arm as read

    arm = read(args.arm)
    sigma = getattr(args, "stiffness", None)
    try:
        return arm.with_overrides(stiffness=sigma, modes=getattr(args, "modes", None))
    except ParameterError as err:  # a rule relating the value to the arm
        raise ParameterError(
            f"`--stiffness` {sigma:g} does not suit this arm: {err}"
        ) from err
