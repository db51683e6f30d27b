"""Work-precision diagram: error against wall time, flexarm against SciPy.

Issue 11, goal 2.

Usage::

    python benchmarks/work_precision.py            # the figure, ~10-30 min
    python benchmarks/work_precision.py --fast     # smoke run, 2 tolerances
    python benchmarks/work_precision.py --resume=LOG   # cases done in LOG reused
    python benchmarks/work_precision.py --case="held, damping paper"  # one panel

Cases (MODEL.md §5): the Table 1 arm (sigma = 300, 2 x 2 modes) in the paper's
scenario, shafts held and free, undamped and with the paper's damping, over
``DURATION`` s; the 5 links x 5 modes chain (``bench_simulate.chain_arm``), held,
paper damping, over 1 s. Tolerances ``rtol`` 1e-3 .. 1e-10, ``atol = rtol / 100``.
Error: the largest deviation of the coordinates (rad, m) at 50 Hz samples from a
reference at rtol 1e-12 (flexarm DOP853 undamped, Radau damped). Solvers: flexarm's
compiled ``auto``, ``dop853``, ``radau``, ``modal`` (the Table 1 arm held); SciPy's
``solve_ivp`` RK45, DOP853 and Radau with the plain NumPy right-hand side (the
kernels' ``py_func``, the baseline) and with the jitted kernel. flexarm times are the
best of 3 after a warm-up; SciPy's single runs, skipped at tighter tolerances once a
run reached ``BUDGET`` s (such a run is stopped there and not drawn). The runs go
one tolerance at a time, flexarm's beside SciPy's, so that the host's drift over
minutes (up to 2x here) falls on both sides of a ratio alike. The ratio
"ahead" is, for each baseline point, its wall
time over flexarm ``auto``'s at the same error (log-log interpolation; points more
accurate than every ``auto`` run compare with its most accurate one).

Writes ``docs/figures/work_precision.png``; prints the points and the ratios.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_simulate as bs
import numpy as np

from flexarm.dynamics import _entry, assemble_model
from flexarm.simulation import paper_initial_state, simulate

ROOT = Path(__file__).resolve().parent.parent
FIGURE = ROOT / "docs" / "figures" / "work_precision.png"
DURATION = 2.0  # [s] of the paper's scenario
BUDGET = 30.0  # [s] per SciPy run: stopped there, tighter tolerances skipped
RATE = 50.0  # [Hz] samples the error is measured at


def cases(fast: bool) -> list[tuple[str, object, str, float]]:
    """``(label, model, shafts, duration)`` of the diagram."""
    T = 0.2 if fast else DURATION
    out = []
    for damping in ("none", "paper"):
        model = bs.paper_model(damping=damping)
        for shafts in ("held", "free"):
            out.append((f"Table 1 arm, {shafts}, damping {damping}", model, shafts, T))
    chain = assemble_model(bs.chain_arm(5, 5), damping="paper")
    out.append(
        ("5 x 5 chain, held, paper damping", chain, "held", 0.1 if fast else 1.0)
    )
    return out


def scipy_run(model, shafts, T, q0, qd0, te, method, rtol, kernel):
    """SciPy ``solve_ivp`` with ``kernel`` as the model: (wall [s], q samples)."""
    from scipy.integrate import solve_ivp

    N = model.n_q
    free = model.free_mask((shafts == "held",) * model.n_links)
    p = model.kernel_params
    u = np.zeros(model.n_links)

    deadline = time.perf_counter() + BUDGET

    def rhs(t, y):
        if time.perf_counter() > deadline:
            raise _OverBudget
        q, qd = y[:N].copy(), y[N:].copy()
        return np.concatenate([qd, kernel(q, qd, u, free, p)])

    t0 = time.perf_counter()
    try:
        sol = solve_ivp(
            rhs, (0.0, T), np.r_[q0, qd0], method=method, t_eval=te, rtol=rtol,
            atol=rtol * 1e-2,
        )  # fmt: skip
    except _OverBudget:
        return time.perf_counter() - t0, None
    wall = time.perf_counter() - t0
    return wall, (sol.y[:N] if sol.success else None)


class _OverBudget(Exception):
    """A SciPy run stopped at :data:`BUDGET` seconds (no point drawn)."""


def flexarm_run(model, shafts, T, q0, qd0, method, rtol, repeats=3):
    """flexarm ``simulate``: (best wall [s], q samples, method used)."""
    kw = dict(q0=q0, qd0=qd0, shafts=shafts, rtol=rtol, atol=rtol * 1e-2,
              sample_rate=RATE, method=method)  # fmt: skip
    simulate(model, T, **kw)  # warm-up (compiled, cached)
    best, sol = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        sol = simulate(model, T, **kw)
        best = min(best, time.perf_counter() - t0)
    return best, sol.q, sol.method


def ahead(base: list, ours: list) -> float:
    """Smallest ratio of a baseline point's wall time to ``ours`` at its error."""
    ours = sorted((e, w) for e, w in ours if e > 0)
    if not ours or not base:
        return math.nan
    le = np.log([e for e, _ in ours])
    lw = np.log([w for _, w in ours])
    ratios = []
    for e, w in base:
        x = math.log(max(e, 1e-300))
        # ours at the same error; np.interp needs increasing x: error ascending
        w_ours = math.exp(np.interp(x, le, lw))
        ratios.append(w / w_ours)
    return min(ratios)


