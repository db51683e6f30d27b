"""Rest-to-rest moves of the arm, shaped or not, simulated and measured (MODEL.md §7).

(The module is ``run_move``, not ``move``, so that ``flexarm.control.move`` stays the
function: importing a submodule ``move`` would rebind the package's name to it.)

:func:`move` starts the arm at rest in the start configuration (stretched,
``theta = 0``, undeformed) at ``t = 0``, moves the shafts to ``target`` in
``move_time`` under one drive and reports what the move leaves: the residual tip
vibration after the (shaped) reference ends, the settling time, the peak actuator
torques (:class:`MoveResult`).

- ``held``: the shafts follow the (shaped) reference exactly; the actuators supply
  ``hold_torque``.
- ``servo``: a PD loop per joint tracks the (shaped) reference.
- ``free``: open loop, the torque that the rigid, undeformed arm needs to follow the
  profile (:func:`~flexarm.control.feedforward.rigid_feedforward`), shaped itself
  when a shaper is given. It is tabulated (piecewise linear, knots every
  ``FEEDFORWARD_STEP`` seconds, jumps at the profile's breaks) so that the compiled
  integrator runs it.

The shaper is designed on the design modes of MODEL.md §7: the arm linearised at the
start configuration under the same drive (servo: the closed loop), the lowest
``shaper_modes`` oscillatory modes with ``zeta < 0.3`` — on the simulated arm, on the
same arm with every coupling stiffness set to ``design_stiffness`` (``inf``: the
clamped model), or at given frequencies.
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._typing import ArrayLike, FloatArray
from flexarm.control.feedforward import rigid_feedforward
from flexarm.control.impulses import Shaper
from flexarm.control.metrics import (
    peak_torque,
    residual_vibration,
    settling_time,
    tip_target,
)
from flexarm.control.moves import MoveProfile, ShapedMove, reference_data, shaped
from flexarm.control.shapers import SHAPER_TYPES, design_shaper
from flexarm.dynamics.model import ArmModel
from flexarm.exceptions import FlexarmWarning, ParameterError
from flexarm.simulation import Solution, TorqueTable, simulate
from flexarm.simulation.solution import write_csv

__all__ = [
    "DESIGN_DAMPING_LIMIT",
    "FEEDFORWARD_STEP",
    "MOVE_DRIVES",
    "MoveResult",
    "design_modes",
    "move",
]

#: Drives of a move.
MOVE_DRIVES = ("held", "servo", "free")
#: Design modes are the oscillatory modes with a damping ratio below this [-].
DESIGN_DAMPING_LIMIT = 0.3
#: Knot spacing [s] of the tabulated open-loop torque of a free-shaft move.
FEEDFORWARD_STEP = 2e-3
#: ``simulate`` options a move sets itself.
_OWN = ("q0", "qd0", "torque", "theta_ref", "feedforward", "scenario", "t_eval")


def _number(x: float) -> float | None:
    """``x`` as a JSON number; None (null) for NaN (a failed run's missing metric)."""
    return None if math.isnan(x) else float(x)


@dataclass(frozen=True, kw_only=True, eq=False)
class MoveResult:
    """A simulated move and what it leaves.

    Attributes
    ----------
    solution : Solution
        The simulation from ``t = 0`` to the end of the run.
    reference : MoveProfile or ShapedMove
        The applied (shaped) reference.
    theta_ref : ndarray, shape (n, n_t)
        The applied reference at the samples [rad] (CSV ``theta_ref_i``).
    shafts : str
        ``"held"``, ``"servo"`` or ``"free"``.
    shaper : Shaper or None
        The shaper (None: unshaped).
    move_end_s : float
        When the (shaped) reference ends [s].
    tip_target : ndarray, shape (2,)
        Tip of the undeformed arm at the target angles [m].
    residual_vibration_m : float
        Largest distance of the tip from ``tip_target`` for ``t >= move_end_s`` [m]
        (NaN if a failed run stopped before ``move_end_s``).
    settling_time_s : float or None
        When the tip enters and stays within ``tolerance_m`` of the target [s]; None
        if it never does in the run.
    peak_torque_nm : ndarray, shape (n,)
        Largest torque magnitude each actuator delivers [N m]: ``hold_torque`` on
        held shafts, ``u`` otherwise.
    tolerance_m : float
        The settling band [m].
    """

    solution: Solution
    reference: MoveProfile | ShapedMove
    theta_ref: FloatArray
    shafts: str
    shaper: Shaper | None
    move_end_s: float
    tip_target: FloatArray
    residual_vibration_m: float
    settling_time_s: float | None
    peak_torque_nm: FloatArray
    tolerance_m: float

    @property
    def success(self) -> bool:
        """Whether the run reached its end (``solution.success``)."""
        return self.solution.success

    def to_json_dict(self) -> dict[str, Any]:
        """The move report (the JSON of ``flexarm move --json``).

        Returns
        -------
        dict
            ``{"arm", "shafts", "shaper", "move_end_s", "tip_target",
            "residual_vibration_m", "settling_time_s", "peak_torque_nm"}``;
            ``shaper`` is None or ``{"type", "times", "amplitudes",
            "design_frequencies_hz", "design_damping"}``.
        """
        sh = self.shaper
        shaper = (
            None
            if sh is None
            else {
                "type": sh.type,
                "times": [float(x) for x in sh.times],
                "amplitudes": [float(x) for x in sh.amplitudes],
                "design_frequencies_hz": [float(x) for x in sh.design_frequencies_hz],
                "design_damping": [float(x) for x in sh.design_damping],
            }
        )
        return {
            "arm": self.solution.model.arm.name,
            "shafts": self.shafts,
            "shaper": shaper,
            "move_end_s": float(self.move_end_s),
            "tip_target": [float(x) for x in self.tip_target],
            "residual_vibration_m": _number(self.residual_vibration_m),
            "settling_time_s": (
                None if self.settling_time_s is None else float(self.settling_time_s)
            ),
            "peak_torque_nm": [_number(x) for x in self.peak_torque_nm],
        }

    def columns(self) -> dict[str, tuple[FloatArray, str, str]]:
        """The simulation's columns, then ``theta_ref_i`` [rad]."""
        cols = dict(self.solution.columns())
        for i in range(self.theta_ref.shape[0]):
            cols[f"theta_ref_{i + 1}"] = (
                self.theta_ref[i],
                "rad",
                f"applied (shaped) reference of shaft {i + 1}",
            )
        return cols

    def to_csv(self, path: str | Path, *, sidecar: bool = True) -> Path:
        """Write the samples as CSV (``%.10g``), with a JSON sidecar.

        Parameters
        ----------
        path : str or Path
            CSV file: the columns of :meth:`columns`, one row per sample.
        sidecar : bool
            Also write :func:`~flexarm.simulation.metadata_path` ``(path)``: the
            simulation's metadata with these columns and ``"move"``, the report
            of :meth:`to_json_dict`.

        Returns
        -------
        Path
            The CSV path.
        """
        cols = self.columns()
        meta = None
        if sidecar:
            meta = self.solution.metadata()
            meta["columns"] = {
                k: {"unit": u, "description": d} for k, (_, u, d) in cols.items()
            }
            meta["move"] = self.to_json_dict()
        return write_csv(path, cols, meta)


def _design_model(model: ArmModel, design_stiffness: object) -> ArmModel:
    """The model the shaper is designed on: ``model``, or its arm at another sigma."""
    if design_stiffness is None:
        return model
    from flexarm.dynamics import assemble_model

    arm = model.arm.with_stiffness(design_stiffness)  # type: ignore[arg-type]
    return assemble_model(
        arm,
        damping=model.damping,
        kinematics=model.kinematics,
        basis=model.basis,
        shafts=model.basis_shafts,
    )


def design_modes(
    model: ArmModel,
    shafts: str = "held",
    *,
    kp: ArrayLike | None = None,
    kd: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray]:
    """The design modes of MODEL.md §7: lightly damped modes of the linearised arm.

    Parameters
    ----------
    model : ArmModel
        The arm (linearised at the start configuration, ``q = 0``).
    shafts : {"held", "servo", "free"}
        The drive (servo: the closed loop with ``kp``, ``kd``).
    kp, kd : array_like, optional
        Servo gains [N m/rad, N m s/rad].

    Returns
    -------
    f, zeta : ndarray, shape (k,)
        ``|lambda| / (2 pi)`` [Hz] and ``-Re(lambda) / |lambda|`` of the oscillatory
        eigenvalues with ``zeta < DESIGN_DAMPING_LIMIT``, by ascending ``f``.
    """
    return _lightly_damped(*_oscillatory_modes(model, shafts, kp, kd))


def _oscillatory_modes(
    model: ArmModel, shafts: str, kp: ArrayLike | None, kd: ArrayLike | None
) -> tuple[FloatArray, FloatArray]:
    """Every oscillatory mode ``(f [Hz], zeta)`` of the arm linearised at ``q = 0``."""
    from flexarm.analysis.linearization import linearize

    gains: dict[str, Any] = {"kp": kp, "kd": kd} if shafts == "servo" else {}
    f, zeta = linearize(model, shafts=shafts, **gains).oscillatory_modes()
    return np.asarray(f, dtype=float), np.asarray(zeta, dtype=float)


def _lightly_damped(f: FloatArray, zeta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The modes with ``zeta < DESIGN_DAMPING_LIMIT`` (MODEL.md §7)."""
    keep = zeta < DESIGN_DAMPING_LIMIT
    return f[keep], zeta[keep]


def _shaper(
    model: ArmModel,
    shafts: str,
    kp: ArrayLike | None,
    kd: ArrayLike | None,
    shaper: object,
    shaper_modes: object,
    design_stiffness: object,
    design_frequencies: ArrayLike | None,
    design_damping: ArrayLike | None,
    vtol: float,
) -> Shaper | None:
    designed = (design_stiffness, design_frequencies, design_damping)
    if shaper is None or (isinstance(shaper, str) and shaper.strip().lower() == "none"):
        if any(x is not None for x in designed):
            raise ParameterError(
                "`design_stiffness`, `design_frequencies` and `design_damping` need a "
                "shaper type (`shaper`)"
            )
        return None
    if isinstance(shaper, Shaper):
        if any(x is not None for x in designed):
            raise ParameterError(
                "a given Shaper is used as is: drop `design_stiffness`, "
                "`design_frequencies` and `design_damping`"
            )
        return shaper
    if not isinstance(shaper, str) or shaper.strip().lower() not in SHAPER_TYPES:
        raise ParameterError(
            f"`shaper` must be None, 'none', a Shaper or one of "
            f"{', '.join(SHAPER_TYPES)}; got {shaper!r}"
        )
    kind = shaper.strip().lower()
    if design_frequencies is not None:
        if design_stiffness is not None:
            raise ParameterError(
                "give `design_frequencies` or `design_stiffness`, not both"
            )
        # design_shaper checks what it is given, arrays included
        given: Any = (design_frequencies, design_damping)
        return design_shaper(kind, given[0], given[1], vtol)
    if design_damping is not None:
        raise ParameterError("`design_damping` needs `design_frequencies`")
    if (
        isinstance(shaper_modes, bool)
        or not isinstance(shaper_modes, int | np.integer)
        or shaper_modes < 1
    ):
        raise ParameterError(
            f"`shaper_modes` must be an integer >= 1; got {shaper_modes!r}"
        )
    f_all, z_all = _oscillatory_modes(
        _design_model(model, design_stiffness), shafts, kp, kd
    )
    f, zeta = _lightly_damped(f_all, z_all)
    k = int(shaper_modes)
    if f.size < k:
        # MODEL.md §7: the lowest N with zeta < 0.3; fewer when the arm has fewer
        pairs = zip(f_all, z_all, strict=True)
        found = ", ".join(f"{a:.4g} Hz (zeta {b:.2f})" for a, b in pairs)
        state = (
            f"the design arm under shafts={shafts!r} has {f.size} lightly damped "
            f"(zeta < {DESIGN_DAMPING_LIMIT}, MODEL.md §7) among its oscillatory "
            f"modes [{found or 'none'}]"
        )
        if f.size == 0:
            raise ParameterError(
                f"nothing to shape: {state}; give the design frequencies instead"
            )
        warnings.warn(
            f"{k} design modes asked for, {f.size} shaped: {state}",
            FlexarmWarning,
            stacklevel=3,
        )
    return design_shaper(kind, f[:k].tolist(), zeta[:k].tolist(), vtol)


def _feedforward_table(
    model: ArmModel, reference: MoveProfile | ShapedMove, duration: float
) -> TorqueTable:
    """The rigid feed-forward of the move, tabulated piecewise linear over the run."""
    u_fn = rigid_feedforward(model, reference)
    breaks = np.asarray(reference_data(reference).breaks, dtype=float)
    breaks = np.unique(np.clip(np.concatenate([[0.0], breaks]), 0.0, duration))
    times: list[FloatArray] = []
    values: list[FloatArray] = []
    for a, b in itertools.pairwise(breaks):
        m = max(2, math.ceil((b - a) / FEEDFORWARD_STEP) + 1)
        t = np.linspace(a, b, m)
        eps = 1e-9 * (b - a)
        inner = t.copy()
        inner[0] += eps  # one-sided limits at the breaks (the torque jumps there)
        inner[-1] -= eps
        times.append(t)
        values.append(np.asarray(u_fn(inner), dtype=float).T)
    end = breaks[-1]
    times.append(np.array([end]))
    values.append(np.asarray(u_fn(np.array([end + 1e-9])), dtype=float).T)
    return TorqueTable(
        times=np.concatenate(times),
        values=np.vstack(values),
        description=f"rigid feed-forward of the move (table, {FEEDFORWARD_STEP:g} s)",
    )


def move(
    model: ArmModel,
    *,
    target: ArrayLike,
    move_time: float,
    profile: str = "bang-bang",
    shafts: str = "held",
    kp: ArrayLike | None = None,
    kd: ArrayLike | None = None,
    shaper: Shaper | str | None = None,
    shaper_modes: int = 1,
    design_stiffness: float | str | None = None,
    design_frequencies: ArrayLike | None = None,
    design_damping: ArrayLike | None = None,
    vtol: float = 0.05,
    duration: float | None = None,
    tolerance: float = 1e-3,
    raise_on_failure: bool = True,
    **options: Any,
) -> MoveResult:
    """Simulate a rest-to-rest move of the shafts, shaped or not (MODEL.md §7).

    Parameters
    ----------
    model : ArmModel
        The simulated arm (its damping is used).
    target : array_like, shape (n,)
        Absolute target shaft angles [rad] (the move starts at 0).
    move_time : float
        Duration ``T`` of the unshaped move [s], > 0.
    profile : {"bang-bang", "cycloidal"}
        The move profile.
    shafts : {"held", "servo", "free"}
        The drive: held along the (shaped) reference; a PD servo tracking it (needs
        ``kp``, ``kd``); free shafts moved open loop by the rigid feed-forward torque
        (shaped when a shaper is given).
    kp, kd : array_like of n, optional
        Servo gains [N m/rad, N m s/rad], >= 0 (servo only).
    shaper : None, "none", Shaper or {"zv", "zvd", "zvdd", "ei"}
        No shaping, a given shaper, or a type designed here.
    shaper_modes : int
        How many design modes the shaper covers (convolved), lowest first; fewer
        if the design arm has fewer with ``zeta < 0.3`` (a well-damped servo mode is
        left to the loop, MODEL.md §7; ``MoveResult.shaper`` lists those used).
    design_stiffness : float or "inf", optional
        Design on the arm with this coupling stiffness at every joint [N m/rad]
        (``inf``: the clamped model), rebuilt with the model's damping rule and
        kinematics and its links' mode counts; default the simulated arm.
    design_frequencies, design_damping : array_like, optional
        Design at these undamped frequencies [Hz] and damping ratios [-] instead.
    vtol : float
        Vibration tolerance of an EI shaper [-].
    duration : float, optional
        End of the run [s]; default the end of the shaped reference + 3 s.
    tolerance : float
        Settling band around the target point [m], > 0.
    raise_on_failure : bool
        Raise :class:`~flexarm.exceptions.SimulationError` if the run fails (default);
        if False, return what was computed: a :class:`MoveResult` whose
        ``success`` is False, its metrics over the samples computed (the residual
        vibration NaN if the run stopped before the move's end, no settling time).
    **options
        Further :func:`~flexarm.simulation.simulate` options (``sample_rate``,
        ``rtol``, ``atol``, ``method``, ``max_step``, ``progress``, ...).

    Returns
    -------
    MoveResult

    Raises
    ------
    ParameterError
        Bad arguments (a target of the wrong length, an unknown drive or shaper,
        servo without gains, design options without a shaper type, ...).
    SimulationError
        The run failed (``err.partial`` holds what was computed).
    """
    if not isinstance(model, ArmModel):
        raise ParameterError(f"`model` must be an ArmModel; got {type(model)!r}")
    drive = shafts.strip().lower() if isinstance(shafts, str) else None
    if drive not in MOVE_DRIVES:
        raise ParameterError(
            f"`shafts` must be one of {', '.join(MOVE_DRIVES)}; got {shafts!r}"
        )
    own = sorted(set(options) & set(_OWN))
    if own:
        raise ParameterError(
            f"move() sets {', '.join(own)} itself (a move starts at rest at theta = 0)"
        )
    goal: Any = target  # MoveProfile checks and converts it
    mv = MoveProfile(target=goal, move_time=move_time, profile=profile)
    n = model.n_links
    if mv.n_joints != n:
        raise ParameterError(
            f"`target` must have {n} angles (one per joint); got {mv.n_joints}"
        )
    if drive == "servo" and (kp is None or kd is None):
        raise ParameterError(
            "shafts='servo' needs the gains `kp` [N m/rad] and `kd` [N m s/rad], one "
            "per joint"
        )
    sh = _shaper(
        model, drive, kp, kd, shaper, shaper_modes, design_stiffness,
        design_frequencies, design_damping, vtol,
    )  # fmt: skip
    ref = shaped(mv, sh)
    move_end = float(ref.move_end)
    T = move_end + 3.0 if duration is None else duration
    if drive == "free":
        if kp is not None or kd is not None:
            raise ParameterError("`kp` and `kd` are for shafts='servo' only")
        try:
            T_run = float(T)
        except (TypeError, ValueError) as err:
            raise ParameterError(f"`duration` must be > 0; got {T!r}") from err
        if not T_run > 0.0 or not math.isfinite(T_run):
            raise ParameterError(f"`duration` must be finite and > 0; got {T!r}")
        table = _feedforward_table(model, ref, T_run)
        sol = simulate(
            model, T, shafts="free", torque=table, raise_on_failure=raise_on_failure,
            **options,
        )  # fmt: skip
    else:
        sol = simulate(
            model, T, shafts=drive, theta_ref=reference_data(ref), kp=kp, kd=kd,
            raise_on_failure=raise_on_failure, **options,
        )  # fmt: skip
    theta_ref = np.asarray(ref.theta(sol.t), dtype=float).reshape(n, -1)
    target_xy = tip_target(model, mv.target)
    tip = sol.tip_position
    torque = sol.u if sol.hold_torque is None else sol.u + sol.hold_torque
    reached = sol.t.size > 0 and sol.t[-1] >= move_end
    return MoveResult(
        solution=sol,
        reference=ref,
        theta_ref=theta_ref,
        shafts=drive,
        shaper=sh,
        move_end_s=move_end,
        tip_target=target_xy,
        residual_vibration_m=(
            residual_vibration(sol.t, tip, target_xy, move_end) if reached else math.nan
        ),
        settling_time_s=(
            settling_time(sol.t, tip, target_xy, tolerance) if sol.success else None
        ),
        peak_torque_nm=peak_torque(torque) if sol.t.size else np.full(n, math.nan),
        tolerance_m=float(tolerance),
    )
