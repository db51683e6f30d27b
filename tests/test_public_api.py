"""The public API: every name in ``flexarm.__all__`` resolves, lazily."""

from __future__ import annotations

import subprocess
import sys

import pytest

import flexarm


@pytest.mark.parametrize("name", sorted(flexarm.__all__))
def test_public_name_resolves(name: str) -> None:
    assert getattr(flexarm, name) is not None


def test_import_flexarm_does_not_load_numba() -> None:
    # A fresh interpreter: `import flexarm` stays light (STYLE.md §2).
    code = "import sys, flexarm; print('numba' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "False"


def test_tip_load_is_validated_on_construction() -> None:
    with pytest.raises(flexarm.ParameterError, match=r"M_L J_L >= MD\^2"):
        flexarm.TipLoad(mass=1.0, inertia=1.0, coupling=2.0)
    with pytest.raises(flexarm.ParameterError, match=r"`tip.mass`"):
        flexarm.TipLoad(mass=-1.0)
