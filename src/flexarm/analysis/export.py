"""Writers of a linear model for other tools: python-control, MATLAB, JSON, NumPy.

The functions take a :class:`flexarm.analysis.linearization.LinearModel` (duck-typed:
``A, B, C, D``, the names and units, ``shafts``, ``name``, ``frequencies_hz``,
``damping_ratios``); the model's methods call them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from flexarm._optional import optional_import
from flexarm.exceptions import ParameterError

__all__ = [
    "EXPORT_SUFFIXES",
    "as_dict",
    "save",
    "to_control",
    "to_json",
    "to_mat",
    "to_npz",
]

#: File suffixes :func:`save` writes.
EXPORT_SUFFIXES = (".mat", ".json", ".npz")


def _matrix(a: np.ndarray) -> list[list[float]]:
    return [[float(x) for x in r] for r in np.asarray(a, dtype=float)]


def as_dict(lin: Any) -> dict[str, Any]:
    """The JSON-ready dictionary of a linear model (``flexarm linearize --json``).

    Keys: ``arm, shafts, basis, states, inputs, outputs, state_units, input_units,
    output_units, A, B, C, D, frequencies_hz`` (+ ``damping_ratios``, ``kp``, ``kd``
    for servo shafts), ``q0``, ``u0``.
    """
    out: dict[str, Any] = {
        "arm": lin.name,
        "shafts": lin.shafts,
        "basis": getattr(lin, "basis", "paper"),
        "states": list(lin.states),
        "inputs": list(lin.inputs),
        "outputs": list(lin.outputs),
        "state_units": list(lin.state_units),
        "input_units": list(lin.input_units),
        "output_units": list(lin.output_units),
        "A": _matrix(lin.A),
        "B": _matrix(lin.B),
        "C": _matrix(lin.C),
        "D": _matrix(lin.D),
        "frequencies_hz": [float(f) for f in lin.frequencies_hz],
    }
    if lin.damping_ratios is not None:
        out["damping_ratios"] = [float(z) for z in lin.damping_ratios]
    if lin.kp is not None:
        out["kp"] = [float(k) for k in lin.kp]
        out["kd"] = [float(k) for k in lin.kd]
    out["q0"] = [float(x) for x in lin.q0]
    out["u0"] = [float(x) for x in lin.u0]
    return out


def to_json(lin: Any) -> str:
    """:func:`as_dict` as one line of JSON."""
    return json.dumps(as_dict(lin), allow_nan=False)


def to_control(lin: Any) -> Any:
    """A python-control ``StateSpace`` with the model's names (extra ``control``)."""
    ct = optional_import("control", "control")
    return ct.StateSpace(
        lin.A,
        lin.B,
        lin.C,
        lin.D,
        states=list(lin.states),
        inputs=list(lin.inputs),
        outputs=list(lin.outputs),
        name=lin.name or "flexarm",
    )


def _cell(names: tuple[str, ...]) -> np.ndarray:
    """A column cell array of strings for MATLAB (a NumPy object array)."""
    cell = np.empty((len(names), 1), dtype=object)
    for k, s in enumerate(names):
        cell[k, 0] = str(s)
    return cell


def to_mat(lin: Any, path: str | Path) -> Path:
    """Write ``A, B, C, D``, the names and units as a MATLAB ``.mat`` file (v5).

    Variables: ``A, B, C, D`` (double), ``StateName, InputName, OutputName`` and
    ``StateUnit, InputUnit, OutputUnit`` (column cell arrays of char), ``Shafts``
    (char), ``FrequenciesHz`` (row). In MATLAB::

        s = load('arm.mat');
        sys = ss(s.A, s.B, s.C, s.D, 'StateName', s.StateName, ...
                 'InputName', s.InputName, 'OutputName', s.OutputName, ...
                 'StateUnit', s.StateUnit, 'InputUnit', s.InputUnit, ...
                 'OutputUnit', s.OutputUnit);
    """
    from scipy.io import savemat

    p = Path(path)
    data = {
        "A": np.asarray(lin.A, dtype=float),
        "B": np.asarray(lin.B, dtype=float),
        "C": np.asarray(lin.C, dtype=float),
        "D": np.asarray(lin.D, dtype=float),
        "StateName": _cell(lin.states),
        "InputName": _cell(lin.inputs),
        "OutputName": _cell(lin.outputs),
        "StateUnit": _cell(lin.state_units),
        "InputUnit": _cell(lin.input_units),
        "OutputUnit": _cell(lin.output_units),
        "Shafts": str(lin.shafts),
        "FrequenciesHz": np.asarray(lin.frequencies_hz, dtype=float)[None, :],
    }
    if lin.damping_ratios is not None:
        data["DampingRatios"] = np.asarray(lin.damping_ratios, dtype=float)[None, :]
    savemat(p, data, oned_as="row")
    return p


def to_npz(lin: Any, path: str | Path) -> Path:
    """Write the matrices, names and units (str arrays: no pickle) as ``.npz``."""
    p = Path(path)
    arrays: dict[str, np.ndarray] = {
        "A": np.asarray(lin.A, dtype=float),
        "B": np.asarray(lin.B, dtype=float),
        "C": np.asarray(lin.C, dtype=float),
        "D": np.asarray(lin.D, dtype=float),
        "states": np.array(lin.states, dtype=str),
        "inputs": np.array(lin.inputs, dtype=str),
        "outputs": np.array(lin.outputs, dtype=str),
        "state_units": np.array(lin.state_units, dtype=str),
        "input_units": np.array(lin.input_units, dtype=str),
        "output_units": np.array(lin.output_units, dtype=str),
        "shafts": np.array(lin.shafts),
        "basis": np.array(getattr(lin, "basis", "paper")),
        "frequencies_hz": np.asarray(lin.frequencies_hz, dtype=float),
    }
    if lin.damping_ratios is not None:
        arrays["damping_ratios"] = np.asarray(lin.damping_ratios, dtype=float)
    with p.open("wb") as fh:
        np.savez(fh, **arrays)  # type: ignore[arg-type]  # str arrays: no pickle
    return p


def save(lin: Any, path: str | Path) -> Path:
    """Write by suffix: ``.mat`` (:func:`to_mat`), ``.json``, ``.npz``."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".mat":
        return to_mat(lin, p)
    if suffix == ".npz":
        return to_npz(lin, p)
    if suffix == ".json":
        p.write_text(to_json(lin) + "\n", encoding="utf-8")
        return p
    raise ParameterError(
        f"the linear model is written as .mat, .json or .npz; got {p.name!r}"
    )
