"""The validation study of one arm: frequencies and responses, free and held shafts.

:func:`validation_study` runs the frequency convergence
(:mod:`flexarm.study.validation.frequencies`) and the release comparisons
(:mod:`flexarm.study.validation.responses`) for each shaft case;
:class:`ValidationStudy` holds them and writes their tables and plot.

References
----------
MODEL.md §2 (link modes), §4 (model), §5 (scenario, free / held shafts).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.fe.arm import SHAFT_CASES
from flexarm.study.validation._checks import (
    check_arm,
    check_kinematics,
    check_modes,
    check_shafts,
)
from flexarm.study.validation.frequencies import (
    FrequencyConvergence,
    frequency_convergence,
)
from flexarm.study.validation.responses import (
    RESPONSE_OUTPUTS,
    ResponseComparison,
    compare_with_reference,
    fe_reference,
)

__all__ = ["ValidationStudy", "validation_study"]


@dataclass(frozen=True, kw_only=True, eq=False)
class ValidationStudy:
    """Frequencies and responses of one arm, for free and held shafts.

    Attributes
    ----------
    arm : ArmDescription
        The arm.
    frequencies : dict of str to FrequencyConvergence
        By shaft case.
    responses : list of ResponseComparison
        Release scenario comparisons (per shaft case and mode count).
    """

    arm: ArmDescription
    frequencies: dict[str, FrequencyConvergence]
    responses: list[ResponseComparison] = field(default_factory=list)

    # ------------------------------------------------------------- tables
    def frequency_rows(self) -> list[dict[str, object]]:
        """One row per (shafts, modes): frequencies [Hz] and errors [-]."""
        rows: list[dict[str, object]] = []
        for case, conv in self.frequencies.items():
            k = conv.reference.size
            ref: dict[str, object] = {"shafts": case, "modes": "FE"}
            for j in range(k):
                ref[f"f{j + 1}_hz"] = conv.reference[j] / (2 * math.pi)
                ref[f"err{j + 1}"] = conv.reference_error[j]
            rows.append(ref)
            for i, m in enumerate(conv.modes):
                row: dict[str, object] = {"shafts": case, "modes": m}
                for j in range(k):
                    row[f"f{j + 1}_hz"] = conv.assumed_modes[i, j] / (2 * math.pi)
                    row[f"err{j + 1}"] = conv.relative_error[i, j]
                rows.append(row)
        return rows

    def response_rows(self) -> list[dict[str, object]]:
        """One row per response comparison."""
        return [
            {
                "shafts": r.shafts,
                "modes": r.modes,
                "kinematics": r.kinematics,
                "tip_deflection_m": r.tip_deflection,
                "output": r.output,
                "f_fe_hz": r.reference_dominant / (2 * math.pi),
                "f_am_hz": r.simulated_fit.dominant_frequency / (2 * math.pi),
                "frequency_error": r.frequency_error,
                "peak_fe": float(np.max(np.abs(r.reference))),
                "peak_am": float(np.max(np.abs(r.simulated))),
                "amplitude_error": r.amplitude_error,
                "phase_difference_rad": r.phase_difference,
                "rms_difference": r.rms_difference,
            }
            for r in self.responses
        ]

    def to_markdown(self) -> str:
        """The tables as Markdown."""
        sig = ", ".join(
            _sigma_text(s) for s in next(iter(self.frequencies.values())).stiffness
        )
        lines = [
            f"# Validation: {self.arm.name}",
            "",
            f"Coupling stiffness sigma = {sig} N m/rad. FE reference: Hermite cubic "
            "elements, Richardson-extrapolated; `err` = f_AM / f_FE - 1 (FE row: "
            "estimated error of the finest mesh).",
            "",
        ]
        for case, conv in self.frequencies.items():
            k = conv.reference.size
            lines += [f"## Whole-arm frequencies, shafts {case}", ""]
            head = (
                ["modes"]
                + [f"f{j + 1} [Hz]" for j in range(k)]
                + [f"err{j + 1}" for j in range(k)]
            )
            lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            lines.append(
                "| FE | "
                + " | ".join(f"{w / (2 * math.pi):.6g}" for w in conv.reference)
                + " | "
                + " | ".join(f"{e:.1e}" for e in conv.reference_error)
                + " |"
            )
            for i, m in enumerate(conv.modes):
                lines.append(
                    f"| {m} | "
                    + " | ".join(
                        _num(w / (2 * math.pi), ".6g") for w in conv.assumed_modes[i]
                    )
                    + " | "
                    + " | ".join(_num(e, "+.2e") for e in conv.relative_error[i])
                    + " |"
                )
            for tol in (1e-2, 1e-3):
                reach = conv.modes_to_reach(tol)
                text = ", ".join(
                    f"f{j + 1}: {'>' + str(conv.modes[-1]) if r is None else r}"
                    for j, r in enumerate(reach)
                )
                lines.append("")
                lines.append(f"Modes per link to stay within {tol:.1%}: {text}")
            lines.append("")
        if self.responses:
            lines += [
                "## Release scenario (MODEL.md §5), simulation vs FE",
                "",
                "| shafts | modes | kinematics | y1(l1) [m] | output | f FE [Hz] "
                "| f sim [Hz] | f err "
                "| peak err | phase diff at end [rad] | rms diff |",
                "|---|---|---|---|---|---|---|---|---|---|---|",
            ]
            for r in self.responses:
                lines.append(
                    f"| {r.shafts} | {r.modes} | {r.kinematics} | "
                    f"{r.tip_deflection:g} | {r.output} | "
                    f"{r.reference_dominant / (2 * math.pi):.5g} | "
                    f"{r.simulated_fit.dominant_frequency / (2 * math.pi):.5g} | "
                    f"{r.frequency_error:+.2e} | {r.amplitude_error:+.2e} | "
                    f"{r.phase_difference:+.3f} | {r.rms_difference:.2e} |"
                )
            lines.append("")
        return "\n".join(lines)

    def write(self, out: str | Path, *, plot: bool = True) -> list[Path]:
        """Write ``frequencies.csv``, ``responses.csv``, ``validation.md`` and a plot.

        Parameters
        ----------
        out : str or Path
            Output directory (created).
        plot : bool, optional
            Also write ``validation.png``.

        Returns
        -------
        list of Path
            The files written.
        """
        d = Path(out)
        if d.exists() and not d.is_dir():
            raise ParameterError(f"`out` must be a directory; got the file {d}")
        d.mkdir(parents=True, exist_ok=True)
        files = [d / "frequencies.csv"]
        _write_csv(files[0], self.frequency_rows())
        if self.responses:
            files.append(d / "responses.csv")
            _write_csv(files[-1], self.response_rows())
        md = d / "validation.md"
        md.write_text(self.to_markdown() + "\n", encoding="utf-8")
        files.append(md)
        if plot:
            files.append(self.plot(d / "validation.png"))
        return files

    def plot(self, path: str | Path) -> Path:
        """Convergence of the frequency errors and the release responses (PNG)."""
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        n_cols = 2 if self.responses else 1
        fig, axes = plt.subplots(1, n_cols, figsize=(5.5 * n_cols, 4.0), squeeze=False)
        ax = axes[0, 0]
        styles = {"free": "--", "held": "-"}
        for case, conv in self.frequencies.items():
            err = np.abs(conv.relative_error)
            for j in range(err.shape[1]):
                ax.semilogy(
                    conv.modes,
                    np.where(err[:, j] > 0, err[:, j], np.nan),
                    styles.get(case, "-"),
                    marker="o",
                    ms=3,
                    label=f"f{j + 1}, {case}",
                )
        ax.axhline(1e-2, color="0.6", lw=0.8)
        ax.axhline(1e-3, color="0.6", lw=0.8, ls=":")
        ax.set_xlabel("Assumed modes per link [-]")
        ax.set_ylabel("|f_AM / f_FE - 1| [-]")
        ax.set_title("Whole-arm frequencies vs FE")
        ax.legend(fontsize=7, ncol=2, loc="upper right")
        if self.responses:
            ax = axes[0, 1]
            shown = set()
            big = max(r.tip_deflection for r in self.responses)
            for r in self.responses:
                if r.output != RESPONSE_OUTPUTS[0] or r.tip_deflection != big:
                    continue  # small-amplitude runs would sit on the time axis
                ls = styles.get(r.shafts, "-")
                if r.shafts not in shown:
                    ax.plot(r.t, r.reference, "k" + ls, lw=1.2, label=f"FE, {r.shafts}")
                    shown.add(r.shafts)
                ax.plot(
                    r.t, r.simulated, ls, lw=0.8, label=f"{r.modes} modes, {r.shafts}"
                )
            ax.set_xlabel("Time [s]")
            ax.set_ylabel("Tip displacement [m]")
            ax.set_title(f"Release scenario, y1(l1) = {big:g} m")
            ax.legend(fontsize=7, loc="lower right")
        fig.tight_layout()
        p = Path(path)
        fig.savefig(p, dpi=120)
        plt.close(fig)
        return p


def _sigma_text(s: float) -> str:
    return "inf" if math.isinf(s) else f"{s:g}"


def _num(x: float, spec: str) -> str:
    return "-" if not math.isfinite(x) else format(x, spec)


def _write_csv(path: Path, rows: list[dict[str, object]]) -> None:
    keys: list[str] = []
    for row in rows:
        keys += [k for k in row if k not in keys]
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _csv_value(row.get(k, "")) for k in keys})


def _csv_value(v: object) -> object:
    if isinstance(v, float | np.floating):
        return "" if not math.isfinite(float(v)) else repr(float(v))
    return v


def validation_study(
    arm: ArmDescription,
    *,
    modes_max: int = 8,
    shafts: Sequence[str] = SHAFT_CASES,
    n_frequencies: int = 4,
    responses: bool = True,
    response_modes: Sequence[int] | None = None,
    duration: float = 5.0,
    small_amplitude: float | None = 1e-4,
    kinematics: Sequence[str] = ("small-slope", "consistent"),
    progress: Callable[[str], None] | None = None,
    basis: str = "paper",
) -> ValidationStudy:
    """Frequency convergence and release responses of ``arm`` for each shaft case.

    Parameters
    ----------
    arm : ArmDescription
        The arm (as given: its coupling stiffnesses).
    modes_max : int, optional
        Largest number of assumed modes per link.
    shafts : sequence of {"free", "held"}, optional
        Shaft cases.
    n_frequencies : int, optional
        Non-zero whole-arm frequencies compared.
    responses : bool, optional
        Also run the release scenario (needs joint 1 ``sigma > 0``).
    response_modes : sequence of int, optional
        Mode counts simulated; default 2 and the converged count of each shaft case
        (:meth:`FrequencyConvergence.converged_modes`).
    duration : float, optional
        Length of the release runs [s].
    small_amplitude : float or None, optional
        Also run the largest of the mode counts from a tip deflection this small
        [m] (linear regime): what remains of a difference at 0.01 m and vanishes
        here is the simulation's nonlinearity, not a modelling error. None: skip.
    kinematics : sequence of str, optional
        Kinematics of the simulated models at the paper's 0.01 m (each mode count);
        by default MODEL.md's small-slope kinematics and the consistent option
        side by side (the small-amplitude run uses the first).
    progress : callable, optional
        ``progress(message)``, called before each step (a convergence study, an FE
        reference, a simulated comparison).
    basis : str, optional
        Mode basis of the assumed-modes models, per shaft case (``"auto"``: the
        drive's, docs/modal.md §9); default MODEL.md's.

    Returns
    -------
    ValidationStudy
    """
    arm = check_arm(arm)
    m_max = check_modes("modes_max", modes_max)
    cases = [check_shafts(s) for s in shafts]
    kinds = [check_kinematics(k) for k in kinematics]
    if not kinds:
        raise ParameterError("`kinematics` must name at least one kinematics")

    def step(message: str) -> None:
        if progress is not None:
            progress(message)

    freqs = {}
    for c in cases:
        step(f"frequencies, shafts {c}, 1..{m_max} modes per link")
        freqs[c] = frequency_convergence(
            arm, shafts=c, modes_max=m_max, n_frequencies=n_frequencies, basis=basis
        )
    runs: list[ResponseComparison] = []
    if responses and arm.joints[0].stiffness > 0.0:
        for c in cases:
            counts = (
                sorted({min(2, m_max), freqs[c].converged_modes()})
                if response_modes is None
                else [check_modes("response_modes", m) for m in response_modes]
            )
            # one FE response and fit per amplitude, for every count and kinematics
            step(f"FE release, shafts {c}")
            ref = fe_reference(arm, shafts=c, duration=duration)
            for kin in kinds:
                for m in counts:
                    step(f"release, shafts {c}, {m} modes, {kin}")
                    runs.append(
                        compare_with_reference(ref, arm, m, kinematics=kin, basis=basis)
                    )
            if small_amplitude is not None:
                step(f"release from {small_amplitude:g} m, shafts {c}")
                small = fe_reference(
                    arm, shafts=c, duration=duration, tip_deflection=small_amplitude
                )
                runs.append(
                    compare_with_reference(
                        small, arm, max(counts), kinematics=kinds[0], basis=basis
                    )
                )
    return ValidationStudy(arm=arm, frequencies=freqs, responses=runs)
