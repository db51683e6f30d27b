"""Every validation rule of flexarm, once: the base layer below all stages.

Each returns the coerced value or raises :class:`~flexarm.exceptions.ParameterError`
naming the argument and the allowed range.
"""

from __future__ import annotations

import math

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.exceptions import ParameterError

__all__ = [
    "BODY_RATIO_MAX",
    "LINK_SCALE_RANGE",
    "MAX_MODES",
    "MAX_SAMPLES",
    "MIN_MODES",
    "STIFFNESS_RATIO_MIN",
    "as_float",
    "body_ratios",
    "coupling_ratio",
    "damping_ratio",
    "finite",
    "finite_vector",
    "link_scale",
    "mode_count",
    "non_negative",
    "positive",
    "rigid_body_moments",
    "sample_count",
    "servo_gains",
    "stiffness",
    "vibration_tolerance",
]

#: Assumed modes per link: the frequency solver certifies roots 1..30 (MODEL.md §2).
MIN_MODES = 1
MAX_MODES = 30


def as_float(name: str, value: object) -> float:
    """Coerce ``value`` to float, naming ``name`` if it cannot be."""
    if isinstance(value, bool):
        raise ParameterError(f"`{name}` must be a number; got {value!r}")
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise ParameterError(f"`{name}` must be a number; got {value!r}") from err
    if math.isnan(out):
        raise ParameterError(f"`{name}` must not be NaN")
    return out


def positive(name: str, value: object) -> float:
    """A finite number > 0."""
    out = as_float(name, value)
    if not (0.0 < out < math.inf):
        raise ParameterError(f"`{name}` must be positive and finite (> 0); got {out:g}")
    return out


def non_negative(name: str, value: object) -> float:
    """A finite number >= 0."""
    out = as_float(name, value)
    if not (0.0 <= out < math.inf):
        raise ParameterError(f"`{name}` must be finite and >= 0; got {out:g}")
    return out


def stiffness(name: str, value: object) -> float:
    """A number in [0, inf]; ``inf`` (clamped) is allowed."""
    if isinstance(value, str) and value.strip().lower() in {"inf", "infinity"}:
        return math.inf
    out = as_float(name, value)
    if not out >= 0.0:
        raise ParameterError(f"`{name}` must be in [0, inf] N m/rad; got {out:g}")
    return out


def finite(name: str, value: object) -> float:
    """Any finite number."""
    out = as_float(name, value)
    if not math.isfinite(out):
        raise ParameterError(f"`{name}` must be finite; got {out:g}")
    return out


def finite_vector(name: str, value: ArrayLike, size: int, entries: str) -> FloatArray:
    """``value`` as a new vector of ``size`` finite floats, shape (size,).

    Any array of ``size`` numbers is taken, flattened (a row or a column).
    ``entries`` says what the values are, for the messages: ``"one per joint"``,
    ``"theta_1..theta_n, delta_1_1.."``.
    """
    try:
        v = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as err:
        raise ParameterError(
            f"`{name}` must be {size} numbers ({entries}); got {value!r}"
        ) from err
    if v.shape != (size,):
        raise ParameterError(
            f"`{name}` must have {size} values ({entries}); got {v.size}"
        )
    if not np.isfinite(v).all():
        raise ParameterError(f"`{name}` must be finite; got {v.tolist()}")
    return v


def servo_gains(name: str, value: ArrayLike | None, n: int) -> FloatArray:
    """``value`` as ``n`` finite servo gains >= 0 (a scalar is every joint's).

    ``name`` is ``"kp"`` or ``"kd"``; ``None`` (a servo drive without that gain)
    is refused.
    """
    if value is None:
        raise ParameterError(
            "shafts='servo' needs the gains `kp` [N m/rad] and `kd` [N m s/rad], "
            f"one per joint; `{name}` is missing"
        )
    try:
        g = np.array(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"`{name}` must be {n} gains >= 0") from err
    if g.ndim == 0:
        g = np.full(n, float(g))
    if g.shape != (n,) or not np.all(np.isfinite(g)) or np.any(g < 0.0):
        raise ParameterError(
            f"`{name}` must be {n} finite gains >= 0 (one per joint); got {value!r}"
        )
    return g


