"""What a sweep runs: its parameters, their values, its outputs; points by index.

A parameter is an arm-file key path (:mod:`flexarm.io.key_paths`, links and joints
from 1) or a run setting (:mod:`flexarm.sweep.settings`). Its values are written

    lin:A:B:N     N values evenly spaced from A to B, both included (N >= 1)
    log:A:B:N     N values geometrically spaced from A to B, both included (A, B > 0)
    list:V1,V2,.. the values given (numbers, ``inf``, or words for a text setting)
    V             one value: a fixed setting of every point, not a dimension

The grid is the Cartesian product of the swept parameters, in the order given, the
last varying fastest (as :class:`flexarm.sweep.Sweep`), or with ``zip`` their
values side by side (all of one length). A point is made from its index alone
(:meth:`SweepSpec.point`), so that a grid of any size is never built up front.

>>> from flexarm.io.preset_arms import tekweme_two_link
>>> spec = SweepSpec.build(
...     tekweme_two_link(),
...     {"joints.*.stiffness": "log:1:1e4:5", "payload.mass": "lin:0:0.5:3"},
...     ["link_frequencies"],
... )
>>> spec.shape, spec.point(4)
((5, 3), (10.0, 0.25))
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.io.arm_file import arm_to_mapping
from flexarm.io.key_paths import KeyPath, parse_key_path, set_values
from flexarm.sweep.grid import _axis_value, grid_index
from flexarm.sweep.outputs import needs, output_variables, resolve_outputs
from flexarm.sweep.settings import RunSettings, SettingPath, is_setting, parse_setting

__all__ = ["SPEC_FORMS", "Param", "SweepSpec", "parse_values"]

#: How a parameter's values are written (messages and help).
SPEC_FORMS = "lin:A:B:N, log:A:B:N (both ends included, N >= 1), list:V1,V2,.. or V"


def _number(path: str, text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParameterError(
            f"`{path}`: {what} must be a number; got {text!r} ({SPEC_FORMS})"
        ) from None


def parse_values(path: str, text: str) -> tuple[tuple[object, ...], str | None]:
    """The values of ``text`` (module docstring) and their spacing.

    Returns
    -------
    values : tuple
        Floats for ``lin``/``log``; the texts of ``list`` and of a single value (the
        parameter's own rule converts them).
    spacing : {"lin", "log", "list"} or None
        None for a single value: a fixed setting, not a dimension.

    Raises
    ------
    ParameterError
        A spec that does not parse, ``N < 1``, ``log`` with ``A <= 0`` or ``B <= 0``,
        non-finite ends, an empty list.
    """
    raw = text.strip()
    head, sep, rest = raw.partition(":")
    head = head.strip().lower()
    if sep and head in ("lin", "log"):
        parts = rest.split(":")
        if len(parts) != 3:
            raise ParameterError(
                f"`{path}`: {raw!r} does not parse; {head}:A:B:N takes two ends and a "
                "count"
            )
        a = _number(path, parts[0], "A")
        b = _number(path, parts[1], "B")
        try:
            n = int(parts[2])
        except ValueError:
            n = 0
        if n < 1 or str(n) != parts[2].strip().lstrip("+"):
            raise ParameterError(
                f"`{path}`: the count N of {raw!r} must be an integer >= 1"
            )
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ParameterError(f"`{path}`: the ends of {raw!r} must be finite")
        if head == "log":
            if a <= 0.0 or b <= 0.0:
                raise ParameterError(
                    f"`{path}`: log:A:B:N needs A > 0 and B > 0; got {raw!r}"
                )
            vals = np.geomspace(a, b, n) if n > 1 else np.array([a])
        else:
            vals = np.linspace(a, b, n)
        return tuple(float(x) for x in vals), head
    if sep and head == "list":
        items = [p.strip() for p in rest.split(",")]
        if not rest.strip() or any(not p for p in items):
            raise ParameterError(
                f"`{path}`: {raw!r} must list one or more values, comma-separated"
            )
        return tuple(items), "list"
    if not raw:
        raise ParameterError(f"`{path}` needs values: {SPEC_FORMS}")
    if sep and head.isalpha() and head not in ("modal",):
        raise ParameterError(
            f"`{path}`: {raw!r} does not parse; values are {SPEC_FORMS}"
        )
    return (raw,), None


@dataclass(frozen=True, slots=True)
class Param:
    """One parameter of a sweep.

    Attributes
    ----------
    path : str
        Its name: an arm-file key path or a run setting.
    key : KeyPath or SettingPath
        The parsed name.
    values : tuple
        Its checked values (floats; words for a text setting); one if fixed.
    spacing : {"lin", "log", "list"} or None
        How the values were given; None: a fixed setting.
    """

    path: str
    key: KeyPath | SettingPath
    values: tuple[object, ...]
    spacing: str | None

    @property
    def unit(self) -> str:
        """The SI unit of the values."""
        return self.key.unit

    @property
    def text(self) -> bool:
        """Whether the values are words (a text run setting)."""
        return isinstance(self.key, SettingPath) and self.key.text

    @property
    def fixed(self) -> bool:
        """Whether it is one value for every point (no dimension)."""
        return self.spacing is None

    def targets(self) -> set[tuple[str, int]]:
        """What it sets, to find two parameters setting the same thing."""
        if isinstance(self.key, KeyPath):
            name = f"{self.key.table}:{'.'.join(self.key.key)}"
        else:
            name = self.key.name
            if name == "damping.modal":
                name = "damping"
        return {(name, i) for i in (self.key.indices or (0,))}


def _param(arm: ArmDescription, path: str, values: object) -> Param:
    """Parse and check one parameter given as a spec text, a sequence or a value."""
    if not isinstance(path, str):
        raise ParameterError(f"a parameter name must be a string; got {path!r}")
    key: KeyPath | SettingPath = (
        parse_setting(path, arm.n_links)
        if is_setting(path)
        else parse_key_path(path, arm)
    )
    if isinstance(values, str):
        raw, spacing = parse_values(path, values)
    elif isinstance(values, Iterable) and not isinstance(values, bytes | Mapping):
        raw, spacing = tuple(values), "list"
        if not raw:
            raise ParameterError(f"`{path}` must have at least one value")
    else:
        raw, spacing = (values,), None
    checked: tuple[object, ...]
    if isinstance(key, KeyPath):
        checked = tuple(_axis_value(arm, key, x) for x in raw)
    else:
        defaults = RunSettings.for_arm(arm)
        checked = tuple(defaults.check(key, x) for x in raw)
    return Param(path, key, checked, spacing)


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A sweep: base arm, parameters, outputs (module docstring).

    Build it with :meth:`build`. Attributes: ``arm`` (the base arm), ``params``
    (every :class:`Param`, in the order given), ``zip``, ``outputs`` (the output
    names, :data:`flexarm.sweep.outputs.OUTPUTS`).
    """

    arm: ArmDescription
    params: tuple[Param, ...]
    zip: bool
    outputs: tuple[str, ...]

    @classmethod
    def build(
        cls,
        arm: ArmDescription,
        params: Mapping[str, object],
        outputs: Sequence[str] | str,
        *,
        zip: bool = False,
    ) -> SweepSpec:
        """Check everything once and make the spec.

        Parameters
        ----------
        arm : ArmDescription
            The base arm.
        params : mapping
            Parameter name -> a spec text (module docstring), a sequence of values
            (an axis) or one value (fixed). At least one swept parameter.
        outputs : sequence of str or str
            Output names (comma-separated in a string).
        zip : bool
            Zip the swept parameters (equal lengths) instead of the product.

        Raises
        ------
        ParameterError
            Unknown names, bad values, no swept parameter, two parameters setting
            the same thing, zipped lengths that differ.
        """
        if not isinstance(arm, ArmDescription):
            raise ParameterError("`arm` must be an ArmDescription")
        if not isinstance(params, Mapping):
            raise ParameterError("`params` must map parameter names to values")
        checked = tuple(_param(arm, p, vals) for p, vals in params.items())
        seen: dict[tuple[str, int], str] = {}
        for p in checked:
            for t in p.targets():
                if t in seen:
                    raise ParameterError(
                        f"`{p.path}` and `{seen[t]}` set the same value; give one"
                    )
                seen[t] = p.path
        swept = [p for p in checked if not p.fixed]
        if not swept:
            raise ParameterError(
                f"a sweep needs at least one swept parameter ({SPEC_FORMS})"
            )
        if zip:
            lengths = {p.path: len(p.values) for p in swept}
            if len(set(lengths.values())) > 1:
                given = ", ".join(f"{k}: {n}" for k, n in lengths.items())
                raise ParameterError(
                    f"--zip needs every swept parameter with the same number of "
                    f"values; got {given}"
                )
        spec = cls(arm, checked, bool(zip), resolve_outputs(outputs))
        spec.fixed_arm  # noqa: B018 (the fixed arm values together, checked now)
        spec.settings(0)  # the settings the outputs need (gains, move) are given
        return spec

    # ----------------------------------------------------------------- grid
    @property
    def swept(self) -> tuple[Param, ...]:
        """The swept parameters, in grid order."""
        return tuple(p for p in self.params if not p.fixed)

    @property
    def fixed(self) -> tuple[Param, ...]:
        """The fixed parameters."""
        return tuple(p for p in self.params if p.fixed)

    @property
    def dims(self) -> tuple[str, ...]:
        """The grid's dimensions: the swept paths, or ``("point",)`` zipped."""
        return ("point",) if self.zip else tuple(p.path for p in self.swept)

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid's shape (one entry per dimension)."""
        if self.zip:
            return (len(self.swept[0].values),)
        return tuple(len(p.values) for p in self.swept)

    def __len__(self) -> int:
        return math.prod(self.shape)

    def point(self, index: int) -> tuple[object, ...]:
        """The values of the swept parameters at point ``index`` (0-based, C order)."""
        if not 0 <= index < len(self):
            raise ParameterError(f"point index {index} not in [0, {len(self)})")
        if self.zip:
            return tuple(p.values[index] for p in self.swept)
        at = grid_index(self.shape, index)
        return tuple(p.values[k] for p, k in zip(self.swept, at, strict=True))

    # ------------------------------------------------------------ per point
    @cached_property
    def fixed_arm(self) -> ArmDescription:
        """The base arm with the fixed arm-file values set."""
        values = {p.key: p.values[0] for p in self.fixed if isinstance(p.key, KeyPath)}
        return set_values(self.arm, values) if values else self.arm  # type: ignore[arg-type]

    def arm_at(self, index: int) -> ArmDescription:
        """The arm of point ``index``."""
        values = {
            p.key: x
            for p, x in zip(self.swept, self.point(index), strict=True)
            if isinstance(p.key, KeyPath)
        }
        return set_values(self.fixed_arm, values) if values else self.fixed_arm  # type: ignore[arg-type]

    def settings(self, index: int) -> RunSettings:
        """The run settings of point ``index``, checked for the outputs."""
        s = RunSettings.for_arm(self.arm)
        for p in self.fixed:
            if isinstance(p.key, SettingPath):
                s = s.apply(p.key, p.values[0])
        for p, x in zip(self.swept, self.point(index), strict=True):
            if isinstance(p.key, SettingPath):
                s = s.apply(p.key, x)
        if needs(self.outputs, "servo") or (
            needs(self.outputs, "simulation") and s.shafts == "servo"
        ):
            s.gains()
        if needs(self.outputs, "move"):
            s.move_goal()
        return s

    # ----------------------------------------------------------------- sizes
    @cached_property
    def sizes(self) -> dict[str, int]:
        """Upper bounds of the output dimensions: ``link``, ``link_mode``,
        ``arm_mode`` (every coordinate of the largest arm), ``joint``."""
        n = self.arm.n_links
        most = list(self.fixed_arm.modes_per_link)
        for p in self.swept:
            if isinstance(p.key, KeyPath) and p.key.integer:
                for i in p.key.indices:
                    most[i] = max(most[i], *(int(x) for x in p.values))  # type: ignore[call-overload]
        return {
            "link": n,
            "link_mode": max(most),
            "arm_mode": n + sum(most),
            "joint": n,
        }

    @property
    def variables(self) -> dict[str, tuple[tuple[str, ...], str, str]]:
        """Output variable -> (its own dimensions, unit, description)."""
        return output_variables(self.outputs)

    def fingerprint(self) -> str:
        """A hash of everything that decides the results (the resume check)."""
        doc = {
            "arm": arm_to_mapping(self.arm),
            "params": [
                [p.path, [repr(x) for x in p.values], p.spacing] for p in self.params
            ],
            "zip": self.zip,
            "outputs": list(self.outputs),
        }
        text = json.dumps(doc, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()
