"""Which compiled integrator runs a simulation: the methods and ``method="auto"``.

The implicit Radau IIA method (:mod:`flexarm.simulation.radau`) for the stiffness
that the high assumed modes bring, the explicit DOP853
(:mod:`flexarm.simulation.dop853`), or DOP853 on the linear modes propagated exactly
(:mod:`flexarm.simulation.modal`, for held shafts: undamped, or damped at tight
tolerances);
:func:`choose_method` picks one from the linearised spectrum of the arm,
:func:`arm_integrator` compiles (and caches) it around the arm's right-hand side,
or loads the step built ahead of time (:mod:`flexarm._aot`).
"""

from __future__ import annotations

import importlib
import math
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np

from flexarm._aot import Entry, nameable
from flexarm._typing import FloatArray
from flexarm.exceptions import ParameterError
from flexarm.simulation._driver import Integrator

if TYPE_CHECKING:
    from flexarm.simulation.modal import ModalBasis

__all__ = ["METHODS", "arm_integrator", "check_method", "choose_method"]

#: Integration methods of :func:`flexarm.simulation.run` (see
#: :func:`choose_method` for "auto").
METHODS = ("auto", "radau", "dop853", "modal")


def check_method(method: object) -> str:
    """``method`` as one of :data:`METHODS` (case and spaces ignored).

    Raises
    ------
    ParameterError
        Any other value.
    """
    key = str(method).strip().lower() if isinstance(method, str) else None
    if key not in METHODS:
        raise ParameterError(
            f"`method` must be one of {', '.join(METHODS)}; got {method!r}"
        )
    return key


def arm_integrator(
    method: str = "dop853", kernels: Any = None, *, driven: bool = False
) -> Integrator:
    """The compiled, disk-cached integrator ("dop853", "radau", "modal") of the arm.

    ``kernels``: the model's kernel module (``ArmModel.kernels``); default
    :mod:`flexarm.dynamics._entry`, the entry points of every kinematics.
    ``driven``: around the right-hand side with held shafts along a reference and
    servo loops (``_arm_rhs.driven_rhs``, its ``data`` has the drive) instead of the
    plain one.

    Raises
    ------
    ParameterError
        ``"modal"`` with ``driven``: the modal integrator runs free and held shafts
        (without a reference or a servo) only.
    """
    from flexarm.dynamics import _entry

    if method == "modal":
        if driven:
            raise ParameterError(
                "`method='modal'` runs free or held shafts only (no `theta_ref`, "
                "servo or state feedback); use 'dop853' or 'radau'"
            )
        from flexarm.simulation.modal import modal_integrator

        return modal_integrator()  # type: ignore[return-value]

    return _arm_integrator(method, _entry if kernels is None else kernels, driven)


@cache
def _arm_integrator(method: str, kernels: Any, driven: bool) -> Integrator:
    """:func:`arm_integrator` of DOP853 or Radau: its step an
    :class:`~flexarm._aot.Entry`, built ahead of time when there is a build (the
    JIT's :func:`jit_step` else) for a kernel module importable by its name."""
    from flexarm.simulation.dop853 import Dop853Integrator
    from flexarm.simulation.radau import RadauIntegrator

    drive = "driven" if driven else "plain"
    cls: type[Integrator] = RadauIntegrator if method == "radau" else Dop853Integrator
    if not nameable(kernels):
        return cls(jit_step(method, kernels, drive))
    return cls(Entry((__name__, "jit_step", method, kernels.__name__, drive)))


def jit_step(method: str, kernels: Any, drive: str) -> Any:
    """The numba dispatcher of the step of DOP853 or Radau (``method``) around the
    arm's right-hand side of ``kernels`` (a module or its name), ``drive``
    ``"driven"`` (held shafts along a reference, servo loops) or ``"plain"``:
    compiled, or loaded from numba's cache."""
    from flexarm.simulation import _arm_rhs

    if isinstance(kernels, str):
        kernels = importlib.import_module(kernels)
    fns = _arm_rhs.compiled(kernels)
    rhs = fns["driven_rhs" if drive == "driven" else "arm_rhs"]
    deps = fns["depends"]
    if method == "radau":
        from flexarm.simulation.radau import make_radau

        return make_radau(rhs, cache=True, depends=deps)._step
    from flexarm.simulation.dop853 import make_integrator

    return make_integrator(rhs, cache=True, depends=deps)._step