def mode_count(name: str, value: object) -> int:
    """An integer number of assumed modes, ``MIN_MODES..MAX_MODES`` (1..30)."""
    allowed = f"`{name}` must be an integer in [{MIN_MODES}, {MAX_MODES}]"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{allowed}; got {value!r}")
    if isinstance(value, float) and not value.is_integer():
        raise ParameterError(f"{allowed}; got {value!r}")
    out = int(value)
    if not MIN_MODES <= out <= MAX_MODES:
        raise ParameterError(f"{allowed}; got {out}")
    return out


def rigid_body_moments(name: str, mass: float, inertia: float, coupling: float) -> None:
    """Raise unless ``mass * inertia >= coupling^2`` (``M_L J_L >= MD^2``)."""
    # relative slack for round-off in a computed rigid body (equality = point mass)
    if mass * inertia < coupling * coupling * (1.0 - 1e-12):
        raise ParameterError(
            f"`{name}` must satisfy mass * inertia >= coupling^2 "
            f"(M_L J_L >= MD^2); got {mass:g} * {inertia:g} < {coupling:g}^2"
        )


#: Range [SI] of a link's length [m], linear density [kg/m] and flexural rigidity
#: [N m^2]. The modal problem forms ``rho l``, ``rho l^3``, ``EI / l`` and
#: ``EI / (rho l^4)`` (MODEL.md §2), the dynamics products of these with the modal
#: amplitudes; within 1e-9..1e9 each stays far inside the normal floating-point
#: range (no underflow to 0, no overflow to inf). This spans every arm from a
#: micro-gripper to a crane boom; beyond it a link of 1e-300 m would divide by zero.
LINK_SCALE_RANGE = (1e-9, 1e9)

#: Largest ratio of any mass (inertia) of an arm to the smallest link mass
#: ``rho l`` (smallest link base inertia ``rho l^3 / 3``). The assembled mass matrix
#: holds each body's mass and inertia next to the links' own; beyond a ratio of
#: about 1e16 (1 / machine epsilon) a link's modal mass is lost to round-off and
#: the matrix is singular (a payload inertia of 1e20 kg m^2 on a 0.02 kg m^2 link).
#: 1e6 keeps ten significant digits in the solve, so the results stay meaningful.
BODY_RATIO_MAX = 1e6


def link_scale(name: str, value: object, unit: str = "") -> float:
    """A number > 0 in :data:`LINK_SCALE_RANGE` (a link property in ``unit``)."""
    out = positive(name, value)
    low, high = LINK_SCALE_RANGE
    if not low <= out <= high:
        raise ParameterError(
            f"`{name}` must be in [{low:g}, {high:g}]{' ' + unit if unit else ''} "
            f"(the range in which the modal numerics hold); got {out:g}"
        )
    return out


def body_ratios(
    link_masses: tuple[float, ...],
    link_inertias: tuple[float, ...],
    masses: dict[str, float],
    inertias: dict[str, float],
) -> None:
    """Raise unless each mass and inertia is within :data:`BODY_RATIO_MAX` of the links.

    Parameters
    ----------
    link_masses, link_inertias : tuple of float
        Each link's mass ``rho l`` [kg] and base inertia ``rho l^3 / 3`` [kg m^2].
    masses, inertias : dict of str to float
        The other bodies' masses [kg] and inertias [kg m^2] (hubs, rotors, payload,
        tip loads), keyed by the name to report (e.g. ``payload.inertia``).

    Raises
    ------
    ParameterError
        Naming the first value beyond ``BODY_RATIO_MAX`` times the smallest link
        mass (inertia), and that bound.
    """
    for kind, unit, links, others in (
        ("mass", "kg", link_masses, masses),
        ("base inertia", "kg m^2", link_inertias, inertias),
    ):
        smallest = min(links)
        bound = BODY_RATIO_MAX * smallest
        named = {f"`links[{i}]` {kind}": x for i, x in enumerate(links)}
        named.update({f"`{name}`": x for name, x in others.items()})
        for name, x in named.items():
            if x > bound:
                raise ParameterError(
                    f"{name} must be at most {BODY_RATIO_MAX:g} times the smallest "
                    f"link {kind} ({smallest:.4g} {unit}), i.e. <= {bound:.4g} {unit} "
                    f"(the range in which the arm's mass matrix stays regular); "
                    f"got {x:g}"
                )