def main(argv: list[str]) -> int:
    """Measure, print and draw; return 0."""
    fast = "--fast" in argv
    resume = next((a.split("=", 1)[1] for a in argv if a.startswith("--resume=")), "")
    done = parse_log(Path(resume).read_text()) if resume else {}
    # --case=TEXT: only the panels whose label contains TEXT (no figure drawn)
    only = next((a.split("=", 1)[1] for a in argv if a.startswith("--case=")), "")
    tols = [1e-4, 1e-7] if fast else [10.0**-k for k in range(3, 11)]
    py_fd = bs.python_forward_dynamics()
    results = {}
    for label, model, shafts, T in cases(fast):
        if only and only not in label:
            continue
        if label in done:
            results[label] = done[label]
            print(f"{label}: from {resume}", flush=True)
            continue
        q0, qd0 = paper_initial_state(model)
        te = np.linspace(0.0, T, round(T * RATE) + 1)
        damped = model.damping != "none"
        ref = simulate(
            model, T, q0=q0, qd0=qd0, shafts=shafts, rtol=1e-12, atol=1e-14,
            t_eval=te, method="radau" if damped else "dop853",
        ).q  # fmt: skip
        print(f"{label}, {T:g} s", flush=True)
        curves: dict[str, list[tuple[float, float]]] = {}
        # modal: the held Table 1 arm, undamped or with the damping in its flow
        # (damped many-mode arms are stiff for it, as for DOP853: 15 s for the
        # 5 x 5 chain at rtol 1e-3)
        methods = ["auto", "dop853", "radau"]
        if shafts == "held" and model.n_links == 2:
            methods.append("modal")
        baselines = [
            (kname, kernel, meth)
            for kname, kernel in (("NumPy", py_fd), ("jitted", _entry.forward_dynamics))
            for meth in ("RK45", "DOP853", "Radau")
        ]
        over: set[str] = set()
        # one tolerance at a time, flexarm's runs beside SciPy's: the host's speed
        # drifts over minutes, so the ratio compares runs made seconds apart
        for rtol in tols:
            for meth in methods:
                wall, q, used = flexarm_run(model, shafts, T, q0, qd0, meth, rtol)
                err = float(np.max(np.abs(q - ref)))
                curves.setdefault(f"flexarm {meth}", []).append((err, wall))
                print(f"  flexarm {meth:6s} ({used:12s}) rtol {rtol:7.0e}: error "
                      f"{err:9.2e}, {wall * 1e3:9.2f} ms", flush=True)  # fmt: skip
            for kname, kernel, meth in baselines:
                name = f"SciPy {meth} + {kname}"
                pts = curves.setdefault(name, [])
                if name in over:
                    continue
                wall, q = scipy_run(model, shafts, T, q0, qd0, te, meth, rtol, kernel)
                if q is not None:
                    err = float(np.max(np.abs(q - ref)))
                    pts.append((err, wall))
                    print(f"  SciPy {meth:6s} + {kname:6s} rtol {rtol:7.0e}: error "
                          f"{err:9.2e}, {wall:9.3f} s", flush=True)  # fmt: skip
                if wall > BUDGET:
                    over.add(name)
                    print(
                        f"  SciPy {meth} + {kname}: over {BUDGET:g} s, tighter "
                        "tolerances skipped",
                        flush=True,
                    )
        base_np = [pt for k, v in curves.items() if k.endswith("NumPy") for pt in v]
        base_jit = [pt for k, v in curves.items() if k.endswith("jitted") for pt in v]
        r_np = ahead(base_np, curves["flexarm auto"])
        r_jit = ahead(base_jit, curves["flexarm auto"])
        print(f"  => flexarm auto ahead of SciPy + NumPy RHS by >= {r_np:.0f}x at "
              f"every accuracy (goal 100x); of SciPy + jitted kernel by {r_jit:.1f}x",
              flush=True)  # fmt: skip
        results[label] = (curves, r_np, r_jit, T)
    if only:
        return 0  # a partial diagram would overwrite the figure
    draw(results)
    return 0


