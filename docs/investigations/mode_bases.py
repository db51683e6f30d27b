"""Whole-arm frequency error against the FE arm, paper and hub bases (issue 13).

Table 1 arm, shafts held, sigma in {0, 150, 300, 3000, inf}: the relative error of
the first six non-zero whole-arm frequencies with m assumed modes per link, for
``basis="paper"`` (MODEL.md §2) and ``basis="hub"``, against the FE arm
(16/32 elements per link, Richardson-extrapolated). Prints the markdown tables of
docs/validation.md, "Mode bases".
Run: ``python docs/investigations/mode_bases.py`` (~1 min).
"""

from __future__ import annotations

import math

import numpy as np

from flexarm.analysis import whole_arm_modes
from flexarm.dynamics import assemble_model
from flexarm.fe.arm import arm_frequencies_fe_converged
from flexarm.io.preset_arms import tekweme_two_link

SIGMAS = (0.0, 150.0, 300.0, 3000.0, math.inf)
MODES = (2, 3, 4, 6, 8, 12)
N = 6


def errors(sigma: float, shafts: str = "held") -> tuple[np.ndarray, dict]:
    arm = tekweme_two_link(stiffness=sigma)
    fe = arm_frequencies_fe_converged(
        arm, shafts=shafts, n_elements=(16, 32), n_modes=N
    ).extrapolated / (2 * math.pi)
    out = {}
    for basis in ("paper", "hub"):
        for m in MODES:
            model = assemble_model(arm.with_modes(m), damping="none", basis=basis)
            f = whole_arm_modes(model, shafts).elastic_frequencies_hz[:N]
            e = np.full(N, np.nan)
            e[: f.size] = np.abs(f / fe[: f.size] - 1.0)
            out[basis, m] = e
    return fe, out


def main() -> None:
    for sigma in SIGMAS:
        fe, err = errors(sigma)
        print(
            f"\nsigma = {sigma:g} N m/rad, FE [Hz]: "
            + ", ".join(f"{f:.3f}" for f in fe)
        )
        print("| m | basis | " + " | ".join(f"mode {k + 1}" for k in range(N)) + " |")
        print("|---|---|" + "---|" * N)
        for m in MODES:
            for basis in ("paper", "hub"):
                cells = " | ".join(
                    "-" if np.isnan(x) else f"{x:.1e}" for x in err[basis, m]
                )
                print(f"| {m} | {basis} | {cells} |")
        for basis in ("paper", "hub"):
            r = np.log(err[basis, 6] / err[basis, 12]) / math.log(2.0)
            print(f"rate 6->12 ({basis}): " + ", ".join(f"{x:.1f}" for x in r))


if __name__ == "__main__":
    main()
