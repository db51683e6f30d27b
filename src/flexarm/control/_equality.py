"""Value equality of the frozen control objects (shapers, moves)."""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["FieldsEqual"]


class FieldsEqual:
    """Mixin of a ``@dataclass(eq=False)``: equal when every field is, arrays by
    value (:func:`numpy.array_equal`); unhashable, as a mutable-looking value.

    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True, eq=False)
    ... class P(FieldsEqual):
    ...     x: np.ndarray
    ...     name: str
    >>> P(np.array([1.0, 2.0]), "a") == P(np.array([1.0, 2.0]), "a")
    True
    >>> P(np.array([1.0, 2.0]), "a") == P(np.array([1.0, 3.0]), "a")
    False
    """

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, type(self)):
            return NotImplemented
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]
