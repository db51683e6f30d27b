"""Arm-file key paths: name one parameter of an arm, read it, and set it.

A key path is the dotted name of an arm-file key (:mod:`flexarm.io.arm_file`), with
links and joints **numbered from 1** as the paper numbers them (``joints.1`` is joint
1, which drives link 1), and ``*`` for every link or joint at once::

    gravity                         m/s^2
    links.N.length                  m       (the section stays: rho and EI kept)
    links.N.mass                    kg      (the length stays)
    links.N.linear_density          kg/m
    links.N.flexural_rigidity       N m^2
    links.N.modes                   assumed modes kept, an integer 1..30
    links.N.tip_load.mass|inertia|coupling
                                    kg, kg m^2, kg m (of an override the arm has)
    joints.N.stiffness              N m/rad in [0, inf]
    joints.N.hub_mass               kg
    joints.N.hub_inertia            kg m^2
    joints.N.rotor_inertia          kg m^2
    payload.mass                    kg
    payload.inertia                 kg m^2

(The arm file's own error messages name TOML array entries, 0-based: ``links[0]`` is
link 1.) Setting a value goes through the arm file's reader, so every rule of a
valid arm (``flexarm._validate``) holds for the result, and a refused value is
reported by its key path.

>>> from flexarm.io.preset_arms import tekweme_two_link
>>> arm = set_values(tekweme_two_link(), {"joints.2.stiffness": 300.0})
>>> [j.stiffness for j in arm.joints], get_value(arm, "joints.*.stiffness")
([150.0, 300.0], (150.0, 300.0))
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from flexarm.description import ArmDescription
from flexarm.exceptions import ConfigError, ParameterError
from flexarm.io.arm_file import arm_from_mapping, arm_to_mapping

__all__ = ["KEY_PATHS", "KeyPath", "get_value", "parse_key_path", "set_values"]

_LINK_KEYS = ("length", "mass", "linear_density", "flexural_rigidity", "modes")
_TIP_KEYS = ("mass", "inertia", "coupling")
_JOINT_KEYS = ("stiffness", "hub_mass", "hub_inertia", "rotor_inertia")
_PAYLOAD_KEYS = ("mass", "inertia")

#: Every key path form (``N`` a link or joint number from 1, or ``*``).
KEY_PATHS: tuple[str, ...] = (
    "gravity",
    *(f"links.N.{k}" for k in _LINK_KEYS),
    *(f"links.N.tip_load.{k}" for k in _TIP_KEYS),
    *(f"joints.N.{k}" for k in _JOINT_KEYS),
    *(f"payload.{k}" for k in _PAYLOAD_KEYS),
)

#: The unit of each key (the last part of a path; a tip load's by its own key).
UNITS: dict[str, str] = {
    "gravity": "m/s^2",
    "length": "m",
    "mass": "kg",
    "linear_density": "kg/m",
    "flexural_rigidity": "N m^2",
    "modes": "1",
    "inertia": "kg m^2",
    "coupling": "kg m",
    "stiffness": "N m/rad",
    "hub_mass": "kg",
    "hub_inertia": "kg m^2",
    "rotor_inertia": "kg m^2",
}


@dataclass(frozen=True, slots=True)
class KeyPath:
    """A parsed key path.

    Attributes
    ----------
    path : str
        The path as written, e.g. ``"joints.*.stiffness"``.
    table : str
        ``""`` (top level), ``"links"``, ``"joints"`` or ``"payload"``.
    indices : tuple of int
        The 0-based entries of ``table`` it sets (every one for ``*``); ``()`` for
        the top level and the payload.
    key : tuple of str
        The key inside each entry, e.g. ``("stiffness",)`` or ``("tip_load", "mass")``.
    """

    path: str
    table: str
    indices: tuple[int, ...]
    key: tuple[str, ...]

    @property
    def unit(self) -> str:
        """The SI unit of the value."""
        return UNITS["gravity" if self.table == "" else self.key[-1]]

    @property
    def every(self) -> bool:
        """Whether the path names every link or joint (``*``)."""
        return self.table in ("links", "joints") and self.path.split(".")[1] == "*"

    @property
    def integer(self) -> bool:
        """Whether the value is an integer (the mode count)."""
        return self.key == ("modes",)


def _unknown(path: object, arm: ArmDescription, why: str) -> ParameterError:
    return ParameterError(
        f"unknown key path {path!r} for this {arm.n_links}-link arm ({why}); key "
        f"paths: {', '.join(KEY_PATHS)} with N = 1..{arm.n_links} or *"
    )


def parse_key_path(path: object, arm: ArmDescription) -> KeyPath:
    """Parse ``path`` against ``arm`` (module docstring for the forms).

    Raises
    ------
    ParameterError
        A path that names no key of this arm (the message lists the forms).
    """
    if not isinstance(path, str) or not path.strip():
        raise _unknown(path, arm, "a key path is a non-empty string")
    parts = path.strip().split(".")
    head = parts[0]
    if parts == ["gravity"]:
        return KeyPath(path, "", (), ("gravity",))
    if head == "payload":
        if len(parts) == 2 and parts[1] in _PAYLOAD_KEYS:
            return KeyPath(path, "payload", (), (parts[1],))
        raise _unknown(path, arm, f"payload keys: {', '.join(_PAYLOAD_KEYS)}")
    if head not in ("links", "joints") or len(parts) < 3:
        raise _unknown(path, arm, "it starts with gravity, links, joints or payload")
    number, key = parts[1], tuple(parts[2:])
    if number == "*":
        indices = tuple(range(arm.n_links))
    elif number.isdigit() and 1 <= int(number) <= arm.n_links:
        indices = (int(number) - 1,)
    else:
        raise _unknown(
            path, arm, f"{head} are numbered from 1 to {arm.n_links}, or * for all"
        )
    allowed = (
        [(k,) for k in _LINK_KEYS] + [("tip_load", k) for k in _TIP_KEYS]
        if head == "links"
        else [(k,) for k in _JOINT_KEYS]
    )
    if key not in allowed:
        names = ", ".join(".".join(k) for k in allowed)
        raise _unknown(path, arm, f"{head} keys: {names}")
    return KeyPath(path, head, indices, key)


def _entries(data: dict[str, Any], kp: KeyPath) -> list[dict[str, Any]]:
    """The mapping entries ``kp`` addresses (top level and payload: one)."""
    if kp.table == "":
        return [data]
    if kp.table == "payload":
        return [data["payload"]]
    return [data[kp.table][i] for i in kp.indices]


def get_value(arm: ArmDescription, path: str | KeyPath) -> float | tuple[float, ...]:
    """The value at ``path`` [its unit]; a tuple, one per entry, for ``*``.

    A tip load that the arm does not override reads as NaN (it is computed from the
    distal bodies, MODEL.md §2).
    """
    kp = path if isinstance(path, KeyPath) else parse_key_path(path, arm)
    data = arm_to_mapping(arm)
    values: list[float] = []
    for entry, index in zip(_entries(data, kp), kp.indices or (0,), strict=False):
        if kp.key == ("mass",) and kp.table == "links":
            values.append(arm.links[index].mass)
        elif kp.key[0] == "tip_load":
            tip = entry.get("tip_load")
            values.append(math.nan if tip is None else float(tip[kp.key[1]]))
        else:
            values.append(float(entry[kp.key[0]]))
    return tuple(values) if kp.every else values[0]


def _integer(kp: KeyPath, value: float) -> int:
    if not float(value).is_integer():
        raise ParameterError(f"`{kp.path}` must be an integer; got {value!r}")
    return int(value)


def set_values(
    arm: ArmDescription, values: Mapping[str, object] | Mapping[KeyPath, object]
) -> ArmDescription:
    """A copy of ``arm`` with each key path set to its value (SI units).

    ``links.N.length`` keeps the link's section (its linear density and EI);
    ``links.N.mass`` keeps its length; a tip-load key changes an override the arm
    has (a computed tip load has no key to set). Stiffness
    accepts ``inf`` / ``"inf"``.

    Raises
    ------
    ParameterError
        An unknown key path, or a value the arm file refuses (the message names
        the key path and the rule).
    """
    data = arm_to_mapping(arm)
    for path, value in values.items():
        kp = path if isinstance(path, KeyPath) else parse_key_path(path, arm)
        if isinstance(value, str) and value.strip().lower() in ("inf", "+inf"):
            value = math.inf
        if isinstance(value, bool) or not isinstance(value, int | float):
            try:
                value = float(value)  # type: ignore[arg-type]
            except (TypeError, ValueError):
                raise ParameterError(
                    f"`{kp.path}` must be a number; got {value!r}"
                ) from None
        for entry, index in zip(_entries(data, kp), kp.indices or (0,), strict=False):
            key = kp.key[0]
            if kp.integer:
                entry[key] = _integer(kp, float(value))
            elif kp.table == "links" and key == "mass":
                entry.pop("linear_density", None)
                entry["mass"] = float(value)
            elif kp.table == "links" and key == "linear_density":
                entry.pop("mass", None)
                entry["linear_density"] = float(value)
            elif key == "tip_load":
                if "tip_load" not in entry:
                    raise ParameterError(
                        f"`{kp.path}`: link {index + 1} has no tip_load override to "
                        "change (its tip load is computed from the distal bodies, "
                        "MODEL.md §2); give one in the arm file first"
                    )
                entry["tip_load"][kp.key[1]] = float(value)
            else:
                entry[key] = float(value)
        if kp.table == "links" and kp.key == ("length",):
            for index in kp.indices:  # the section stays: mass follows the length
                entry = data["links"][index]
                if "mass" in entry:
                    entry["linear_density"] = arm.links[index].linear_density
                    del entry["mass"]
    try:
        return arm_from_mapping(data, source=arm.name)
    except ConfigError as err:
        raise ParameterError(_as_key_paths(str(err))) from None


def _as_key_paths(message: str) -> str:
    """An arm-file message with ``links[0]``-style entries as key paths (from 1)."""
    return re.sub(
        r"(links|joints)\[(\d+)\]\.?",
        lambda m: f"{m.group(1)}.{int(m.group(2)) + 1}.",
        message,
    )
