"""Convergence curves of every mode basis under every drive (issue 13).

Table 1 arm, sigma = 150 N m/rad, massless shafts: the relative error of the first
two non-zero whole-arm frequencies with m elastic modes per link, for the bases
``paper`` (MODEL.md §2), ``hub`` (docs/modal.md §8), ``pinned`` and ``shaft``
(docs/modal.md §9), under free and held shafts (against the FE arm, 16/32 elements
per link, Richardson-extrapolated) and the servo loop kp = (40, 5) N m/rad,
kd = (4, 0.5) N m s/rad (against the FE arm under the same loop, 32/64 elements per
link, Richardson-extrapolated, :func:`flexarm.fe.servo.servo_poles_fe`). Prints
the markdown tables and the measured rates of docs/validation.md, "Drive bases", and
draws docs/figures/drive_bases.png.
Run: ``python docs/investigations/drive_bases.py`` (~2 min).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from flexarm.analysis import whole_arm_modes
from flexarm.analysis.linearization import linearize
from flexarm.dynamics import assemble_model
from flexarm.fe.arm import arm_frequencies_fe_converged
from flexarm.fe.servo import servo_poles_fe
from flexarm.io.preset_arms import tekweme_two_link

BASES = ("paper", "hub", "pinned", "shaft")
DRIVES = ("free", "held", "servo")
MODES = (1, 2, 3, 4, 6, 8)
KP, KD = (40.0, 5.0), (4.0, 0.5)
SIGMA = 150.0
FIGURE = Path(__file__).parents[1] / "figures" / "drive_bases.png"


def _oscillatory_hz(poles: np.ndarray) -> np.ndarray:
    mag = np.abs(poles)
    keep = (poles.imag > 1e-9 * mag) & (mag > 1e-3)
    return np.sort(mag[keep])[:2] / (2.0 * math.pi)


def reference(drive: str) -> np.ndarray:
    """The FE arm's first two non-zero frequencies [Hz]."""
    arm = tekweme_two_link(stiffness=SIGMA)
    if drive == "servo":  # Richardson (h^4) on 32 and 64 elements per link
        coarse, fine = (
            _oscillatory_hz(servo_poles_fe(arm, KP, KD, n_elements=ne))
            for ne in (32, 64)
        )
        return fine + (fine - coarse) / 15.0
    conv = arm_frequencies_fe_converged(
        arm, shafts=drive, n_elements=(16, 32), n_modes=4
    )
    f = conv.extrapolated / (2.0 * math.pi)
    return f[f > 1e-6][:2]


def frequencies(drive: str, basis: str, m: int) -> np.ndarray:
    """The assumed-modes arm's first two non-zero frequencies [Hz]."""
    arm = tekweme_two_link(stiffness=SIGMA).with_modes(m)
    model = assemble_model(arm, damping="none", basis=basis, shafts=drive)
    if drive == "servo":
        return _oscillatory_hz(linearize(model, shafts="servo", kp=KP, kd=KD).poles())
    return whole_arm_modes(model, drive).elastic_frequencies_hz[:2]


#: Errors below this are at the floor of the references (the FE arms agree with
#: themselves to ~1e-8 held/free; servo: the assumed-modes arms level off at
#: 5e-7 .. 2e-6 from 4 modes on, whatever the basis) and are left out of the rates.
FLOOR = 1e-6


def rate(m: tuple[int, ...], err: np.ndarray) -> float:
    """Least-squares ``p`` in ``err ~ m^-p`` over the last three counts above FLOOR
    (m >= 2: one mode per link is outside the asymptotic range)."""
    keep = [(k, e) for k, e in zip(m, err, strict=True) if k >= 2 and e > FLOOR][-3:]
    if len(keep) < 2:
        return math.nan
    x = np.log([k for k, _ in keep])
    y = np.log([e for _, e in keep])
    return float(-np.polyfit(x, y, 1)[0])


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, panels = plt.subplots(1, 4, figsize=(16, 3.9))
    axes = panels[:3]
    print("| drive | basis | " + " | ".join(f"m = {m}" for m in MODES) + " | rate |")
    print("|---|---|" + "---|" * (len(MODES) + 1))
    for ax, drive in zip(axes, DRIVES, strict=True):
        fe = reference(drive)
        for basis in BASES:
            err = np.array(
                [np.abs(frequencies(drive, basis, m) / fe - 1.0).max() for m in MODES]
            )
            err = np.maximum(err, 1e-12)
            p = rate(MODES, err)
            cells = " | ".join(f"{e:.1e}" for e in err)
            print(f"| {drive} | {basis} | {cells} | {p:.1f} |")
            same = " = pinned" if drive == "free" and basis == "shaft" else ""
            ax.loglog(MODES, err, "o-", label=f"{basis}{same} (rate {p:.1f})")
        ax.set_title(f"{drive} shafts (FE {fe[0]:.3f}, {fe[1]:.3f} Hz)")
        ax.set_xlabel("elastic modes per link m")
        ax.set_xticks(MODES, [str(m) for m in MODES])
        ax.minorticks_off()
        ax.axhline(1e-2, color="0.6", lw=0.8, ls="--")
        ax.legend(fontsize=8)
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("max error, first two frequencies [-]")
    # the servo loop's fastest real eigenvalue: the FE arm's is -20.9 1/s
    ax = panels[3]
    print("\n| basis | " + " | ".join(f"m = {m}" for m in MODES) + " |")
    print("|---|" + "---|" * len(MODES))
    for basis in BASES:
        fastest = []
        for m in MODES:
            arm = tekweme_two_link(stiffness=SIGMA).with_modes(m)
            model = assemble_model(arm, damping="none", basis=basis, shafts="servo")
            lam = linearize(model, shafts="servo", kp=KP, kd=KD).poles()
            fastest.append(-lam[np.abs(lam.imag) <= 1e-9 * np.abs(lam)].real.min())
        print(f"| {basis} | " + " | ".join(f"{-x:.3g}" for x in fastest) + " |")
        ax.loglog(MODES, fastest, "o-", label=basis)
    lam = servo_poles_fe(tekweme_two_link(stiffness=SIGMA), KP, KD)
    fe_fast = -lam[np.abs(lam.imag) <= 1e-9 * np.abs(lam)].real.min()
    ax.axhline(fe_fast, color="k", lw=0.8, ls="--", label=f"FE arm ({-fe_fast:.1f})")
    ax.set_title("servo: fastest real eigenvalue")
    ax.set_xlabel("elastic modes per link m")
    ax.set_ylabel("-lambda [1/s]")
    ax.set_xticks(MODES, [str(m) for m in MODES])
    ax.minorticks_off()
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.suptitle(
        f"Table 1 arm, sigma = {SIGMA:g} N m/rad, massless shafts; servo kp = "
        f"{KP}, kd = {KD}"
    )
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=120)
    print(f"wrote {FIGURE}")


if __name__ == "__main__":
    main()
