"""The result of an identification: estimates, intervals, residuals, JSON."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from flexarm._typing import FloatArray

__all__ = ["IdentificationResult", "ParameterEstimate", "format_value"]


def _json_number(x: float | None) -> float | str | None:
    """A float for JSON: ``"inf"`` for an infinite value, None for None/NaN."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return None
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return float(x)


@dataclass(frozen=True, kw_only=True)
class ParameterEstimate:
    """The estimate of one fit parameter.

    Attributes
    ----------
    name : str
        Key path or ``"damping:modal"``.
    unit : str
        SI unit of the value.
    estimate : float or None
        The fitted value; for a parameter the data bound from one side only (a
        stiff coupling), the lower bound of its 95 % interval; None when the data
        do not determine it at all.
    std : float or None
        Standard deviation of the estimate (delta method from the Jacobian
        covariance); None where the interval is not two-sided or no noise estimate
        exists.
    ci95 : (float, float) or None
        The 95 % interval [lo, hi] in ``unit`` (``inf`` for an open upper end).
    identifiable : bool
        Whether the data determine a finite value with a two-sided interval.
    method : str
        How the interval was found: ``"jacobian"``, ``"profile"`` (the cost's
        profile), ``"physics"`` (not identifiable by the model's physics),
        ``"no-effect"`` (the data do not depend on it), ``"none"``.
    note : str or None
        A plain statement of what the data can and cannot tell.
    """

    name: str
    unit: str
    estimate: float | None
    std: float | None
    ci95: tuple[float, float] | None
    identifiable: bool
    method: str
    note: str | None = None

    def to_json(self) -> dict[str, Any]:
        """The JSON object of this estimate (estimate, std, ci95, identifiable...)."""
        out: dict[str, Any] = {
            "estimate": _json_number(self.estimate),
            "std": _json_number(self.std),
            "ci95": None
            if self.ci95 is None
            else [_json_number(self.ci95[0]), _json_number(self.ci95[1])],
            "identifiable": bool(self.identifiable),
            "unit": self.unit,
            "method": self.method,
        }
        if self.note:
            out["note"] = self.note
        return out


