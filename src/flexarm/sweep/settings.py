"""Run settings a sweep can vary beside the arm-file key paths: gains, drive, shaper.

A run setting is named like a key path, but never clashes with one (arm key paths
start with ``gravity``, ``links``, ``joints`` or ``payload``). Per-joint settings
number the joints from 1, ``*`` for every joint, as :mod:`flexarm.io.key_paths` does::

    servo.kp.N        N m/rad     servo position gain of joint N, >= 0
    servo.kd.N        N m s/rad   servo rate gain of joint N, >= 0
    shafts            -           drive of the simulations: held (default), servo, free
    damping           -           the model's damping: paper (default), none, modal:ZETA
    damping.modal     1           a modal damping ratio ZETA >= 0 (damping = modal:ZETA)
    kinematics        -           small-slope (default) or consistent
    shaper            -           input shaper of the move: none (default), zv, zvd,
                                  zvdd, ei
    shaper.modes      1           design modes the shaper covers, an integer >= 1
    move.target.N     rad         target angle of shaft N of the move
    move.time         s           duration of the unshaped move, > 0
    duration          s           simulated time of a run (release default 2 s; move:
                                  the end of the shaped reference + 3 s)
    tolerance         m           settling band of the move around its target (1e-3)

>>> from flexarm.io.preset_arms import tekweme_two_link
>>> s = RunSettings.for_arm(tekweme_two_link())
>>> s = s.apply(parse_setting("servo.kp.*", 2), 40.0)
>>> s = s.apply(parse_setting("servo.kp.2", 2), 5.0)
>>> s.kp, s.shafts, s.damping
((40.0, 5.0), 'held', 'paper')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from flexarm import _validate as v
from flexarm.description import ArmDescription
from flexarm.dynamics.assemble import parse_damping
from flexarm.dynamics.kinematics import kinematics_flags
from flexarm.exceptions import ParameterError

__all__ = [
    "SETTINGS",
    "RunSettings",
    "SettingPath",
    "is_setting",
    "parse_setting",
]

#: Every run setting: name (``N`` a joint number from 1 or ``*``) -> (unit, text?).
SETTINGS: dict[str, tuple[str, bool]] = {
    "servo.kp.N": ("N m/rad", False),
    "servo.kd.N": ("N m s/rad", False),
    "shafts": ("", True),
    "damping": ("", True),
    "damping.modal": ("1", False),
    "kinematics": ("", True),
    "shaper": ("", True),
    "shaper.modes": ("1", False),
    "move.target.N": ("rad", False),
    "move.time": ("s", False),
    "duration": ("s", False),
    "tolerance": ("m", False),
}

_HEADS = ("servo", "shafts", "damping", "kinematics", "shaper", "move", "duration")
_DRIVES = ("held", "servo", "free")
_SHAPERS = ("none", "zv", "zvd", "zvdd", "ei")


@dataclass(frozen=True, slots=True)
class SettingPath:
    """A parsed run-setting name.

    Attributes
    ----------
    path : str
        As written, e.g. ``"servo.kp.*"``.
    name : str
        Its form in :data:`SETTINGS`, e.g. ``"servo.kp.N"``.
    indices : tuple of int
        The 0-based joints it sets (every one for ``*``); ``()`` if not per joint.
    """

    path: str
    name: str
    indices: tuple[int, ...]

    @property
    def unit(self) -> str:
        """The SI unit of the value (``""`` for a text setting)."""
        return SETTINGS[self.name][0]

    @property
    def text(self) -> bool:
        """Whether the value is a word (``shaper``, ``shafts``, ...), not a number."""
        return SETTINGS[self.name][1]


def is_setting(path: object) -> bool:
    """Whether ``path`` names a run setting rather than an arm-file key path."""
    return isinstance(path, str) and path.strip().split(".")[0] in (
        *_HEADS,
        "tolerance",
    )


def parse_setting(path: object, n_joints: int) -> SettingPath:
    """Parse a run-setting name (module docstring) for an arm of ``n_joints``.

    Raises
    ------
    ParameterError
        A name that is no run setting (the message lists them).
    """
    names = ", ".join(SETTINGS)
    if not isinstance(path, str):
        raise ParameterError(f"unknown run setting {path!r}; settings: {names}")
    parts = path.strip().split(".")
    if len(parts) == 3 and ".".join(parts[:2]) in (
        "servo.kp",
        "servo.kd",
        "move.target",
    ):
        number = parts[2]
        if number == "*":
            indices = tuple(range(n_joints))
        elif number.isdigit() and 1 <= int(number) <= n_joints:
            indices = (int(number) - 1,)
        else:
            raise ParameterError(
                f"unknown run setting {path!r}: joints are numbered from 1 to "
                f"{n_joints}, or * for all"
            )
        return SettingPath(path, f"{parts[0]}.{parts[1]}.N", indices)
    name = ".".join(parts)
    if name in SETTINGS and not name.endswith(".N"):
        return SettingPath(path, name, ())
    raise ParameterError(
        f"unknown run setting {path!r}; settings: {names} (N = 1..{n_joints} or *)"
    )


def _word(sp: SettingPath, value: object, allowed: tuple[str, ...]) -> str:
    text = str(value).strip().lower()
    if text not in allowed:
        raise ParameterError(
            f"`{sp.path}` must be one of {', '.join(allowed)}; got {value!r}"
        )
    return text


@dataclass(frozen=True, slots=True)
class RunSettings:
    """The run settings of one sweep point (module docstring for each field's rule).

    Attributes
    ----------
    kp, kd : tuple of float or None
        Servo gains per joint [N m/rad], [N m s/rad]; None until given.
    shafts : str
        ``"held"``, ``"servo"`` or ``"free"``: the drive of the release and the move.
    damping : str
        The model's damping (:func:`flexarm.dynamics.assemble.parse_damping`).
    kinematics : str
        ``"small-slope"`` or ``"consistent"``.
    shaper : str
        ``"none"`` or a shaper type.
    shaper_modes : int
        Design modes of the shaper.
    target : tuple of float or None
        Move target per shaft [rad]; None until given.
    move_time : float or None
        Unshaped move duration [s].
    duration : float or None
        Simulated time [s]; None: each run's default.
    tolerance : float
        Settling band [m].
    """

    kp: tuple[float, ...] | None = None
    kd: tuple[float, ...] | None = None
    shafts: str = "held"
    damping: str = "paper"
    kinematics: str = "small-slope"
    shaper: str = "none"
    shaper_modes: int = 1
    target: tuple[float, ...] | None = None
    move_time: float | None = None
    duration: float | None = None
    tolerance: float = 1e-3
    n_joints: int = 1

    @classmethod
    def for_arm(cls, arm: ArmDescription) -> RunSettings:
        """The defaults for ``arm`` (its joint count)."""
        return cls(n_joints=arm.n_links)

    def check(self, sp: SettingPath, value: object) -> object:
        """``value`` checked for setting ``sp``: a float, an int or a word."""
        if sp.text:
            if sp.name == "shafts":
                return _word(sp, value, _DRIVES)
            if sp.name == "kinematics":
                word = str(value).strip().lower()
                kinematics_flags(word)
                return word
            if sp.name == "shaper":
                return _word(sp, value, _SHAPERS)
            kind, zeta = parse_damping(str(value))  # damping
            return f"modal:{zeta!r}" if kind == "modal" else kind
        if isinstance(value, str) and value.strip().lower() in ("inf", "+inf"):
            value = math.inf
        if sp.name == "shaper.modes":
            x = v.as_float(sp.path, value)
            if not x.is_integer() or x < 1:
                raise ParameterError(
                    f"`{sp.path}` must be an integer >= 1; got {value!r}"
                )
            return int(x)
        if sp.name in ("servo.kp.N", "servo.kd.N"):
            return v.non_negative(sp.path, value)
        if sp.name == "move.target.N":
            return v.finite(sp.path, value)
        if sp.name == "damping.modal":
            zeta = v.non_negative(sp.path, value)
            parse_damping(("modal", zeta))
            return zeta
        return v.positive(sp.path, value)  # move.time, duration, tolerance

    def apply(self, sp: SettingPath, value: object) -> RunSettings:
        """A copy with setting ``sp`` set to ``value`` (checked)."""
        x = self.check(sp, value)
        if sp.name in ("servo.kp.N", "servo.kd.N", "move.target.N"):
            field = {"servo.kp.N": "kp", "servo.kd.N": "kd", "move.target.N": "target"}
            key = field[sp.name]
            old = getattr(self, key)
            vals = list(old) if old is not None else [math.nan] * self.n_joints
            for i in sp.indices:
                vals[i] = float(x)  # type: ignore[arg-type]
            return replace(self, **{key: tuple(vals)})  # type: ignore[arg-type]
        fields = {
            "shafts": "shafts",
            "damping": "damping",
            "kinematics": "kinematics",
            "shaper": "shaper",
            "shaper.modes": "shaper_modes",
            "move.time": "move_time",
            "duration": "duration",
            "tolerance": "tolerance",
        }
        if sp.name == "damping.modal":
            return replace(self, damping=f"modal:{x!r}")
        return replace(self, **{fields[sp.name]: x})  # type: ignore[arg-type]

    def gains(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """``(kp, kd)``, every joint's given.

        Raises
        ------
        ParameterError
            A gain not given (a servo drive or servo modes need them all).
        """
        kp, kd = self.kp, self.kd
        for name, g in (("kp", kp), ("kd", kd)):
            if g is None or any(math.isnan(x) for x in g):
                raise ParameterError(
                    f"a servo needs `servo.{name}.N` for every joint (e.g. --param "
                    f"servo.{name}.*=VALUE)"
                )
        return kp or (), kd or ()

    def drive(self) -> dict[str, Any]:
        """The drive options of a run: ``shafts``, with ``kp`` and ``kd`` for a servo.

        Raises
        ------
        ParameterError
            A servo without every gain (see :meth:`gains`).
        """
        if self.shafts != "servo":
            return {"shafts": self.shafts}
        kp, kd = self.gains()
        return {"shafts": self.shafts, "kp": kp, "kd": kd}

    def move_goal(self) -> tuple[tuple[float, ...], float]:
        """``(target, move_time)`` of the move.

        Raises
        ------
        ParameterError
            Either not given.
        """
        if self.target is None or any(math.isnan(x) for x in self.target):
            raise ParameterError(
                "move outputs need `move.target.N` [rad] for every joint (e.g. "
                "--param move.target.*=0.5)"
            )
        if self.move_time is None:
            raise ParameterError(
                "move outputs need `move.time` [s] (e.g. --param move.time=1)"
            )
        return self.target, self.move_time