def parse_log(text: str) -> dict:
    """The results of the cases completed in a printed log of :func:`main`.

    ``--resume=LOG`` takes them from there instead of measuring them again.
    """
    import re

    results: dict = {}
    label, T, curves = None, 0.0, {}
    for line in text.splitlines():
        head = re.match(r"^(\S.*), ([\d.]+) s$", line)
        if head:
            label, T, curves = head.group(1), float(head.group(2)), {}
            continue
        pt = re.match(
            r"^  (flexarm|SciPy) (\S+)\s+(?:\(\S+\s*\)|\+ (\S+))\s+rtol\s+\S+: "
            r"error\s+(\S+),\s+(\S+) (ms|s)$",
            line,
        )
        if pt and label:
            tool, meth, kern, err, wall, unit = pt.groups()
            name = f"flexarm {meth}" if tool == "flexarm" else f"SciPy {meth} + {kern}"
            w = float(wall) * (1e-3 if unit == "ms" else 1.0)
            curves.setdefault(name, []).append((float(err), w))
            continue
        end = re.match(r"^  => .* by >= (\S+)x .* by (\S+)x", line) or re.match(
            r"^  => .* by at least (\S+)x .* by (\S+)x", line
        )
        if end and label:
            r_np, r_jit = (float(g) for g in end.groups())
            results[label] = (curves, r_np, r_jit, T)
            label = None
    return results


def draw(results: dict) -> None:
    """The diagram, one panel per case, into :data:`FIGURE`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 7), constrained_layout=True)
    styles = {"flexarm": "-o", "SciPy": "--s"}
    names = sorted({n for curves, *_ in results.values() for n in curves})
    colours = {n: f"C{k}" for k, n in enumerate(names)}  # the same in every panel
    handles = {}
    for ax, (label, (curves, r_np, r_jit, T)) in zip(
        axes.flat, results.items(), strict=False
    ):
        for name, pts in curves.items():
            if not pts:
                continue
            e, w = zip(*pts, strict=True)
            style = styles[name.split()[0]]
            alpha = 0.5 if name.endswith("jitted") else 1.0
            (line,) = ax.loglog(
                w, e, style, ms=3, lw=1, label=name, alpha=alpha, color=colours[name]
            )
            handles.setdefault(name, line)
        ax.set_title(f"{label}, {T:g} s\nahead of NumPy >= {r_np:.0f}x, "
                     f"of jitted {r_jit:.1f}x", fontsize=8)  # fmt: skip
        ax.set_xlabel("wall time [s]", fontsize=8)
        ax.set_ylabel("max |q - q_ref| [rad, m]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="major", lw=0.3)
    axes.flat[-1].axis("off")
    axes.flat[-1].legend(
        [handles[n] for n in names if n in handles],
        [n for n in names if n in handles],
        loc="center",
        fontsize=8,
    )
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=72)
    print(f"wrote {FIGURE}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