def choose_method(
    model: Any,
    free: np.ndarray,
    q0: FloatArray,
    duration: float,
    rtol: float,
    kp: FloatArray | None = None,
    kd: FloatArray | None = None,
) -> str:
    """The integrator ``method="auto"`` picks: ``"radau"``, ``"dop853"``, ``"modal"``.

    An explicit method must resolve the fastest modes for the whole run (its steps
    are bounded by stability), the implicit Radau IIA only while they are alive
    (above the tolerance), but it costs more per resolved cycle (order 5 against 8).
    So Radau pays when the upper part of the spectrum is damped out early in the run.
    From the eigenvalues ``lambda_k`` of the linearisation about ``q0``
    (``[[0, I], [-M^-1 K, -M^-1 D]]`` on the free coordinates): every mode with
    ``|lambda_k| >= max |lambda| / 4`` must decay by ``1 / rtol`` within a quarter
    of the run, ``-Re(lambda_k) duration > 4 ln(1 / rtol)``. Undamped arms and
    short runs therefore get DOP853, damped arms over longer spans Radau, and so does
    a model whose linearisation is singular or not finite (the run then fails with
    a :class:`~flexarm.exceptions.SimulationError` instead of a traceback here).

    Where DOP853 would run and the linearisation has neither a mode of zero
    frequency (a free shaft: the arm swings as a mechanism, far from linear) nor a
    damping ratio above 1 % (``-Re(lambda) <= 0.01 |lambda|``), the modal
    integrator (:mod:`flexarm.simulation.modal`) takes it: the held, undamped arms,
    whose motion is a near-linear oscillation it propagates exactly (measured:
    ``benchmarks/work_precision.py``, docs/simulation.md). ``simulate`` falls back
    to DOP853 when the shafts follow a reference or a servo.

    Where Radau would run, the arm has no mode of zero frequency, no servo gains are
    given and ``rtol <= 1e-9``, the modal integrator takes it when it can carry the
    damping in its exact flow (the eigenvectors of the damped linearisation are
    well-conditioned, :func:`flexarm.simulation.modal.modal_basis`): at such
    tolerances Radau's order 5 costs more steps than the modal DOP853's order 8
    on the decaying, lightly nonlinear oscillation (measured: held Table 1 arm, the
    paper's damping, rtol 1e-9, 2 s: 3 467 against 11 643 evaluations; at rtol
    1e-8 over 10 s the two are about even, so Radau keeps the default tolerance).

    Parameters
    ----------
    model : ArmModel
        The assembled arm.
    free : ndarray of bool, shape (n_q,)
        The free coordinates (``ArmModel.free_mask``).
    q0 : ndarray, shape (n_q,)
        The state linearised about [rad, m].
    duration : float
        Length of the run [s].
    rtol : float
        Relative tolerance of the run.
    kp, kd : ndarray, shape (n,), optional
        Servo gains [N m/rad, N m s/rad]: the closed loop is linearised (``K +
        diag(kp)``, ``D + diag(kd)`` on the joint rows, MODEL.md §7). A stiff loop
        (massless shafts) then decays within the run and gets Radau.

    Returns
    -------
    str
        ``"radau"``, ``"dop853"`` or ``"modal"``.
    """
    return _choose_with_basis(model, free, q0, duration, rtol, kp, kd)[0]


