"""Arguments shared by the modal functions: the mode count, its deprecated places, and
the parameter lists and parameter documentation that several functions share.

Every modal function takes the physical inputs first and the mode count as the
keyword ``n_modes`` after them. :func:`legacy_order` keeps the older argument orders
working (``solve_frequency_equation(n_modes, s, ...)``, ``link_modes(link, stiffness,
tip, n_modes)``, ...) with a :class:`DeprecationWarning`. :func:`forwards` gives a
function that hands its arguments on the signature of the function it hands them to
(one home for a parameter list); :func:`shared_doc` fills the Parameters entries of
:data:`DOC` into a docstring (one home for their text).
"""

from __future__ import annotations

import functools
import inspect
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from flexarm._validate import mode_count
from flexarm.exceptions import ParameterError

__all__ = [
    "DOC",
    "DRIVES",
    "MODEL_BASES",
    "check_n_modes",
    "forwards",
    "legacy_order",
    "shared_doc",
]

_F = TypeVar("_F", bound=Callable[..., Any])

#: The drives (MODEL.md §5, §7); :mod:`flexarm.modal.moment_free` builds a basis
#: for each (here, so that a command's parser names them without importing it).
DRIVES = ("free", "held", "servo")

#: The mode bases of :func:`flexarm.dynamics.assemble.assemble_model`: MODEL.md §2's
#: (the default), the hub basis (docs/modal.md §8) and the two drive bases of
#: :mod:`flexarm.modal.moment_free`.
MODEL_BASES = ("paper", "hub", "pinned", "shaft")


def check_n_modes(value: object, name: str = "n_modes") -> int:
    """The mode count of a modal function, by :func:`flexarm._validate.mode_count`.

    An ``int`` or a NumPy integer; a float is refused even when integral (the modal
    functions have always required an integer).
    """
    if isinstance(value, np.integer):
        value = int(value)
    if isinstance(value, float):
        raise ParameterError(f"`{name}` must be an int, not a float; got {value!r}")
    return mode_count(name, value)


def _is_int(value: object) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


def legacy_order(*old: str) -> Callable[[_F], _F]:
    """Accept the positional order ``old`` of a function's former signature.

    A call is read in the old order (with a DeprecationWarning, ``stacklevel=2``)
    when it passes more positional arguments than the new signature takes, or — if
    the old order began with ``n_modes`` — when ``n_modes`` is not given as a keyword
    and the first argument is an integer (or, where ``n_modes`` has no default, when
    two or more arguments are passed by position).
    """

    def decorate(func: _F) -> _F:
        sig = inspect.signature(func).parameters
        # the new signatures: positional-or-keyword inputs, then keyword-only ones
        star = [p.kind is p.KEYWORD_ONLY for p in sig.values()].index(True)
        names = [p.name for p in sig.values()]
        new = f"{func.__name__}({', '.join([*names[:star], '*', *names[star:]])})"
        required = "n_modes" in sig and sig["n_modes"].default is sig["n_modes"].empty
        modes_first = old[0] == "n_modes"

        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            legacy = len(args) > star or (
                modes_first
                and bool(args)
                and "n_modes" not in kwargs
                and (_is_int(args[0]) or (required and len(args) > 1))
            )
            if not legacy:
                return func(*args, **kwargs)
            if len(args) > len(old):
                raise TypeError(
                    f"{func.__name__}() takes at most {len(old)} positional arguments "
                    f"in its deprecated order; got {len(args)}"
                )
            for name, value in zip(old, args, strict=False):
                if name in kwargs:
                    raise TypeError(
                        f"{func.__name__}() got multiple values for argument {name!r}"
                    )
                kwargs[name] = value
            warnings.warn(
                f"{func.__name__}({', '.join(old[: len(args)])}) by position is "
                f"deprecated; call {new} (n_modes and what follows it by keyword)",
                DeprecationWarning,
                stacklevel=2,
            )
            return func(**kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate


def forwards(target: Callable[..., Any]) -> Callable[[_F], _F]:
    """Give the decorated function the parameters of ``target`` that it hands on.

    The decorated function is written ``f(lead, ..., *args, own=..., **kwargs)``: it
    passes ``*args, **kwargs`` to ``target`` (which checks and binds them). Its
    ``__signature__`` — what ``help()``, :func:`inspect.signature` and the API
    reference show — lists its leading parameters, then ``target``'s, then its own
    keyword-only ones, so that the shared parameter list is written once, in
    ``target``. The function itself is returned, not a wrapper.
    """
    shared = list(inspect.signature(target).parameters.values())

    def decorate(func: _F) -> _F:
        own = inspect.signature(func)
        kinds = [p.kind for p in own.parameters.values()]
        if kinds.count(inspect.Parameter.VAR_POSITIONAL) != 1:
            raise TypeError(f"{func.__name__} must take *args to forward")
        lead = [p for p in own.parameters.values() if p.kind < p.VAR_POSITIONAL]
        extra = [p for p in own.parameters.values() if p.kind is p.KEYWORD_ONLY]
        func.__signature__ = own.replace(  # type: ignore[attr-defined]
            parameters=[*lead, *shared, *extra]
        )
        return func

    return decorate


#: Parameter entries that several modal docstrings share, by name; :func:`shared_doc`
#: puts entry ``name`` where a docstring line reads ``%(name)s``.
DOC = {
    "groups": """\
s, mu, j, c : float
    Dimensionless groups ``sigma l / EI``, ``M_L / (rho l)``, ``J_L / (rho l^3)``,
    ``MD / (rho l^2)`` [-] (:func:`~flexarm.modal.basis.validate_dimensionless`).""",
    "jh": """\
jh : float, default 0
    Base inertia ``J_h / (rho l^3)`` [-] of the hub basis (base condition
    ``phi''(0) = (s - Omega^4 jh) phi'(0)``); 0 is MODEL.md §2.""",
}


def shared_doc(func: _F) -> _F:
    """Fill the :data:`DOC` entries into ``func``'s docstring, indented as the line
    ``%(name)s`` that each replaces; returns ``func``."""
    lines = []
    for line in (func.__doc__ or "").split("\n"):
        key = line.strip()
        if key.startswith("%(") and key.endswith(")s"):
            pad = line[: len(line) - len(line.lstrip())]
            lines += [pad + part for part in DOC[key[2:-2]].split("\n")]
        else:
            lines.append(line)
    func.__doc__ = "\n".join(lines)
    return func
