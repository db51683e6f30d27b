"""Many simulations in one call, on all cores: :func:`simulate_many`.

A batch is a list of :class:`SimulationCase` — what differs from run to run (initial
state, joint stiffness, servo gains, inputs, duration) — over settings common to all
(``**common``: any keyword of :func:`~flexarm.simulation.run.simulate`). Each case
is exactly the run ``simulate(model, **common, **case)`` would be: same code, same
steps, same samples (test). The runs go to a pool of threads: the compiled
integrators and the per-sample kernels release the GIL while they run (numba
``nogil``, :mod:`flexarm.simulation._jit`), so the integrations proceed in parallel
while the short Python parts (argument checks, the choice of method, the tables of a
:class:`~flexarm.simulation.solution.Solution`) take turns. Measured against a
process pool and a loop of single runs in ``benchmarks/bench_batch.py``
(docs/simulation.md, "Batches").

A sweep hands its grid points over as cases (:attr:`SimulationCase.model`, a
point's assembled model, or :attr:`SimulationCase.stiffness`) and gets back one
:class:`Solution` per case or, with ``metric``, one value per case (the Solution is
dropped as soon as the metric is taken, so a large batch holds only the metrics).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, fields
from typing import Any

from flexarm._typing import ArrayLike
from flexarm.exceptions import ParameterError, SimulationError
from flexarm.simulation.run import simulate
from flexarm.simulation.solution import Solution

__all__ = ["SimulationCase", "simulate_many"]


@dataclass(frozen=True, kw_only=True, eq=False)
class SimulationCase:
    """One run of a batch: what it changes from the batch's common settings.

    Every field left ``None`` takes the batch's value (the ``**common`` keywords of
    :func:`simulate_many`, else :func:`~flexarm.simulation.run.simulate`'s
    default).

    Attributes
    ----------
    duration : float, optional
        End time [s] (the batch's ``duration`` if not given).
    q0, qd0 : array_like, shape (n_q,), optional
        Initial coordinates [rad, m] and rates [rad/s, m/s].
    scenario : str, optional
        Named initial state (``"paper"``, ``"rest"``).
    torque, feedforward : torque spec, optional
        Joint torques [N m] (any form :func:`simulate` takes), feed-forward of a
        servo.
    shafts : str or sequence of bool, optional
        ``"free"``, ``"held"``, ``"servo"`` or held per joint.
    theta_ref : optional
        Reference of held and servoed shafts (:func:`simulate`).
    kp, kd : array_like of n, or float, optional
        Servo gains [N m/rad], [N m s/rad].
    state_feedback : optional
        A linear state feedback (:func:`simulate`).
    stiffness : float or sequence of n floats, optional
        Coupling stiffness sigma [N m/rad] of every joint (one value) or of each
        joint: the run uses the batch model's arm with these stiffnesses,
        re-assembled with the model's damping and kinematics (once per distinct
        value in a batch). Not with ``model``.
    model : ArmModel, optional
        The model of this run instead of the batch's (e.g. a sweep point's).
    label : str
        A name for messages (default ``"case <index>"``).
    options : mapping
        Any other keyword of :func:`simulate` for this run (``rtol``, ``method``,
        ``sample_rate``, ...).
    """

    duration: float | None = None
    q0: ArrayLike | None = None
    qd0: ArrayLike | None = None
    scenario: str | None = None
    torque: object = None
    feedforward: object = None
    shafts: str | Sequence[bool] | None = None
    theta_ref: object = None
    kp: ArrayLike | None = None
    kd: ArrayLike | None = None
    state_feedback: object = None
    stiffness: float | Sequence[float] | None = None
    model: Any = None
    label: str = ""
    options: Mapping[str, Any] = field(default_factory=dict)

    def keywords(self) -> dict[str, Any]:
        """The :func:`simulate` keywords this case sets (the fields given, then
        ``options``)."""
        skip = {"stiffness", "model", "label", "options"}
        out = {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if f.name not in skip and getattr(self, f.name) is not None
        }
        return {**out, **dict(self.options)}


def _stiffness_key(value: float | Sequence[float]) -> tuple[float, ...] | float:
    if isinstance(value, str | int | float):
        return float(value)
    return tuple(float(v) for v in value)


class _Models:
    """The batch's models by stiffness, assembled once each (thread-safe)."""

    def __init__(self, base: Any) -> None:
        self.base = base
        self._cache: dict[Any, Any] = {}
        self._lock = threading.Lock()

    def get(self, stiffness: float | Sequence[float]) -> Any:
        from flexarm.dynamics.assemble import assemble_model

        key = _stiffness_key(stiffness)
        with self._lock:
            if key not in self._cache:
                arm = self.base.arm
                if isinstance(key, float):
                    arm = arm.with_stiffness(key)
                else:
                    if len(key) != arm.n_links:
                        raise ParameterError(
                            f"`stiffness` must be one value or {arm.n_links} (one "
                            f"per joint); got {len(key)}"
                        )
                    for i, s in enumerate(key):
                        arm = arm.with_joint(i, stiffness=s)
                self._cache[key] = assemble_model(
                    arm,
                    damping=self.base.damping,
                    kinematics=self.base.kinematics,
                    basis=self.base.basis,
                    shafts=self.base.basis_shafts,
                )
            return self._cache[key]