def _choose_with_basis(
    model: Any,
    free: np.ndarray,
    q0: FloatArray,
    duration: float,
    rtol: float,
    kp: FloatArray | None = None,
    kd: FloatArray | None = None,
) -> tuple[str, ModalBasis | None]:
    """:func:`choose_method`'s method, and the modal basis it built to decide.

    The basis (:func:`flexarm.simulation.modal.modal_basis` of ``free``, ``q0``,
    with the damping in its flow) when it picks ``"modal"`` on a damped arm, else
    None: ``simulate`` hands it to the modal integrator, which would build the same
    basis again.
    """
    idx = np.flatnonzero(free)
    if idx.size == 0:
        return "dop853", None
    A = _linearisation(model, idx, q0, kp, kd)
    if A is None:
        return "dop853", None  # the run itself reports the failure
    lam = np.linalg.eigvals(A)
    w = np.abs(lam)
    w_max = float(w.max())
    if not math.isfinite(w_max) or w_max == 0.0:
        return "dop853", None
    decay = -lam.real[w >= 0.25 * w_max] * float(duration)
    rigid = bool((w <= 1e-9 * w_max).any())
    if (decay > 4.0 * math.log(1.0 / rtol)).all():
        tight = rtol <= _MODAL_DAMPED_RTOL and kp is None and kd is None
        if tight and not rigid:
            basis = _damped_flow(model, free, q0)
            if basis is not None:
                return "modal", basis
        return "radau", None
    light = bool((-lam.real <= 0.01 * w).all())
    return ("modal" if light and not rigid else "dop853"), None


def _linearisation(
    model: Any,
    idx: np.ndarray,
    q0: FloatArray,
    kp: FloatArray | None,
    kd: FloatArray | None,
) -> FloatArray | None:
    """``[[0, I], [-M^-1 K, -M^-1 D]]`` (2 nf, 2 nf) on the free coordinates ``idx``
    (nf,) about ``q0``, the servo gains added to the joint rows of ``K``, ``D``
    (MODEL.md §7); None if ``M_ff`` is singular or the matrix is not finite."""
    p = model.kernel_params
    n = model.n_links
    M = _mass_matrix(model, np.asarray(q0, dtype=float), idx)
    n_f = idx.size
    # the free entries of the diagonals (new arrays: kp, kd go in)
    stiff = p.stiffness_diag[idx]
    damp = p.damping_diag[idx]
    joints = idx < n
    if kp is not None:
        stiff[joints] += np.broadcast_to(np.asarray(kp, dtype=float), n)[idx[joints]]
    if kd is not None:
        damp[joints] += np.broadcast_to(np.asarray(kd, dtype=float), n)[idx[joints]]
    A = np.zeros((2 * n_f, 2 * n_f))
    A[:n_f, n_f:] = np.eye(n_f)
    try:
        with np.errstate(all="ignore"):
            # K and D are diagonal (MODEL.md §4): M_ff^-1 K_ff scales the columns
            inv = np.linalg.inv(M)
            A[n_f:, :n_f] = -inv * stiff
            A[n_f:, n_f:] = -inv * damp
    except np.linalg.LinAlgError:
        return None
    return A if np.isfinite(A).all() else None


#: ``method="auto"`` takes the modal integrator with the damping in its flow instead
#: of Radau at this ``rtol`` and below (:func:`choose_method`; measured on the
#: Table 1 arm held with the paper's damping, 2 s and 10 s: at rtol 1e-9 modal 3 467
#: evaluations against Radau's 11 643 over 2 s, at 1e-8 over 10 s about even).
_MODAL_DAMPED_RTOL = 1e-9


def _damped_flow(model: Any, free: np.ndarray, q0: FloatArray) -> ModalBasis | None:
    """The modal basis of the run if it carries the arm's damping in its exact flow
    (:func:`flexarm.simulation.modal.modal_basis`: well-conditioned eigenvectors),
    else None."""
    from flexarm.simulation.modal import modal_basis

    basis = modal_basis(model.kernel_params, free, q0, model.n_links)
    return basis if basis.damped else None


def _mass_matrix(
    model: Any, q: FloatArray, rows: np.ndarray | None = None
) -> FloatArray:
    """``M(q)`` (N, N) of ``model``, or its block ``M(q)[rows][:, rows]``, from the
    run's kinetic-energy kernel
    (:func:`flexarm.simulation._arm_rhs.energy_mass_matrix`)."""
    from flexarm.simulation._arm_rhs import energy_mass_matrix

    return energy_mass_matrix(q, model.kernel_params, model.kernels, rows)
