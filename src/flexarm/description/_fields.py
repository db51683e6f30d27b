"""The one rule of every description dataclass: each field is checked by its rule."""

from __future__ import annotations

from collections.abc import Callable
from typing import ClassVar

__all__ = ["Rule", "RuledFields"]

#: A field's rule: ``rule(name, value)`` returns the value checked (and converted)
#: or raises :class:`~flexarm.exceptions.ParameterError` naming ``name``.
Rule = Callable[[str, object], float]


class RuledFields:
    """Mixin of a frozen description dataclass: on construction each field named in
    ``RULES`` is replaced by ``RULES[name](PREFIX + name, value)``.

    The arm-file loader (:mod:`flexarm.io.arm_file`) applies the same ``RULES``, so a
    bad value is refused with the same message both ways.
    """

    #: Each validated field and its rule (the subclass's).
    RULES: ClassVar[dict[str, Rule]] = {}
    #: What precedes a field's name in an error message.
    PREFIX: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for name, rule in self.RULES.items():
            value = rule(self.PREFIX + name, getattr(self, name))
            object.__setattr__(self, name, value)
