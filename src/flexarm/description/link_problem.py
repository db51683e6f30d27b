"""One link's modal problem as its inputs: a link, a coupling stiffness, a tip body.

Every function of a single link's modes — the assumed-mode solver
(:func:`flexarm.modal.analysis.link_modes`), the paper's closed form
(:mod:`flexarm.modal.closed_form`) and the finite-element reference
(:mod:`flexarm.fe.beam`) — takes the same inputs in the same order,
``(link, stiffness, tip=None)`` (MODEL.md §2). :func:`link_problem` checks them
once; :func:`loose_link_form` keeps the former loose-float calls
(``length=..., linear_density=..., tip_mass=...``) working, deprecated.
"""

from __future__ import annotations

import functools
import inspect
import numbers
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

from flexarm._validate import stiffness as stiffness_value
from flexarm.description.link import FlexibleLink
from flexarm.description.tip_load import TipLoad, check_tip_load
from flexarm.exceptions import ParameterError

__all__ = [
    "LOOSE_FIELDS",
    "as_tip_load",
    "check_link",
    "link_problem",
    "loose_link_form",
]

_F = TypeVar("_F", bound=Callable[..., Any])

#: The former loose inputs, in their former positional order.
LOOSE_FIELDS = (
    "length",
    "linear_density",
    "flexural_rigidity",
    "stiffness",
    "tip_mass",
    "tip_inertia",
    "tip_coupling",
)


def check_link(link: object) -> FlexibleLink:
    """``link`` if it is a FlexibleLink (which checked its fields when built).

    Raises
    ------
    ParameterError
        Otherwise; the message names ``link``.
    """
    if not isinstance(link, FlexibleLink):
        kind = type(link).__name__
        raise ParameterError(f"`link` must be a FlexibleLink; got {kind}")
    return link


def as_tip_load(tip: object) -> TipLoad:
    """``tip`` if it is a TipLoad; ``None`` is no tip body, ``TipLoad()``."""
    return TipLoad() if tip is None else check_tip_load(tip)


def link_problem(
    link: object, stiffness: object, tip: object = None
) -> tuple[FlexibleLink, float, TipLoad]:
    """``(link, sigma, tip)`` checked: a FlexibleLink, sigma in [0, inf] [N m/rad],
    a TipLoad (``None``: no tip body).

    Raises
    ------
    ParameterError
        A ``link`` that is not a FlexibleLink, a stiffness out of range, a ``tip``
        that is not a TipLoad; the message names the argument.
    """
    return check_link(link), stiffness_value("stiffness", stiffness), as_tip_load(tip)


def _from_loose(values: dict[str, Any]) -> tuple[FlexibleLink, TipLoad]:
    missing = [k for k in ("length", "linear_density") if k not in values]
    if missing:
        raise TypeError(f"missing argument(s) {', '.join(missing)}")
    link = FlexibleLink(
        length=values["length"],
        linear_density=values["linear_density"],
        flexural_rigidity=values.get("flexural_rigidity", 1.0),
    )
    tip = TipLoad(
        mass=values.get("tip_mass", 0.0),
        inertia=values.get("tip_inertia", 0.0),
        coupling=values.get("tip_coupling", 0.0),
    )
    return link, tip


def loose_link_form(func: _F) -> _F:
    """Accept ``func``'s former loose-float form beside ``(link, stiffness, tip)``.

    ``func``'s signature holds a ``link`` parameter, followed by ``stiffness``
    (where the problem has one) and ``tip``. A call is in the former form when it
    passes any of :data:`LOOSE_FIELDS` but ``stiffness`` by keyword, or a number
    in ``link``'s position; its floats become a FlexibleLink
    (``flexural_rigidity`` 1 where the former function did not take it: it is not
    used there) and a TipLoad, with a DeprecationWarning.
    """
    names = list(inspect.signature(func).parameters)
    at = names.index("link")
    has_stiffness = "stiffness" in names
    loose = [k for k in LOOSE_FIELDS if has_stiffness or k != "stiffness"]
    new = ", ".join(names[: at + (3 if has_stiffness else 2)])

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        by_key = [k for k in loose if k in kwargs and k != "stiffness"]
        by_position = len(args) > at and isinstance(args[at], numbers.Real)
        if not by_key and not by_position:
            return func(*args, **kwargs)
        values = dict(zip(loose, args[at:], strict=False))
        for k in loose:
            if k in kwargs:
                if k in values:
                    raise TypeError(f"{func.__name__}() got multiple values for {k!r}")
                values[k] = kwargs.pop(k)
        if len(args) - at > len(loose):
            raise TypeError(
                f"{func.__name__}() takes at most {at + len(loose)} positional "
                f"arguments in its deprecated form; got {len(args)}"
            )
        if has_stiffness and "stiffness" not in values:
            raise TypeError(f"{func.__name__}() missing argument 'stiffness'")
        warnings.warn(
            f"{func.__name__}() with {', '.join(k for k in loose if k in values)} as "
            f"floats is deprecated; call {func.__name__}({new}) with a FlexibleLink "
            "and a TipLoad",
            DeprecationWarning,
            stacklevel=2,
        )
        link, tip = _from_loose(values)
        head = (*args[:at], link, *((values["stiffness"],) if has_stiffness else ()))
        return func(*head, tip, **kwargs)

    return wrapper  # type: ignore[return-value]