@dataclass(frozen=True, kw_only=True, eq=False)
class IdentificationResult:
    """What :func:`flexarm.identify.identify` found.

    Attributes
    ----------
    parameters : dict of str to ParameterEstimate
        By name, in the order of the fit.
    kind : str
        ``"frequencies"`` or ``"response"``.
    x : ndarray, shape (m,)
        The abscissa of the data: mode numbers, or times [s].
    measured, fitted : ndarray, shape (m,)
        The data and the model at the estimate (Hz, or the signal's unit).
    std : ndarray, shape (m,), or None
        The data's standard deviations, if given.
    residuals : ndarray, shape (m,)
        ``measured - fitted``.
    cost : float
        ``sum ((measured - fitted) / std)^2`` (chi-square) with ``std``; else
        ``sum (measured - fitted)^2`` [unit^2].
    dof : int
        ``m - p``, data minus fitted parameters.
    noise_std : float or None
        The residual's standard deviation ``sqrt(cost / (m - p))`` [unit] without
        ``std``; None with it (or with m = p).
    modes : int or tuple of int
        Assumed modes per link of the model (one number when every link keeps the
        same).
    shafts : str
        The drive of the measurement.
    signal : str or None
        The fitted signal (response fits).
    unit : str
        Unit of the data.
    nfev : int
        Model evaluations of the fit (cached evaluations not counted).
    success : bool
        Whether the optimiser converged.
    message : str
        The optimiser's message.
    arm_name : str
        The arm's name.
    p_value : float or None
        With ``std``: the chi-square probability of a cost this large or larger
        (``dof`` degrees of freedom) if the model were right and the std true.
    fit_note : str or None
        A warning when that probability is below 0.001: the stated std, or the
        model (too few modes, a wrong drive), does not explain the data, and the
        interval (not rescaled) is then too narrow.
    """

    parameters: dict[str, ParameterEstimate]
    kind: str
    x: FloatArray
    measured: FloatArray
    fitted: FloatArray
    std: FloatArray | None
    residuals: FloatArray
    cost: float
    dof: int
    noise_std: float | None
    modes: int | tuple[int, ...]
    shafts: str
    signal: str | None
    unit: str
    nfev: int
    success: bool
    message: str
    arm_name: str = ""
    p_value: float | None = None
    fit_note: str | None = None
    settings: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> ParameterEstimate:
        return self.parameters[name]

    def to_json(self) -> dict[str, Any]:
        """The JSON object of ``flexarm identify --json`` (issue 12 contract).

        ``{"parameters": {name: {"estimate", "std", "ci95": [lo, hi],
        "identifiable", ...}}, "residuals": [...], "cost": .., "modes": K}``, with
        ``"inf"`` for an infinite estimate or bound, and beside them ``kind``,
        ``shafts``, ``measured``, ``fitted``, ``dof``, ``noise_std``, ``weighted``.
        """
        modes = self.modes if isinstance(self.modes, int) else list(self.modes)
        out: dict[str, Any] = {
            "parameters": {k: p.to_json() for k, p in self.parameters.items()},
            "residuals": [float(r) for r in self.residuals],
            "cost": float(self.cost),
            "modes": modes,
            "kind": self.kind,
            "shafts": self.shafts,
            "unit": self.unit,
            "weighted": self.std is not None,
            "dof": int(self.dof),
            "noise_std": _json_number(self.noise_std),
            "measured": [float(v) for v in self.measured],
            "fitted": [float(v) for v in self.fitted],
            "success": bool(self.success),
            "p_value": _json_number(self.p_value),
        }
        if self.fit_note:
            out["fit_note"] = self.fit_note
        if self.kind == "frequencies":
            out["mode"] = [int(k) for k in self.x]
        else:
            out["signal"] = self.signal
        return out

    def to_json_text(self) -> str:
        """:meth:`to_json` as one line of JSON (no NaN)."""
        return json.dumps(self.to_json(), allow_nan=False)

    def summary(self) -> str:
        """A plain-text table of the estimates and the fit."""
        lines = [
            f"identification of {self.arm_name or 'the arm'} from "
            f"{'whole-arm frequencies' if self.kind == 'frequencies' else self.signal}"
            f" (shafts {self.shafts}, {self.modes} modes per link)",
            f"{'parameter':<22} {'estimate':>12} {'std':>11} {'95 % interval':>27}",
        ]
        for p in self.parameters.values():
            est = "-" if p.estimate is None else format_value(p.estimate)
            if not p.identifiable and p.estimate is not None:
                est = ">= " + est
            std = "-" if p.std is None else format_value(p.std)
            ci = (
                "-"
                if p.ci95 is None
                else f"[{format_value(p.ci95[0])}, {format_value(p.ci95[1])}]"
            )
            lines.append(f"{p.name:<22} {est:>12} {std:>11} {ci:>27}  {p.unit}")
            if p.note:
                lines.append(f"  note: {p.note}")
        noise = (
            "std given (chi-square)"
            if self.std is not None
            else "noise estimated from the residual, s = "
            + format_value(self.noise_std)
        )
        lines.append(
            f"cost {self.cost:.6g} on {self.residuals.size} data, {self.dof} degrees "
            f"of freedom; {noise}"
        )
        if self.fit_note:
            lines.append(f"warning: {self.fit_note}")
        if self.kind == "frequencies":
            lines.append("mode  measured [Hz]  fitted [Hz]  residual [Hz]")
            for k, y, f, r in zip(
                self.x, self.measured, self.fitted, self.residuals, strict=True
            ):
                lines.append(f"{int(k):>4} {y:>14.6g} {f:>12.6g} {r:>14.4g}")
        else:
            rms = float(np.sqrt(np.mean(self.residuals**2)))
            lines.append(f"rms residual {rms:.4g} {self.unit}")
        return "\n".join(lines)


def format_value(x: float | None) -> str:
    """A value for text: 5 significant digits, ``inf``, ``-`` for None."""
    if x is None:
        return "-"
    if math.isinf(x):
        return "inf"
    return f"{x:.5g}"
