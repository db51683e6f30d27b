"""The ``flexarm`` command line: a thin argparse layer over the public API.

Subcommands live in ``flexarm.cli._<name>`` modules (``_modes``, ``_simulate``,
``_reproduce``, ``_validate``, ``_shaper``, ``_linearize``, ``_move``); each that
exists is registered, and each provides ``add_args(parser)`` and ``run(args) -> int``.
A command line that names its subcommand imports only that module (start-up time,
issue 11 goal 5); ``flexarm --help`` and a usage error at the top level import all.

Exit status: 0 success; 2 bad input (`ParameterError`, `ConfigError`, a missing or
unreadable file, malformed TOML, a usage error, an optional extra not installed)
with one line ``flexarm: error: ...`` on stderr; 1 a run that failed (`SimulationError`,
`ModalAnalysisError`), or an internal error (an exception that escaped a subcommand:
one line ``flexarm: internal error: ...``). ``--debug`` shows the traceback too.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from flexarm import _jit
from flexarm.exceptions import (
    FlexarmError,
    FlexarmWarning,
    MissingExtraError,
    ParameterError,
)

_default_showwarning = warnings.showwarning


class _CompileNotice:
    """The one line a command draws on a terminal when numba must compile its
    kernels (a first run after an installation or an update, 30-60 s on 2 cores,
    silent otherwise; redirected output stays clean, as with the progress bar).
    Armed by :func:`main` for the run of one command, drawn once."""

    def __init__(self) -> None:
        self.armed = False

    def __call__(self, name: str) -> None:
        stream = sys.stderr
        isatty = getattr(stream, "isatty", None)
        if not self.armed or isatty is None or not isatty():
            return
        self.armed = False
        print(
            "flexarm: compiling the kernels for this machine, once (30-60 s); later "
            "runs load them from the cache",
            file=stream,
            flush=True,
        )


_COMPILE_NOTICE = _CompileNotice()
_jit.on_compile(_COMPILE_NOTICE)  # numba is not imported here: installed with it

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

#: Subcommand names, in the order ``flexarm --help`` lists them.
SUBCOMMANDS = (
    "modes",
    "simulate",
    "reproduce",
    "validate",
    "shaper",
    "linearize",
    "move",
    "maps",
    "animate",
    "identify",
    "sweep",
)


def _version() -> str:
    from flexarm._version import __version__

    return __version__


class _Unavailable:
    """Stands in for a subcommand module that exists but cannot be imported."""

    def __init__(self, name: str, err: ImportError) -> None:
        self.__doc__ = f"(unavailable: {_one_line(err)})"
        self._message = f"`{name}` is unavailable: {_one_line(err)}"

    def add_args(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)

    def run(self, args: argparse.Namespace) -> int:
        print(f"flexarm: error: {self._message}", file=sys.stderr)
        return 1


def _subcommand_modules(names: Sequence[str] = SUBCOMMANDS) -> dict[str, object]:
    out: dict[str, object] = {}
    for name in names:
        modname = f"flexarm.cli._{name}"
        try:
            module: object = importlib.import_module(modname)
        except ModuleNotFoundError as err:
            if err.name == modname:  # not written (yet): not registered
                continue
            module = _Unavailable(name, err)
        except ImportError as err:
            module = _Unavailable(name, err)
        out[name] = module
    return out


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line, like every other error."""

    def error(self, message: str) -> NoReturn:
        # a value refused by a flag's type (cli/_args.py) already names the flag
        # and its range: "argument --stiffness: `--stiffness` must be ..."
        head, sep, rest = message.partition(": ")
        if head.startswith("argument ") and sep and rest.startswith("`"):
            self.exit(2, f"flexarm: error: {rest}\n")
        self.exit(2, f"flexarm: error: {message} (see `{self.prog} --help`)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``flexarm`` argument parser.

    Parameters
    ----------
    command : str, optional
        Register only this subcommand (one of :data:`SUBCOMMANDS`), importing only
        its module; default every available subcommand.
    """
    parser = _Parser(
        prog="flexarm",
        description="Planar multilink flexible robot arms with elastic joint-link "
        "couplings: link modes, dynamics, simulation.",
    )
    parser.add_argument("--version", action="version", version=f"flexarm {_version()}")
    parser.add_argument(
        "--debug", action="store_true", help="show the full traceback on errors"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    names = SUBCOMMANDS if command is None else (command,)
    for name, module in _subcommand_modules(names).items():
        doc = (module.__doc__ or "").strip().splitlines()
        help_text = doc[0] if doc else None
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument(
            "--debug",
            action="store_true",
            default=argparse.SUPPRESS,
            help="show the full traceback on errors",
        )
        module.add_args(p)  # type: ignore[attr-defined]
        p.set_defaults(_run=module.run)  # type: ignore[attr-defined]
    return parser


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    """flexarm's own warnings as one line ``flexarm: warning: ...`` on stderr."""
    if issubclass(category, FlexarmWarning):
        text = _one_line(Exception(str(message)))
        print(f"flexarm: warning: {text}", file=sys.stderr)
    else:
        _default_showwarning(message, category, filename, lineno, file, line)


def _print_traceback(err: BaseException) -> None:
    """The traceback of ``err`` on stderr (``--debug``; imported only then)."""
    import traceback

    traceback.print_exception(err, file=sys.stderr)


def _one_line(err: BaseException) -> str:
    text = str(err) or type(err).__name__
    return " ".join(text.split())


def _command(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names before any help or version flag, else None."""
    for arg in argv:
        if not arg.startswith("-"):
            return arg if arg in SUBCOMMANDS else None
        if arg != "--debug":  # -h, --help, --version, or a usage error
            return None
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``flexarm`` with ``argv`` (default ``sys.argv[1:]``); return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Command-line arguments without the program name.

    Returns
    -------
    int
        0 success, 1 failed run, 2 bad input or usage error.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command(argv)
    if command is not None and not _subcommand_modules((command,)):
        command = None  # a module not written: the full parser says so
    parser = build_parser(command)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        code = exc.code
        return code if isinstance(code, int) else (0 if code is None else 2)
    if getattr(args, "_run", None) is None:
        parser.print_usage(sys.stderr)
        print("flexarm: error: a command is required", file=sys.stderr)
        return 2
    debug = bool(getattr(args, "debug", False))
    err_: Exception
    try:
        with warnings.catch_warnings():
            # flexarm's warnings are notices to the user here: shown, one line each
            warnings.simplefilter("default", FlexarmWarning)
            warnings.showwarning = _show_warning
            _COMPILE_NOTICE.armed = True
            try:
                return int(args._run(args))
            finally:
                _COMPILE_NOTICE.armed = False
    except (ParameterError, OSError, MissingExtraError) as err:
        # incl. ConfigError, FileNotFoundError; an extra to install
        status, err_ = 2, err
    except FlexarmError as err:  # SimulationError, ModalAnalysisError, ModelError
        status, err_ = 1, err
    except Exception as err:  # a bug: one line, the traceback only with --debug
        if debug:
            _print_traceback(err)
        print(
            f"flexarm: internal error: {type(err).__name__}: {_one_line(err)} "
            "(run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 1
    if debug:
        _print_traceback(err_)
    if isinstance(err_, FileNotFoundError):
        name = err_.filename or _one_line(err_)
        where = Path(str(name)).parent
        message = (
            f"file not found: {name}"
            if where.is_dir()
            else f"file not found: {name} (no directory {where})"
        )
    elif isinstance(err_, OSError) and err_.filename:
        reason = err_.strerror or _one_line(err_)
        message = f"cannot read or write {err_.filename}: {reason}"
    else:
        message = _one_line(err_)
    print(f"flexarm: error: {message}", file=sys.stderr)
    return status