#: Smallest non-zero ratio ``s = sigma l / EI`` of a joint's coupling stiffness to
#: its link's bending stiffness. As ``s -> 0`` the first mode of the link tends to
#: the rigid rotation that the joint angle already describes (``beta_1 l ~ s^(1/4)``,
#: MODEL.md §2), so the arm's mass matrix tends to a singular one; measured on the
#: Tekweme arm, its whole-arm frequencies are exact to 1e-9 down to s = 1e-12, wrong
#: at 1e-13, and the matrix is singular below. 1e-8 keeps a wide margin; a smaller
#: coupling is a hinge (``sigma = 0``, solved exactly).
STIFFNESS_RATIO_MIN = 1e-8


def coupling_ratio(name: str, sigma: float, length: float, rigidity: float) -> None:
    """Raise unless ``sigma`` is 0, inf or ``sigma l / EI >= STIFFNESS_RATIO_MIN``.

    Parameters
    ----------
    name : str
        The stiffness's name in the message (e.g. ``joints[1].stiffness``).
    sigma : float
        Coupling stiffness [N m/rad], already in [0, inf].
    length, rigidity : float
        The driven link's length ``l`` [m] and flexural rigidity ``EI`` [N m^2].
    """
    if sigma == 0.0 or math.isinf(sigma):
        return
    low = STIFFNESS_RATIO_MIN * rigidity / length
    if sigma < low:
        raise ParameterError(
            f"`{name}` must be 0 (a hinge) or >= {STIFFNESS_RATIO_MIN:g} EI / l = "
            f"{low:.4g} N m/rad (the range in which the modal numerics hold); "
            f"got {sigma:g}"
        )


#: Most output samples of one simulation (``duration * sample_rate + 1``): each holds
#: the state and the derived columns (tens of floats), so 1e7 samples are already
#: gigabytes; more cannot be allocated.
MAX_SAMPLES = 10_000_000


def sample_count(name: str, duration: float, sample_rate: float) -> int:
    """The number of output samples ``floor(duration * sample_rate) + 1``.

    Raises
    ------
    ParameterError
        If it exceeds :data:`MAX_SAMPLES`; the message names ``name`` (the rate)
        and its largest value for this ``duration`` [s].
    """
    n = duration * sample_rate + 1.0
    if not n <= MAX_SAMPLES:
        raise ParameterError(
            f"`{name}` must be at most {(MAX_SAMPLES - 1) / duration:.7g} Hz for a "
            f"duration of {duration:g} s (at most {MAX_SAMPLES:,} output samples); "
            f"got {sample_rate:g}"
        )
    return int(n)


def damping_ratio(name: str, value: object) -> float:
    """A damping ratio in [0, 1) (an underdamped or undamped mode)."""
    out = as_float(name, value)
    if not 0.0 <= out < 1.0:
        raise ParameterError(f"`{name}` must be a damping ratio in [0, 1); got {out:g}")
    return out


def vibration_tolerance(name: str, value: object) -> float:
    """A residual-vibration tolerance in (0, 1) (a fraction of the unshaped)."""
    out = as_float(name, value)
    if not 0.0 < out < 1.0:
        raise ParameterError(
            f"`{name}` must be a vibration tolerance in (0, 1); got {out:g}"
        )
    return out