def default_workers() -> int:
    """Threads of a batch: the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def simulate_many(
    model: Any,
    cases: Sequence[SimulationCase | Mapping[str, Any]],
    *,
    workers: int | None = None,
    metric: Callable[[Solution], Any] | None = None,
    raise_on_failure: bool = True,
    **common: Any,
) -> list[Any]:
    """Run many simulations of ``model`` at once, on all cores.

    Case ``i`` is ``simulate(case_model, **common, **case.keywords())``: the same
    :class:`Solution` a single call gives (same steps, same samples).

    Parameters
    ----------
    model : ArmModel
        The model of every case without its own ``model`` or ``stiffness``.
    cases : sequence of SimulationCase or mapping
        The runs; a mapping is the keywords of a :class:`SimulationCase`.
    workers : int, optional
        Threads; default the cores available (:func:`default_workers`), 1 runs
        the cases one after another in this thread.
    metric : callable, optional
        ``metric(solution)`` of each run, computed as soon as it ends; the result is
        then these values and the Solutions are not kept.
    raise_on_failure : bool
        A failed run raises :class:`SimulationError` naming its case (default);
        else its partial Solution (``success`` False) is returned in its place
        (and given to ``metric``).
    **common
        Keywords of :func:`simulate` for every case (``duration``, ``shafts``,
        ``rtol``, ``sample_rate``, ...); a case's own fields take precedence.

    Returns
    -------
    list
        One :class:`Solution` (or ``metric`` value) per case, in the order of
        ``cases``.

    Raises
    ------
    ParameterError
        A bad case or common keyword (the message starts with the case's label).
    SimulationError
        A run that failed, with ``raise_on_failure``; ``err.partial`` is its
        partial Solution.
    """
    from flexarm.dynamics.model import ArmModel

    if not isinstance(model, ArmModel):
        raise ParameterError(
            "`model` must be an ArmModel (flexarm.assemble_model); got "
            f"{type(model).__name__}"
        )
    for bad in ("out", "progress"):
        if common.get(bad):
            raise ParameterError(
                f"`{bad}` is not for simulate_many (runs in parallel); use `metric` "
                "or write each Solution afterwards"
            )
    todo = [_as_case(c, i) for i, c in enumerate(cases)]
    n_workers = default_workers() if workers is None else int(workers)
    if n_workers < 1:
        raise ParameterError(f"`workers` must be >= 1; got {workers!r}")
    models = _Models(model)

    def one(index: int) -> Any:
        case = todo[index]
        name = case.label or f"case {index}"
        try:
            if case.model is not None and case.stiffness is not None:
                raise ParameterError("give a case `model` or `stiffness`, not both")
            the_model = case.model
            if the_model is None:
                the_model = (
                    model if case.stiffness is None else models.get(case.stiffness)
                )
            kwargs = {**common, **case.keywords()}
            if "duration" not in kwargs:
                raise ParameterError("`duration` must be given (batch or case)")
            duration = kwargs.pop("duration")
            kwargs["raise_on_failure"] = raise_on_failure
            sol = simulate(the_model, duration, **kwargs)
        except ParameterError as err:
            raise ParameterError(f"{name}: {err}") from err
        except SimulationError as err:
            raise SimulationError(f"{name}: {err}", partial=err.partial) from err
        return sol if metric is None else metric(sol)

    if n_workers == 1 or len(todo) <= 1:
        return [one(i) for i in range(len(todo))]
    with ThreadPoolExecutor(max_workers=min(n_workers, len(todo))) as pool:
        return list(pool.map(one, range(len(todo))))


def _as_case(case: SimulationCase | Mapping[str, Any], index: int) -> SimulationCase:
    if isinstance(case, SimulationCase):
        return case
    if isinstance(case, Mapping):
        names = {f.name for f in fields(SimulationCase)}
        unknown = [k for k in case if k not in names]
        if unknown:
            raise ParameterError(
                f"case {index}: unknown field(s) {', '.join(map(str, unknown))}; a "
                f"case has {', '.join(sorted(names))} (other simulate keywords go "
                "in `options`)"
            )
        return SimulationCase(**case)
    raise ParameterError(
        f"case {index} must be a SimulationCase or a mapping; got {type(case).__name__}"
    )
