"""A grid of arms over arm-file key paths, with modes and models cached per point.

A key path names one parameter of the arm file (:mod:`flexarm.io.key_paths`: links
and joints numbered from 1): ``"joints.2.stiffness"`` is the coupling stiffness of
joint 2, ``"joints.*.stiffness"`` that of every joint at once (the paper's study),
``"payload.mass"``, ``"links.1.length"``, ``"links.*.modes"``. The grid is the
Cartesian product of the axes, in the order given, the last axis varying fastest.
Each point's arm, link modes (:func:`flexarm.modal.analysis.modal_analysis`) and
assembled models (:func:`flexarm.dynamics.assemble.assemble_model`, by damping and
kinematics) are built on first use and cached: every caller of the same point gets
the same objects.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

from flexarm._validate import mode_count
from flexarm._validate import stiffness as _check_stiffness
from flexarm.description import ArmDescription
from flexarm.dynamics.assemble import DampingSpec, assemble_model, parse_damping
from flexarm.dynamics.kinematics import kinematics_flags
from flexarm.dynamics.model import ArmModel
from flexarm.exceptions import ParameterError
from flexarm.io.key_paths import (
    KEY_PATHS,
    KeyPath,
    get_value,
    parse_key_path,
    set_values,
)
from flexarm.modal.analysis import modal_analysis
from flexarm.modal.shapes import LinkModes

__all__ = ["KEY_PATHS", "Sweep", "grid_index", "stiffness_sweep"]


def grid_index(shape: tuple[int, ...], index: int) -> tuple[int, ...]:
    """The per-axis indices of point ``index`` of a product grid of ``shape``, the
    last axis fastest (C order); no grid is built.

    >>> grid_index((3, 4), 5)
    (1, 1)
    """
    out = []
    for n in reversed(shape):
        index, k = divmod(index, n)
        out.append(k)
    return tuple(reversed(out))


class Sweep:
    """An arm varied over a grid of arm-file parameters (module docstring).

    Parameters
    ----------
    arm : ArmDescription
        The base arm; each point changes only the swept parameters.
    axes : mapping of str to iterable
        Key path -> its values in the key's SI unit, e.g.
        ``{"joints.*.stiffness": [150, 300, inf]}`` [N m/rad] (``"inf"`` allowed
        for a stiffness). At least one axis, each with at least one value; each
        value is checked on the base arm as the arm file would check it.

    Raises
    ------
    ParameterError
        A key path that names no key of the arm (:data:`KEY_PATHS`; the message
        names it), an empty grid or a value the arm file refuses.

    Examples
    --------
    >>> from flexarm.io.preset_arms import tekweme_two_link
    >>> sweep = Sweep(tekweme_two_link(), {"joints.1.stiffness": [0.0, 300.0]})
    >>> [j.stiffness for j in sweep.arm(1).joints]
    [300.0, 150.0]
    """

    __slots__ = ("_arms", "_axes", "_base", "_derived", "_models", "_modes", "_shape")

    def __init__(self, arm: ArmDescription, axes: Mapping[str, Iterable[object]]):
        if not isinstance(arm, ArmDescription):
            raise ParameterError("`arm` must be an ArmDescription")
        if not isinstance(axes, Mapping) or not axes:
            raise ParameterError(
                "`axes` must map at least one key path to its values, e.g. "
                "{'joints.*.stiffness': [150.0, 300.0]}"
            )
        checked: list[tuple[str, KeyPath, tuple[float, ...]]] = []
        for path, values in axes.items():
            key = parse_key_path(path, arm)
            if isinstance(values, str | bytes | Mapping) or not isinstance(
                values, Iterable
            ):
                raise ParameterError(f"`axes[{path!r}]` must be a sequence of values")
            vals = tuple(_axis_value(arm, key, v) for v in values)
            if not vals:
                raise ParameterError(f"`axes[{path!r}]` must hold at least one value")
            checked.append((path, key, vals))
        self._base = arm
        self._axes = tuple(checked)
        self._shape = tuple(len(vals) for _, _, vals in checked)
        self._arms: dict[int, ArmDescription] = {}
        self._modes: dict[int, tuple[LinkModes, ...]] = {}
        self._models: dict[tuple[int, str, float, str], ArmModel] = {}
        self._derived: dict[int, Sweep] = {}

    # ------------------------------------------------------------------ grid
    @property
    def base(self) -> ArmDescription:
        """The base arm."""
        return self._base

    @property
    def paths(self) -> tuple[str, ...]:
        """The key paths of the axes, in grid order."""
        return tuple(path for path, _, _ in self._axes)

    @property
    def keys(self) -> tuple[KeyPath, ...]:
        """The parsed key paths of the axes (their units: ``KeyPath.unit``)."""
        return tuple(key for _, key, _ in self._axes)

    @property
    def points(self) -> tuple[dict[str, float], ...]:
        """Every grid point as ``{key path: value}``, the last axis fastest."""
        return tuple(
            dict(zip(self.paths, self._point(i), strict=True)) for i in range(len(self))
        )

    def __len__(self) -> int:
        return math.prod(self._shape)

    def _point(self, i: int) -> tuple[float, ...]:
        """The axis values of point ``i`` (made from the index, not stored)."""
        at = grid_index(self._shape, i)
        return tuple(vals[k] for (_, _, vals), k in zip(self._axes, at, strict=True))

    def values(self, path: str) -> tuple[float, ...]:
        """The values of axis ``path`` (not repeated over the other axes)."""
        for p, _, vals in self._axes:
            if p == path:
                return vals
        raise ParameterError(f"`path` {path!r} is not an axis of this sweep")

    def _index(self, index: object) -> int:
        if (
            isinstance(index, bool)
            or not isinstance(index, int)
            or not -len(self) <= index < len(self)
        ):
            raise ParameterError(
                f"`index` must be an integer in [0, {len(self)}); got {index!r}"
            )
        return index % len(self)

    # ------------------------------------------------------------ per point
    def arm(self, index: int) -> ArmDescription:
        """The arm of point ``index``."""
        i = self._index(index)
        if i not in self._arms:
            values = dict(zip(self.keys, self._point(i), strict=True))
            self._arms[i] = set_values(self._base, values)
        return self._arms[i]

    def modes(self, index: int) -> tuple[LinkModes, ...]:
        """Link modes of point ``index`` (``modal_analysis`` of its arm), built once."""
        i = self._index(index)
        if i not in self._modes:
            self._modes[i] = modal_analysis(self.arm(i))
        return self._modes[i]

    def model(
        self,
        index: int,
        *,
        damping: DampingSpec = "paper",
        kinematics: str = "small-slope",
    ) -> ArmModel:
        """The assembled model of point ``index`` on its cached modes, built once per
        ``damping`` and ``kinematics`` (as in :func:`assemble_model`)."""
        i = self._index(index)
        kind, zeta = parse_damping(damping)
        kinematics_flags(kinematics)
        key = (i, kind, zeta, kinematics)
        if key not in self._models:
            self._models[key] = assemble_model(
                self.arm(i), self.modes(i), damping=damping, kinematics=kinematics
            )
        return self._models[key]

    def with_modes(self, modes: int) -> Sweep:
        """The same grid with ``modes`` assumed modes per link, built once; ``self``
        if every link already keeps that many."""
        m = mode_count("modes", modes)
        if all(k == m for k in self._base.modes_per_link):
            return self
        if m not in self._derived:
            axes = {path: vals for path, _, vals in self._axes}
            self._derived[m] = Sweep(self._base.with_modes(m), axes)
        return self._derived[m]

    def __repr__(self) -> str:
        axes = ", ".join(f"{p!r}: {list(v)}" for p, _, v in self._axes)
        return f"Sweep({self._base.name!r}, {{{axes}}})"


def _axis_value(arm: ArmDescription, key: KeyPath, value: object) -> float:
    """``value`` as a float, once the arm file accepts it at ``key`` on ``arm``."""
    got = get_value(set_values(arm, {key: value}), key)  # the arm file's own rules
    return got[0] if isinstance(got, tuple) else got


def stiffness_sweep(
    arm: ArmDescription,
    stiffnesses: Iterable[object],
    *,
    sweep: Sweep | None = None,
) -> Sweep:
    """``Sweep(arm, {"joints.*.stiffness": stiffnesses})``: every joint alike [N m/rad].

    Point ``i`` is ``stiffnesses[i]``. With ``sweep`` given, that sweep is returned
    instead, once checked to be this one (same base arm, same stiffnesses): the
    steps of a study share one sweep and so build each point once.

    Raises
    ------
    ParameterError
        Bad stiffnesses, or a ``sweep`` of another arm or other stiffnesses.
    """
    if sweep is None:
        return Sweep(arm, {"joints.*.stiffness": stiffnesses})
    values = tuple(_check_stiffness("stiffnesses", s) for s in stiffnesses)
    if (
        not isinstance(sweep, Sweep)
        or sweep.base != arm
        or sweep.paths != ("joints.*.stiffness",)
        or sweep.values("joints.*.stiffness") != values
    ):
        raise ParameterError(
            "`sweep` must be the stiffness sweep of `arm` over `stiffnesses`"
        )
    return sweep
