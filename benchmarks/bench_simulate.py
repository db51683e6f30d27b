"""Benchmarks of the time simulation (run them all with ``python benchmarks/run.py``).

(a) the paper's 2-link 2-mode arm, 10 s of the paper's scenario (MODEL.md §5) at
    rtol 1e-8: the compiled Radau IIA (the default) and DOP853 (numba) against
    SciPy's ``solve_ivp`` (``Radau`` and ``DOP853``) with a plain Python/NumPy
    right-hand side of the same model (the kernels' ``py_func``) and, in between,
    SciPy driving the jitted kernel;
(b) 5 links x 5 modes, 10 s;
(c) cost per simulated second for n = 1..6 links and m = 1..6 modes;
(d) the whole ``flexarm simulate`` command for 10 s of the paper's scenario in a
    fresh process, with a warm numba cache and with an empty one;
(f) issue 11's goals 1, 3 and 4 (goal 2: ``benchmarks/work_precision.py``), each
    figure beside its goal, the ratios against baselines run in the same process.

Not a test: wall times depend on the machine and its load; each figure is the best
of a few repeats after a warm-up (compilation, cache loading).
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import types
from collections.abc import Callable

import numpy as np

from flexarm.dynamics import _entry, _kernels, assemble_model
from flexarm.io.preset_arms import preset_path, tekweme_two_link
from flexarm.simulation import choose_method, paper_initial_state, simulate

# the 5 x 5 chain the tests use too (tests/support/arms.py)
sys.path.insert(
    0,
    os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests"),
)
from support.arms import chain_arm

RTOL, ATOL, RATE = 1e-8, 1e-10, 500.0


def best_of(
    fn: Callable[[], object], repeats: int = 3, warm_up: bool = True
) -> tuple[float, object]:
    """Best wall time [s] of ``repeats`` calls (after a warm-up call), and a result."""
    out = fn() if warm_up else None
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def python_forward_dynamics() -> Callable[..., np.ndarray]:
    """``forward_dynamics``, every kernel it calls as its ``py_func`` (plain NumPy)."""
    glb = {**_kernels.__dict__, **_entry.__dict__}

    def plain(kernel) -> Callable[..., object]:
        f = kernel.py_func
        return types.FunctionType(f.__code__, glb, f.__name__)

    for name in (
        "_assemble",
        "_re4",
        "_modal_sum",
        "_forces_rows",
        "_solve_rows",
    ):
        glb[name] = plain(getattr(_kernels, name))
    glb["forward_dynamics_into"] = plain(_entry.forward_dynamics_into)
    return plain(_entry.forward_dynamics)


def scipy_baseline(
    model, q0, qd0, shafts: str, duration: float, kernel, method: str = "DOP853"
) -> dict:
    """SciPy ``solve_ivp(method)`` with ``kernel(q, qd, u, free, params)`` as model.

    ``Radau`` gets SciPy's own finite-difference Jacobian (no ``jac``).
    """
    te = np.arange(int(duration * RATE) + 1) / RATE
    run = scipy_baseline_te(model, q0, qd0, shafts, te, kernel, method)
    return {k: run[k] for k in ("wall", "nfev", "y_end", "ok")}


def paper_model(sigma: float | str = 300.0, modes: int = 2, damping: str = "paper"):
    """The Table 1 arm (MODEL.md §5)."""
    return assemble_model(
        tekweme_two_link(stiffness=sigma, modes=modes), damping=damping
    )


def bench_a(baseline_python: bool = True) -> list[str]:
    """(a) the paper's arm, 10 s of the paper's scenario, rtol 1e-8."""
    lines = [
        "(a) Table 1 arm, 2 links x 2 modes, sigma = 300, paper damping, 10 s of the "
        f"paper's scenario, rtol {RTOL:g}, atol {ATOL:g}, {RATE:g} Hz output"
    ]
    model = paper_model()
    q0, qd0 = paper_initial_state(model)
    py_fd = python_forward_dynamics()
    for shafts in ("held", "free"):
        walls = {}
        for method in ("radau", "dop853"):
            wall, sol = best_of(
                lambda s=shafts, m=method: simulate(
                    model, 10.0, q0=q0, qd0=qd0, shafts=s, rtol=RTOL, atol=ATOL,
                    sample_rate=RATE, method=m),
                repeats=5,
            )  # fmt: skip
            walls[method] = (wall, sol)
            lines.append(
                f"  shafts {shafts:4s}: compiled {method:6s} {wall * 1e3:8.1f} ms "
                f"({sol.n_steps} steps, {sol.nfev} evaluations, "
                f"{wall / sol.nfev * 1e6:.2f} us each)"
            )
        wall, sol = walls["radau"]
        ref = walls["dop853"][1]
        dev = np.max(np.abs(sol.q - ref.q))
        lines.append(f"               radau vs dop853 samples: max |dq| = {dev:.1e}")
        for method in ("Radau", "DOP853"):
            jit = scipy_baseline(
                model, q0, qd0, shafts, 10.0, _entry.forward_dynamics, method
            )
            lines.append(
                f"               SciPy {method:6s} + jitted kernel "
                f"{jit['wall'] * 1e3:8.1f} ms ({jit['nfev']} evaluations)  "
                f"ratio {jit['wall'] / wall:6.1f}x"
            )
        if baseline_python:
            for method in ("Radau", "DOP853"):
                py = scipy_baseline(model, q0, qd0, shafts, 10.0, py_fd, method)
                end = np.r_[sol.q[:, -1], sol.qd[:, -1]]
                dev = np.max(np.abs(py["y_end"] - end))
                lines.append(
                    f"               baseline: SciPy {method:6s} + NumPy/Python RHS "
                    f"(py_func) {py['wall']:7.2f} s ({py['nfev']} evaluations)  "
                    f"ratio {py['wall'] / wall:6.0f}x  (end states agree to {dev:.1e})"
                )
    return lines


def bench_b() -> list[str]:
    """(b) 5 links x 5 modes, 10 s."""
    model = assemble_model(chain_arm(5, 5), damping="paper")
    q0, qd0 = paper_initial_state(model)
    lines = [f"(b) 5 links x 5 modes (n_q = {model.n_q}), paper damping, 10 s, "
             f"link 1 released from 0.01 m, rtol {RTOL:g}"]  # fmt: skip
    for shafts in ("held", "free"):
        kw = {"q0": q0, "qd0": qd0, "shafts": shafts, "rtol": RTOL, "atol": ATOL,
              "sample_rate": RATE}  # fmt: skip
        simulate(model, 0.01, **kw)  # warm-up: load the compiled integrator
        wall, sol = best_of(lambda k=kw: simulate(model, 10.0, **k), repeats=2,
                            warm_up=False)  # fmt: skip
        lines.append(
            f"  shafts {shafts:4s}: compiled radau  {wall:6.3f} s ({sol.n_steps} "
            f"steps, {sol.nfev} evaluations, {wall / sol.nfev * 1e6:.1f} us each)"
        )
        # the explicit method for comparison, over 1 s (it needs ~1e5 steps for 10 s)
        wall_d, dop = best_of(
            lambda k=kw: simulate(model, 1.0, method="dop853", **k), repeats=1,
            warm_up=False,
        )  # fmt: skip
        short = simulate(model, 1.0, **kw)
        dev = np.max(np.abs(short.q - dop.q))
        lines.append(
            f"               compiled dop853 {wall_d:6.3f} s for 1 s ({dop.n_steps} "
            f"steps, {dop.nfev} evaluations): x10 for 10 s = "
            f"{10 * wall_d / wall:5.0f}x slower; samples agree to {dev:.1e}"
        )
    return lines


def bench_c(duration: float = 2.0, max_n: int = 6, max_m: int = 6) -> list[str]:
    """(c) cost of one simulated second, n links x m modes (held shafts, auto)."""
    lines = [
        f"(c) wall time per simulated second [s] (and the integrator auto took: r = "
        f"radau, d = dop853), {duration:g} s of link 1 released from 0.01 m, shafts "
        f"held, paper damping, rtol {RTOL:g}",
        "  n \\ m " + "".join(f"{m:>12d}" for m in range(1, max_m + 1)),
    ]
    warm = assemble_model(chain_arm(1, 1), damping="paper")
    for method in ("radau", "dop853"):  # load both integrators
        simulate(warm, 0.01, q0=paper_initial_state(warm)[0], method=method)
    for n in range(1, max_n + 1):
        row = f"  {n:5d} "
        for m in range(1, max_m + 1):
            model = assemble_model(chain_arm(n, m), damping="paper")
            q0, qd0 = paper_initial_state(model)
            wall, sol = best_of(
                lambda mo=model, a=q0, b=qd0: simulate(
                    mo, duration, q0=a, qd0=b, shafts="held", rtol=RTOL, atol=ATOL,
                    sample_rate=100.0),
                repeats=1,
                warm_up=False,
            )  # fmt: skip
            row += f"  {wall / duration:8.4f} {sol.method[0]}"
        lines.append(row)
    return lines


def _cli(env: dict[str, str]) -> float:
    exe = shutil.which("flexarm")
    prefix = (
        [exe]
        if exe
        else [
            sys.executable,
            "-c",
            "import sys; from flexarm.cli import main; sys.exit(main())",
        ]
    )
    cmd = [
        *prefix, "simulate",
        preset_path("tekweme_two_link"), "--duration", "10", "--scenario", "paper",
        "--stiffness", "300",
    ]  # fmt: skip
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


def bench_d() -> list[str]:
    """(d) ``flexarm simulate`` end to end in a new process, warm and empty cache."""
    lines = [
        "(d) `flexarm simulate tekweme_two_link.toml --duration 10 --scenario paper "
        "--stiffness 300` in a new process (import, modal analysis, assembly, "
        "integration, summary)"
    ]
    env = dict(os.environ)
    _cli(env)  # fill the normal cache
    warm = min(_cli(env) for _ in range(3))
    lines.append(f"  warm numba cache : {warm:6.2f} s")
    with tempfile.TemporaryDirectory() as tmp:
        env_cold = dict(env, NUMBA_CACHE_DIR=tmp)
        cold = _cli(env_cold)
    lines.append(f"  empty numba cache: {cold:6.2f} s (compiles every kernel)")
    return lines


# ---------------------------------------------------------------- issue 11, goals 1-4
def _kernel_cost(model, free, repeats: int = 7, n: int = 20000) -> dict[str, float]:
    """Wall time [us] per evaluation of the kernels, in a compiled loop (min of N)."""
    import numba

    fd = _entry.forward_dynamics
    fi = _entry.forward_dynamics_into

    @numba.njit
    def loop_fd(q, qd, u, fr, p, k):  # pragma: no cover - compiled
        s = 0.0
        for _ in range(k):
            q[-1] += 1e-12
            s += fd(q, qd, u, fr, p)[-1]
        return s

    @numba.njit
    def loop_into(q, qd, u, fr, p, k):  # pragma: no cover - compiled
        s = 0.0
        out = np.empty(q.shape[0])
        for _ in range(k):
            q[-1] += 1e-12
            fi(q, qd, u, fr, p, out)
            s += out[-1]
        return s

    q0, _ = paper_initial_state(model)
    qd = np.full(model.n_q, 0.1)
    u = np.zeros(model.n_links)
    p = model.kernel_params
    best = {"forward_dynamics": math.inf, "forward_dynamics_into": math.inf}
    for loop in (loop_fd, loop_into):  # compile
        loop(q0.copy(), qd, u, free, p, 10)
    for _ in range(repeats):  # interleaved, so that load changes hit both alike
        for name, loop in (
            ("forward_dynamics", loop_fd), ("forward_dynamics_into", loop_into)
        ):  # fmt: skip
            t0 = time.perf_counter()
            loop(q0.copy(), qd, u, free, p, n)
            best[name] = min(best[name], (time.perf_counter() - t0) / n * 1e6)
    return best


def _cli_wall(duration: float, shafts: str, out: str) -> float:
    """Wall time [s] of ``flexarm simulate`` (paper scenario, undamped) in a process."""
    exe = shutil.which("flexarm")
    code = "import sys; from flexarm.cli import main; sys.exit(main())"
    prefix = [exe] if exe else [sys.executable, "-c", code]
    cmd = [
        *prefix, "simulate", preset_path("tekweme_two_link"), "--duration",
        f"{duration:g}", "--scenario", "paper", "--stiffness", "300", "--damping",
        "none", "--shafts", shafts, "--sample-rate", "10", "--out", out,
    ]  # fmt: skip
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def bench_f(baseline_python: bool = True) -> list[str]:
    """(f) issue 11: each goal's figure beside its goal, ratios from this process."""
    lines = [
        "(f) issue 11 goals; Table 1 arm, sigma = 300, 2 x 2 modes, paper scenario, "
        "NO damping, 10 s, rtol 1e-8, atol 1e-10, 10 Hz output"
    ]
    model = paper_model(damping="none")
    q0, qd0 = paper_initial_state(model)
    te = np.linspace(0.0, 10.0, 101)
    py_fd = python_forward_dynamics()
    for shafts in ("held", "free"):
        kw = {"q0": q0, "qd0": qd0, "shafts": shafts, "t_eval": te}
        ref = simulate(model, 10.0, rtol=1e-12, atol=1e-14, method="dop853", **kw)
        runs = {}
        for method in ("auto", "dop853"):
            wall, sol = best_of(
                lambda m=method, k=kw: simulate(model, 10.0, method=m, **k), repeats=5
            )
            runs[method] = (wall, sol)
        wall, sol = runs["auto"]
        err = np.max(np.abs(sol.q - ref.q))
        d_wall, d_sol = runs["dop853"]
        lines.append(
            f"  goal 1, {shafts}: auto ({sol.method}) {wall * 1e3:7.1f} ms, "
            f"{sol.nfev} evaluations, error {err:.1e} vs rtol-1e-12 reference "
            f"(goal <= 20 ms); compiled dop853 {d_wall * 1e3:.1f} ms, {d_sol.nfev} "
            f"evaluations: auto {d_wall / wall:.2f}x faster"
        )
        sp = scipy_baseline_te(
            model, q0, qd0, shafts, te, _entry.forward_dynamics, "DOP853"
        )
        sp_err = np.max(np.abs(sp["q"] - ref.q))
        lines.append(
            f"          SciPy DOP853 + jitted kernel, same tolerances: error "
            f"{sp_err:.1e} (goal, ours no worse: "
            f"{'met' if err <= sp_err else 'NOT met'}), {sp['wall']:.2f} s"
        )
        if baseline_python:
            base = scipy_baseline_te(model, q0, qd0, shafts, te, py_fd, "RK45")
            lines.append(
                f"          baseline SciPy RK45 + NumPy RHS {base['wall']:.1f} s "
                f"({base['nfev']} evaluations): ratio {base['wall'] / wall:.0f}x "
                "(goal >= 500x)"
            )
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run.csv")
            _cli_wall(1.0, shafts, out)  # warm the cache
            short = min(_cli_wall(1.0, shafts, out) for _ in range(3))
            long = min(_cli_wall(11.0, shafts, out) for _ in range(3))
        lines.append(
            f"          `flexarm simulate --sample-rate 10 --out F`: marginal cost of "
            f"10 s simulated {(long - short) * 1e3:.0f} ms (11 s run {long:.2f} s, "
            f"1 s run {short:.2f} s)"
        )
    for label, mdl in (("2 x 2", model), ("5 x 5", assemble_model(chain_arm(5, 5)))):
        for shafts in ("held", "free"):
            free = mdl.free_mask((shafts == "held",) * mdl.n_links)
            cost = _kernel_cost(mdl, free)
            goal = 0.5 if label == "2 x 2" else 3.0
            lines.append(
                f"  goal 3, {label}, {shafts}: forward_dynamics "
                f"{cost['forward_dynamics']:.2f} us, forward_dynamics_into (lean) "
                f"{cost['forward_dynamics_into']:.2f} us per evaluation "
                f"({cost['forward_dynamics'] / cost['forward_dynamics_into']:.2f}x; "
                f"goal <= {goal:g} us)"
            )
    lines.append(
        "  goal 2: python benchmarks/work_precision.py "
        "(docs/figures/work_precision.png)"
    )
    held = model.free_mask((True, True))
    lines.append(
        "  goal 4: auto picks "
        f"{choose_method(model, held, q0, 10.0, 1e-8)} (held, undamped), "
        f"{choose_method(model, model.free_mask(), q0, 10.0, 1e-8)} (free, undamped), "
        f"{choose_method(paper_model(), held, q0, 10.0, 1e-8)} (held, paper damping), "
        f"{choose_method(paper_model(), held, q0, 10.0, 1e-9)} (held, paper damping, "
        "rtol 1e-9)"
    )
    return lines


def scipy_baseline_te(model, q0, qd0, shafts: str, te, kernel, method: str) -> dict:
    """SciPy ``solve_ivp(method)`` sampled at ``te`` (rtol 1e-8, atol 1e-10): its wall
    time, evaluations, q samples, final state and success."""
    from scipy.integrate import solve_ivp

    N = model.n_q
    free = model.free_mask((shafts == "held",) * model.n_links)
    p = model.kernel_params
    u = np.zeros(model.n_links)
    counter = [0]

    def rhs(t, y):
        counter[0] += 1
        q, qd = y[:N].copy(), y[N:].copy()
        return np.concatenate([qd, kernel(q, qd, u, free, p)])

    t0 = time.perf_counter()
    sol = solve_ivp(
        rhs, (0.0, float(te[-1])), np.r_[q0, qd0], method=method, t_eval=te,
        rtol=RTOL, atol=ATOL,
    )  # fmt: skip
    wall = time.perf_counter() - t0
    return {
        "wall": wall,
        "nfev": sol.nfev,
        "q": sol.y[:N],
        "y_end": sol.y[:, -1],
        "ok": sol.success,
    }
