"""The parameters of a fit and their bounded transforms (issue 12, item 4).

A fit parameter is an arm-file key path (:mod:`flexarm.io.key_paths`, joints and
links numbered from 1: ``joints.*.stiffness``, ``joints.2.stiffness``,
``payload.mass``) or ``damping:modal``, the modal damping ratio ``zeta`` of the model
(``D_jj = 2 zeta P w_j``, MODEL.md §4; not an arm key, a setting of the run).

The least-squares fit works on an internal variable ``x`` with simple bounds:

* a coupling stiffness ``sigma`` in [0, inf] on ``u = s / (1 + s)`` in [0, 1], with
  ``s = sigma l / EI`` the dimensionless stiffness of the driven link (MODEL.md §2):
  ``sigma = (EI / l) u / (1 - u)``. Both limits are reachable and exact (u = 0 is the
  hinge, u = 1 the clamp, solved as such by the modal analysis), and the
  frequencies are smooth in ``u`` near the clamp (``f ~ f_inf - a / sigma`` is linear
  in ``1 - u``), so a stiff coupling shows as a cost that is flat up to ``u = 1``
  rather than as a parameter run off to infinity;
* ``zeta`` and the other keys (masses, inertias, ``EI``: values >= 0) on
  ``x = value / scale`` in [0, inf), ``scale`` the initial value (or 1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from flexarm._validate import STIFFNESS_RATIO_MIN
from flexarm.description import ArmDescription
from flexarm.dynamics.assemble import DampingSpec, parse_damping
from flexarm.exceptions import ParameterError
from flexarm.io.key_paths import KeyPath, get_value, parse_key_path, set_values

__all__ = ["DAMPING_MODAL", "FitParameter", "apply_values", "parse_fit"]

#: The name of the modal damping ratio as a fit parameter.
DAMPING_MODAL = "damping:modal"
#: The starting ``zeta`` when the model's damping is not modal already.
_ZETA_START = 0.02


@dataclass(frozen=True, kw_only=True)
class FitParameter:
    """One parameter of a fit.

    Attributes
    ----------
    name : str
        As given: a key path or ``"damping:modal"``.
    kind : str
        ``"stiffness"`` (a coupling stiffness, transform ``u``), ``"damping"``
        (``zeta``) or ``"key"`` (another arm-file key, >= 0).
    key : KeyPath or None
        The parsed key path (None for the damping).
    unit : str
        SI unit of the value.
    scale : float
        ``EI / l`` of the first driven link [N m/rad] (stiffness) or the value
        that ``x = 1`` stands for (others).
    initial : float
        The starting value (the arm file's, or the model damping's) in ``unit``.
    """

    name: str
    kind: str
    key: KeyPath | None
    unit: str
    scale: float
    initial: float
    zero_below: float = 0.0

    # ------------------------------------------------------------ transform
    @property
    def bounds(self) -> tuple[float, float]:
        """Bounds of the internal variable ``x``."""
        return (0.0, 1.0) if self.kind == "stiffness" else (0.0, math.inf)

    @property
    def value_bounds(self) -> tuple[float, float]:
        """Bounds of the value (its unit): [0, inf] for every kind."""
        return (0.0, math.inf)

    def to_internal(self, value: float) -> float:
        """``x`` of a value."""
        if self.kind == "stiffness":
            return 1.0 if math.isinf(value) else value / (self.scale + value)
        return value / self.scale

    def to_value(self, x: float) -> float:
        """The value [``unit``] of ``x`` (clipped into the bounds)."""
        lo, hi = self.bounds
        x = min(max(float(x), lo), hi)
        if self.kind == "stiffness":
            if x >= 1.0:
                return math.inf
            sigma = self.scale * x / (1.0 - x)
            # below the modal numerics' range a coupling is a hinge (_validate)
            return 0.0 if sigma < self.zero_below else sigma
        return self.scale * x

    def derivative(self, x: float) -> float:
        """``d value / d x`` at ``x`` (inf at the clamp)."""
        if self.kind == "stiffness":
            return math.inf if x >= 1.0 else self.scale / (1.0 - x) ** 2
        return self.scale


def _stiffness_scale(arm: ArmDescription, key: KeyPath) -> tuple[float, float]:
    """``EI / l`` of the first driven link and the smallest non-zero sigma allowed."""
    ratios = [arm.links[i].flexural_rigidity / arm.links[i].length for i in key.indices]
    return ratios[0], STIFFNESS_RATIO_MIN * max(ratios)


def parse_fit(
    fit: str | Sequence[str],
    arm: ArmDescription,
    damping: DampingSpec = "paper",
) -> tuple[FitParameter, ...]:
    """The fit parameters named by ``fit`` (comma-separated text or a sequence).

    Parameters
    ----------
    fit : str or sequence of str
        Key paths of the arm (:mod:`flexarm.io.key_paths`) and ``"damping:modal"``.
    arm : ArmDescription
        The arm whose values start the fit.
    damping : str or tuple
        The model's damping (:func:`~flexarm.dynamics.assemble.parse_damping`);
        a modal ``zeta`` starts ``damping:modal``.

    Raises
    ------
    ParameterError
        An unknown key path, a key that cannot be fitted (the mode count, gravity),
        a joint named twice (``joints.*`` and ``joints.2``), an empty list.
    """
    names = (
        [p.strip() for p in fit.split(",")]
        if isinstance(fit, str)
        else [str(p).strip() for p in fit]
    )
    if not names or any(not n for n in names):
        raise ParameterError(
            "`fit` must name one or more parameters, comma-separated, e.g. "
            f"joints.*.stiffness or joints.1.stiffness,{DAMPING_MODAL}; got {fit!r}"
        )
    if len(set(names)) != len(names):
        raise ParameterError(f"`fit` names a parameter twice: {names}")
    out: list[FitParameter] = []
    claimed: dict[tuple[str, int, tuple[str, ...]], str] = {}
    for name in names:
        if name.startswith("damping"):
            if name != DAMPING_MODAL:
                raise ParameterError(
                    f"`fit`: the damping parameter is {DAMPING_MODAL!r} (the modal "
                    f"damping ratio zeta); got {name!r}"
                )
            kind, zeta = parse_damping(damping)
            start = zeta if kind == "modal" and zeta > 0.0 else _ZETA_START
            out.append(
                FitParameter(
                    name=name,
                    kind="damping",
                    key=None,
                    unit="1",
                    scale=_ZETA_START,
                    initial=start,
                )
            )
            continue
        key = parse_key_path(name, arm)  # an unknown key path: ParameterError
        if key.integer or key.table == "":
            raise ParameterError(
                f"`fit`: {name!r} cannot be fitted (a mode count or the gravity); "
                "fit coupling stiffnesses, masses, inertias or EI"
            )
        for i in key.indices or (0,):
            slot = (key.table, i, key.key)
            if slot in claimed:
                raise ParameterError(
                    f"`fit`: {name!r} and {claimed[slot]!r} both set "
                    f"{key.table}.{i + 1}.{'.'.join(key.key)}; name each once"
                )
            claimed[slot] = name
        got = get_value(arm, key)
        values = got if isinstance(got, tuple) else (got,)
        start = float(values[0])
        if math.isnan(start):
            raise ParameterError(
                f"`fit`: {name!r} has no value in this arm (a computed tip load)"
            )
        if key.table == "joints" and key.key == ("stiffness",):
            kind = "stiffness"
            scale, zero_below = _stiffness_scale(arm, key)
        else:  # any other key: scaled by its start value, no snap to 0
            kind, zero_below = "key", 0.0
            scale = abs(start) if start > 0.0 else 1.0
        out.append(
            FitParameter(
                name=name,
                kind=kind,
                key=key,
                unit=key.unit,
                scale=scale,
                initial=start,
                zero_below=zero_below,
            )
        )
    return tuple(out)


def apply_values(
    arm: ArmDescription,
    parameters: Sequence[FitParameter],
    values: Sequence[float],
    damping: DampingSpec,
) -> tuple[ArmDescription, DampingSpec]:
    """The arm and the damping with each parameter set to its value.

    The arm is set through :func:`flexarm.io.key_paths.set_values` (every rule of
    the arm file holds); ``damping:modal`` gives ``("modal", zeta)``.
    """
    changes: dict[KeyPath, object] = {}
    for p, value in zip(parameters, values, strict=True):
        if p.kind == "damping":
            damping = ("modal", float(value))
        elif p.key is not None:
            changes[p.key] = float(value)
    return (set_values(arm, changes) if changes else arm), damping
