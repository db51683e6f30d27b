"""flexarm._jit: kernels that start interpreted, compile on first compiled use.

References: the interpreted kernel is the same Python code numba compiles, so the two
agree to rounding; ``flexarm modes`` computes its link modes without importing numba
or SciPy (issue 11, instant start), checked in a fresh interpreter.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from flexarm._jit import interpreted, kernel
from flexarm.io.preset_arms import preset_path, tekweme_two_link
from flexarm.modal.analysis import modal_analysis


@kernel
def _square(x):
    return x * x


@kernel
def _sum_of_squares(v):
    total = 0.0
    for x in v:
        total += _square(x)
    return total


def test_a_kernel_calls_kernels_interpreted_and_compiled():
    v = np.array([1.0, 2.0, 3.5])
    with interpreted():
        assert _sum_of_squares(v) == 17.25
    assert _sum_of_squares(v) == 17.25  # compiled: the callee compiled too
    assert hasattr(_sum_of_squares.compiled, "signatures")
    assert _sum_of_squares.py_func(v) == 17.25


def test_interpreted_link_modes_agree_with_compiled_to_rounding():
    for sigma in (0.0, 150.0, float("inf")):
        arm = tekweme_two_link().with_stiffness(sigma).with_modes(6)
        compiled = modal_analysis(arm)
        with interpreted():
            plain = modal_analysis(arm)
        for a, b in zip(compiled, plain, strict=True):
            np.testing.assert_allclose(a.beta_l, b.beta_l, rtol=4e-15, atol=0.0)
            scale = np.max(np.abs(a.coefficients))
            np.testing.assert_allclose(
                a.coefficients, b.coefficients, rtol=0.0, atol=1e-13 * scale
            )


def test_flexarm_modes_imports_neither_numba_nor_scipy():
    arm = str(preset_path("tekweme_two_link"))
    code = (
        "import io, contextlib, json, sys\n"
        "from flexarm.cli import main\n"
        "out = io.StringIO()\n"
        "with contextlib.redirect_stdout(out):\n"
        f"    rc = main(['modes', {arm!r}, '--json'])\n"
        "print(json.dumps({'rc': rc, 'numba': 'numba' in sys.modules,\n"
        "                  'scipy': 'scipy' in sys.modules, 'out': out.getvalue()}))\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    got = json.loads(run.stdout)
    assert got == {**got, "rc": 0, "numba": False, "scipy": False}
    links = json.loads(got["out"])["links"]
    expected = modal_analysis(tekweme_two_link())
    for link, lm in zip(links, expected, strict=True):
        np.testing.assert_allclose(
            link["frequencies_hz"], lm.frequencies_hz, rtol=1e-14
        )


def test_a_compile_hook_hears_each_fresh_outermost_compile_once() -> None:
    from flexarm import _jit

    heard: list[str] = []
    _jit.on_compile(heard.append)
    numba = _jit.ensure_numba()
    try:

        @numba.njit(cache=False)
        def callee(x):
            return x + 1.0

        @numba.njit(cache=False)
        def caller(x):
            return callee(x) * 2.0

        assert caller(1.0) == 4.0  # compiles caller, and callee inside it
        assert caller(2.0) == 6.0  # compiled already
        assert [name.rsplit(".", 1)[-1] for name in heard] == ["caller"]
    finally:
        _jit._COMPILE_HOOKS.remove(heard.append)
    # a hook added after others were taken away is still heard once, not once per
    # listener (one listener for the process)
    again: list[str] = []
    _jit.on_compile(again.append)
    try:

        @numba.njit(cache=False)
        def later(x):
            return x - 1.0

        assert later(1.0) == 0.0
        assert [name.rsplit(".", 1)[-1] for name in again] == ["later"]
        assert len(heard) == 1  # taken away: not heard again
    finally:
        _jit._COMPILE_HOOKS.remove(again.append)
