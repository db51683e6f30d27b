"""Identification: the coupling stiffness (and the damping) from measurements.

:func:`identify` fits arm parameters (key paths) and the modal damping ratio to
measured whole-arm frequencies or to a measured time response by bounded least
squares (:func:`scipy.optimize.least_squares`, ``trf``, on the bounded variables of
:mod:`flexarm.identify.parameters`), then reports for each parameter an estimate, a
standard deviation and a 95 % interval (:mod:`flexarm.identify.uncertainty`) — or a
plain statement that the data cannot determine it:

* a coupling whose interval reaches ``sigma = inf`` (far stiffer than the link's
  ``EI / l``, it stops moving the frequencies): a *lower bound*, not a number;
* a coupling behind a free massless shaft (MODEL.md §5): not identifiable at all,
  not fitted (its spring carries no torque);
* a parameter the data do not depend on (a zero Jacobian column): not identifiable.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import chi2

from flexarm._typing import ArrayLike, FloatArray
from flexarm.analysis.linearization import SHAFT_DRIVES
from flexarm.description import ArmDescription
from flexarm.dynamics.assemble import DampingSpec, parse_damping
from flexarm.exceptions import ParameterError
from flexarm.identify.forward import (
    FrequencyModel,
    ResponseModel,
    initial_state,
    not_identifiable_by_physics,
)
from flexarm.identify.measurements import (
    FrequencyMeasurement,
    ResponseMeasurement,
    read_frequencies,
    read_response,
)
from flexarm.identify.parameters import FitParameter, parse_fit
from flexarm.identify.result import IdentificationResult, ParameterEstimate
from flexarm.identify.uncertainty import (
    Interval,
    jacobian,
    noise_model,
    null_columns,
    profile_interval,
)

__all__ = ["identify"]

#: Starting values of the stiffness variable ``u = s / (1 + s)`` tried before the fit.
_U_STARTS = (0.05, 0.2, 0.5, 0.8, 0.95, 0.995)


def _measurement(data: object, kind: str, signal: str | None) -> Any:
    if kind == "frequencies":
        if isinstance(data, FrequencyMeasurement):
            return data
        if isinstance(data, str | Path):
            return read_frequencies(data)
        raise ParameterError(
            "`frequencies` must be a FrequencyMeasurement or a CSV path"
        )
    if isinstance(data, ResponseMeasurement):
        if signal is not None and signal != data.signal:
            raise ParameterError(
                f"`signal` {signal!r} is not the measurement's ({data.signal!r})"
            )
        return data
    if isinstance(data, str | Path):
        return read_response(data, signal)
    raise ParameterError("`response` must be a ResponseMeasurement or a CSV path")


def _modes_label(arm: ArmDescription) -> int | tuple[int, ...]:
    m = arm.modes_per_link
    return m[0] if len(set(m)) == 1 else m


def identify(
    arm: ArmDescription,
    fit: str | Sequence[str],
    *,
    frequencies: FrequencyMeasurement | str | Path | None = None,
    response: ResponseMeasurement | str | Path | None = None,
    shafts: str = "held",
    kp: ArrayLike | None = None,
    kd: ArrayLike | None = None,
    scenario: str | None = None,
    initial: tuple[ArrayLike, ArrayLike | None] | None = None,
    signal: str | None = None,
    modes: int | None = None,
    damping: DampingSpec = "paper",
    method: str = "auto",
    progress: Callable[[str], object] | None = None,
) -> IdentificationResult:
    """Fit arm parameters to measured frequencies or a measured response.

    Parameters
    ----------
    arm : ArmDescription
        The arm; its values start the fit and stay for every parameter not fitted.
    fit : str or sequence of str
        Key paths (``"joints.*.stiffness"``, ``"joints.2.stiffness"``, any
        non-negative float key of :mod:`flexarm.io.key_paths`) and
        ``"damping:modal"`` (the modal damping ratio; responses only).
    frequencies : FrequencyMeasurement or path, optional
        Measured whole-arm frequencies (CSV ``mode,frequency_hz[,std_hz]``): mode
        1 is the lowest non-zero one.
    response : ResponseMeasurement or path, optional
        A measured time response (CSV ``t`` and a ``flexarm simulate`` column).
        Exactly one of ``frequencies`` and ``response``.
    shafts : {"held", "free", "servo"}, default "held"
        The drive during the measurement (MODEL.md §5, §7).
    kp, kd : array_like, optional
        Servo gains [N m/rad, N m s/rad], one per joint (``shafts="servo"``).
    scenario : {"paper"}, optional
        Response: the release of the paper's static deflection (the default).
    initial : (q0, qd0), optional
        Response: a fixed initial state instead, each (n_q,) [rad, m; rad/s, m/s].
    signal : str, optional
        Response: the column fitted (default: the file's only signal, or tip_y).
    modes : int, optional
        Assumed modes per link of the model (default: the arm's).
    damping : str or tuple, default "paper"
        The model's damping where it is not fitted (responses, servo frequencies).
    method : str, default "auto"
        Response: the integrator.
    progress : callable, optional
        Called with a short message before each model evaluation (the CLI draws
        it as a one-line progress on a terminal).

    Returns
    -------
    IdentificationResult

    Raises
    ------
    ParameterError
        Bad input: an unknown key path, a bad measurement, more parameters than
        data, damping from frequencies, too few model modes, a bad drive.

    Examples
    --------
    >>> from flexarm.io.preset_arms import tekweme_two_link
    >>> from flexarm.identify import frequency_measurement
    >>> meas = frequency_measurement([1, 2, 3], [1.0325, 5.1071, 25.4121],
    ...                              [0.001, 0.001, 0.01])
    >>> res = identify(tekweme_two_link(), "joints.*.stiffness", frequencies=meas)
    >>> est = res["joints.*.stiffness"]
    >>> est.identifiable, round(est.estimate), est.ci95[0] < 300 < est.ci95[1]
    (True, 300, True)
    """
    if not isinstance(arm, ArmDescription):
        raise ParameterError("`arm` must be an ArmDescription (see load_arm)")
    if (frequencies is None) == (response is None):
        raise ParameterError("give exactly one of `frequencies` and `response`")
    if shafts not in SHAFT_DRIVES:
        raise ParameterError(f"`shafts` must be one of {SHAFT_DRIVES}; got {shafts!r}")
    parse_damping(damping)
    if modes is not None:
        arm = arm.with_modes(modes)
    kind = "frequencies" if frequencies is not None else "response"
    if kind == "frequencies" and (
        scenario is not None or initial is not None or signal is not None
    ):
        raise ParameterError(
            "`scenario`, `initial` and `signal` are for a response fit (`response`)"
        )
    if scenario is not None and initial is not None:
        raise ParameterError("give `scenario` or `initial`, not both")
    if scenario is not None and scenario != "paper":
        raise ParameterError(f"`scenario` must be 'paper'; got {scenario!r}")
    meas = _measurement(
        frequencies if kind == "frequencies" else response, kind, signal
    )
    params = parse_fit(fit, arm, damping)
    m, p = len(meas), len(params)
    if p > m:
        raise ParameterError(
            f"more parameters than data: {p} parameters "
            f"({', '.join(x.name for x in params)}) "
            f"from {m} measured value{'s' if m != 1 else ''}"
        )
    if kind == "frequencies" and any(x.kind == "damping" for x in params):
        raise ParameterError(
            "`damping:modal` cannot be fitted to frequencies: natural frequencies do "
            "not determine the damping; fit it to a response (`--response`)"
        )
    if shafts == "servo":
        from flexarm import _validate as v

        kp = v.servo_gains("kp", kp, arm.n_links)
        kd = v.servo_gains("kd", kd, arm.n_links)
    elif kp is not None or kd is not None:
        raise ParameterError("`kp` and `kd` are for shafts='servo' only")

    physics = {x.name: not_identifiable_by_physics(x, arm, shafts) for x in params}
    free = [i for i, x in enumerate(params) if physics[x.name] is None]
    start = np.array([x.initial for x in params], dtype=float)

    reference = [x.scale if x.kind == "stiffness" else x.initial for x in params]
    forward: Any
    drive: dict[str, Any] = {"shafts": shafts, "kp": kp, "kd": kd, "damping": damping}
    if kind == "frequencies":
        forward = FrequencyModel(arm, params, meas, **drive, reference=reference)
        y = meas.frequency_hz
        w = meas.std_hz
        unit = "Hz"
    else:
        init = None
        if initial is not None:
            from flexarm.dynamics.assemble import assemble_model

            q0, qd0 = initial
            init = initial_state(assemble_model(arm, damping="none"), q0, qd0)
        forward = ResponseModel(
            arm,
            params,
            meas,
            **drive,
            scenario=None if init is not None else "paper",
            initial=init,
            method=method,
        )
        y = meas.values
        w = None
        unit = _signal_unit(forward, start, meas.signal)
    weights = np.ones(m) if w is None else np.asarray(w, dtype=float)

    def values_of(x: FloatArray) -> list[float]:
        vals = list(start)
        for j, i in enumerate(free):
            vals[i] = params[i].to_value(float(x[j]))
        return vals

    evaluations = 0

    def residuals(x: FloatArray) -> FloatArray:
        nonlocal evaluations
        evaluations += 1
        if progress is not None:
            progress(f"model evaluation {evaluations}")
        return (forward(values_of(x)) - y) / weights

    def cost(x: FloatArray) -> float:
        r = residuals(x)
        return float(r @ r)

    lo = np.array([params[i].bounds[0] for i in free])
    hi = np.array([params[i].bounds[1] for i in free])
    x0 = np.array([params[i].to_internal(start[i]) for i in free])
    success, message, x_hat = True, "nothing to fit", x0
    if free:
        x0 = _starting_point(params, free, x0, cost)
        step = 1e-5 if kind == "frequencies" else 1e-4
        sol = least_squares(
            residuals,
            x0,
            bounds=(lo, hi),
            method="trf",
            jac="3-point",
            diff_step=step,
            x_scale=1.0,
            xtol=1e-12,
            ftol=1e-14,
            gtol=1e-12,
            max_nfev=200,
        )
        x_hat, success, message = sol.x, bool(sol.success), str(sol.message)
    r_hat = residuals(x_hat)
    cost_hat = float(r_hat @ r_hat)
    fitted = forward(values_of(x_hat))
    n_fit = len(free)
    noise = noise_model(w is not None, cost_hat, m, n_fit)

    estimates: dict[str, ParameterEstimate] = {}
    if free:
        step = 1e-6 if kind == "frequencies" else 1e-4
        J = jacobian(residuals, x_hat, (lo, hi), step, r_hat)
        null = null_columns(J, float(np.linalg.norm(y / weights)))
        keep = np.flatnonzero(~null)
        cov = np.full((n_fit, n_fit), np.nan)
        if keep.size and math.isfinite(noise.variance):
            A = J[:, keep].T @ J[:, keep]
            cov[np.ix_(keep, keep)] = np.linalg.pinv(A) * noise.variance
        for j, i in enumerate(free):
            estimates[params[i].name] = _estimate(
                params[i],
                j,
                x_hat,
                cov,
                bool(null[j]),
                noise,
                cost,
                residuals,
                (lo, hi),
                cost_hat,
            )
    out: dict[str, ParameterEstimate] = {}
    for x in params:
        if (why := physics[x.name]) is not None:
            out[x.name] = _unidentified(x, "physics", why)
        else:
            out[x.name] = estimates[x.name]
    p_value, fit_note = None, None
    if w is not None and m - n_fit > 0:
        p_value = float(chi2.sf(cost_hat, m - n_fit))
        if p_value < 1e-3:
            fit_note = (
                f"the residual is far larger than the stated std (chi-square "
                f"{cost_hat:.4g} on {m - n_fit} degrees of freedom, "
                f"p = {p_value:.2g}): "
                "the std or the model (modes, drive) does not explain the data, and "
                "the intervals, not rescaled by the residual, are too narrow"
            )
    return IdentificationResult(
        parameters=out,
        kind=kind,
        x=meas.modes.astype(float) if kind == "frequencies" else meas.t,
        measured=np.asarray(y, dtype=float),
        fitted=np.asarray(fitted, dtype=float),
        std=None if w is None else np.asarray(w, dtype=float),
        residuals=np.asarray(y - fitted, dtype=float),
        cost=cost_hat,
        dof=m - n_fit,
        noise_std=None
        if w is not None or not math.isfinite(noise.variance)
        else math.sqrt(noise.variance),
        modes=_modes_label(arm),
        shafts=shafts,
        signal=None if kind == "frequencies" else meas.signal,
        unit=unit,
        nfev=forward.cache.evaluations,
        success=success,
        message=message,
        arm_name=arm.name,
        p_value=p_value,
        fit_note=fit_note,
        settings={
            "fit": [x.name for x in params],
            "damping": damping if isinstance(damping, str) else list(damping),
            "scenario": None
            if kind == "frequencies"
            else ("initial" if initial is not None else "paper"),
            "source": meas.source,
        },
    )


def _signal_unit(forward: ResponseModel, values: FloatArray, signal: str) -> str:
    sol = forward.solution(list(values))
    columns = sol.columns()
    if signal not in columns:
        raise ParameterError(
            f"`signal` {signal!r} is not an output of `flexarm simulate`; the columns "
            f"are {', '.join(c for c in columns if c != 't')}"
        )
    return str(columns[signal][1])


def _starting_point(
    params: Sequence[FitParameter],
    free: Sequence[int],
    x0: FloatArray,
    cost: Any,
) -> FloatArray:
    """The best of the initial values and a scan of every stiffness at once over
    :data:`_U_STARTS` (a local optimiser needs a start on the right slope)."""
    stiff = [j for j, i in enumerate(free) if params[i].kind == "stiffness"]
    start = x0.copy()
    for j in stiff:  # away from the exact limits (where the slope is one-sided)
        start[j] = min(max(start[j], _U_STARTS[0]), _U_STARTS[-1])
    best, best_cost = start, cost(start)
    for u in _U_STARTS if stiff else ():
        x = start.copy()
        x[stiff] = u
        c = cost(x)
        if c < best_cost:
            best, best_cost = x, c
    return best


def _unidentified(param: FitParameter, method: str, note: str) -> ParameterEstimate:
    """No estimate: the interval is all of ``param``'s values (``method`` says why)."""
    return ParameterEstimate(
        name=param.name,
        unit=param.unit,
        estimate=None,
        std=None,
        ci95=param.value_bounds,
        identifiable=False,
        method=method,
        note=note,
    )


def _estimate(
    param: FitParameter,
    j: int,
    x_hat: FloatArray,
    cov: FloatArray,
    null: bool,
    noise: Any,
    cost: Any,
    residuals: Any,
    bounds: tuple[FloatArray, FloatArray],
    cost_hat: float,
) -> ParameterEstimate:
    """The estimate, std and 95 % interval of free parameter ``j`` (internal x)."""
    x = float(x_hat[j])
    value = param.to_value(x)
    base: dict[str, Any] = {"name": param.name, "unit": param.unit}
    if null:
        return _unidentified(
            param,
            "no-effect",
            "not identifiable: the data do not depend on this parameter "
            "(its Jacobian column is zero)",
        )
    sd = math.sqrt(cov[j, j]) if math.isfinite(cov[j, j]) and cov[j, j] >= 0 else None
    if sd is None:
        return ParameterEstimate(
            **base,
            estimate=value,
            std=None,
            ci95=None,
            identifiable=True,
            method="none",
            note="no interval: as many parameters as data and no std given, so no "
            "residual is left to estimate the noise (give std_hz or more data)",
        )
    lo_b, hi_b = float(bounds[0][j]), float(bounds[1][j])
    q = noise.quantile
    w_lo, w_hi = x - q * sd, x + q * sd
    if w_lo > lo_b and w_hi < hi_b:  # the Jacobian's interval, inside the bounds
        return ParameterEstimate(
            **base,
            estimate=value,
            std=sd * param.derivative(x),
            ci95=(param.to_value(w_lo), param.to_value(w_hi)),
            identifiable=True,
            method="jacobian",
        )
    iv: Interval = profile_interval(
        cost, x_hat, j, bounds, noise.threshold, cost_hat, residuals
    )
    lo_v = param.value_bounds[0] if iv.lo_open else param.to_value(iv.lo)
    hi_v = param.value_bounds[1] if iv.hi_open else param.to_value(iv.hi)
    stiff = param.kind == "stiffness"
    estimate: float | None = value
    std: float | None = None
    note: str | None = None
    if iv.hi_open and iv.lo_open:
        estimate = None
        note = (
            "not identifiable: every value from 0 to inf fits the data within "
            "the 95 % threshold of the cost"
        )
    elif iv.hi_open:
        what = (
            f"a lower bound, not a number: the coupling is stiff (above "
            f"{lo_v:.4g} N m/rad at 95 %, the link's EI/l is "
            f"{param.scale:.4g} N m/rad) "
            "and the data cannot tell it from a clamp (sigma = inf)"
            if stiff
            else f"a lower bound only: the data do not exclude {param.name} = inf"
        )
        estimate, note = lo_v, f"not identifiable: {what}"
    else:
        if lo_b < x < hi_b:  # interior: the Jacobian's std stands
            std = sd * param.derivative(x)
        if iv.lo_open:
            note = (
                f"one-sided at 0: the data do not exclude {param.name} = 0"
                + (" (a hinge)" if stiff else "")
                + f"; an upper bound {hi_v:.4g} {param.unit} at 95 %"
            )
    # an interval open above is no estimate (identifiable only if it closes)
    return ParameterEstimate(
        **base,
        estimate=estimate,
        std=std,
        ci95=(lo_v, hi_v),
        identifiable=not iv.hi_open,
        method="profile",
        note=note,
    )
