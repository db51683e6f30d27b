"""The fit report of ``flexarm identify --out DIR``: Markdown, a figure, the JSON."""

from __future__ import annotations

import math
from pathlib import Path

from flexarm.exceptions import ParameterError
from flexarm.identify.result import IdentificationResult
from flexarm.identify.result import format_value as _fmt
from flexarm.plotting.identification import plot_fit

__all__ = ["write_report"]


def write_report(
    result: IdentificationResult, directory: str | Path
) -> dict[str, Path]:
    """Write ``identification.md``, ``identification.png`` and ``identification.json``.

    Parameters
    ----------
    result : IdentificationResult
    directory : str or Path
        Created if missing (its parent must exist).

    Returns
    -------
    dict
        ``{"report": .md, "figure": .png, "json": .json}`` paths.

    Raises
    ------
    ParameterError
        A directory whose parent does not exist, or a file in its place.
    """
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"`--out` must be a directory; {out} is a file")
    if not out.resolve().parent.is_dir():
        raise ParameterError(
            f"`--out` must be in an existing directory; {out.parent} does not exist"
        )
    out.mkdir(exist_ok=True)
    paths = {
        "report": out / "identification.md",
        "figure": out / "identification.png",
        "json": out / "identification.json",
    }
    what = (
        "whole-arm frequencies"
        if result.kind == "frequencies"
        else f"the response `{result.signal}`"
    )
    plot_fit(
        result.x, result.measured, result.fitted, std=result.std, kind=result.kind,
        unit=result.unit, signal=result.signal,
        title=f"{result.arm_name}: measured and fitted {what}", path=paths["figure"],
    )  # fmt: skip
    lines = [
        f"# Identification: {result.arm_name}",
        "",
        f"Fitted to {what} from `{result.settings.get('source', '')}`, shafts "
        f"**{result.shafts}** (MODEL.md §5), {result.modes} assumed modes per link.",
        "",
        "| parameter | estimate | std | 95 % interval | identifiable | how |",
        "|---|---|---|---|---|---|",
    ]
    for p in result.parameters.values():
        est = "–" if p.estimate is None else _fmt(p.estimate)
        if not p.identifiable and p.estimate is not None:
            est = "≥ " + est
        ci = "–" if p.ci95 is None else f"[{_fmt(p.ci95[0])}, {_fmt(p.ci95[1])}]"
        lines.append(
            f"| `{p.name}` [{p.unit}] | {est} | {_fmt(p.std)} | {ci} | "
            f"{'yes' if p.identifiable else 'no'} | {p.method} |"
        )
    notes = [f"- `{p.name}`: {p.note}" for p in result.parameters.values() if p.note]
    if notes:
        lines += ["", *notes]
    if result.std is not None:
        noise = (
            "The measurement's standard deviations are taken as known: the "
            "covariance is (J^T W J)^-1, W = 1/std^2, not rescaled by the residual; "
            f"cost = chi-square = {result.cost:.6g} on {result.dof} degrees of freedom."
        )
    else:
        s = "–" if result.noise_std is None else f"{result.noise_std:.4g} {result.unit}"
        noise = (
            "No standard deviations given: the noise is estimated from the residual, "
            f"s = sqrt(cost / (m - p)) = {s} ({result.dof} degrees of freedom), and "
            "the covariance rescaled by s^2 — a model error widens the interval."
        )
    if result.fit_note:
        noise += f" **Warning:** {result.fit_note}."
    lines += ["", noise, "", f"![measured and fitted]({paths['figure'].name})", ""]
    if result.kind == "frequencies":
        head = "| mode | measured [Hz] | fitted [Hz] | residual [Hz] |"
        lines += [head, "|---|---|---|---|"]
        for k, y, f, r in zip(
            result.x, result.measured, result.fitted, result.residuals, strict=True
        ):
            lines.append(f"| {int(k)} | {y:.6g} | {f:.6g} | {r:.4g} |")
    else:
        rms = math.sqrt(float((result.residuals**2).mean()))
        lines.append(
            f"{result.residuals.size} samples; rms residual {rms:.4g} {result.unit}."
        )
    paths["report"].write_text("\n".join(lines) + "\n")
    paths["json"].write_text(result.to_json_text() + "\n")
    return paths
