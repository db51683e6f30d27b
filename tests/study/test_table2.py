"""Table 2: the study's link frequencies against independent roots of (13)-(15)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.description import ArmDescription, FlexibleLink, Joint
from flexarm.exceptions import ParameterError
from flexarm.study.explain import fit_paper_tip_loads
from flexarm.study.paper import PAPER_STIFFNESSES, PAPER_TABLE2_HZ
from flexarm.study.table2 import frequency_table


@pytest.fixture(scope="module")
def table(table1):
    return frequency_table(table1)


def test_table_matches_closed_form_roots(table, reference_frequencies):
    # Source: the paper's frequency equation (13)-(15), corrected per MODEL.md.
    expected = np.array([reference_frequencies(s) for s in PAPER_STIFFNESSES])
    np.testing.assert_allclose(table.computed_hz, expected, rtol=1e-8)


def test_paper_columns_and_deviation(table):
    # Source: Table 2 of the paper, rows sigma = 150, 300, 3000, inf.
    np.testing.assert_allclose(table.paper_hz[0], [0.9303, 6.0177, 3.3229, 31.5773])
    np.testing.assert_allclose(table.paper_hz[3], [0.9963, 6.3712, 3.6471, 34.7430])
    np.testing.assert_allclose(
        table.relative_deviation, table.computed_hz / PAPER_TABLE2_HZ - 1.0, rtol=1e-12
    )
    np.testing.assert_allclose(table.paper_ratio[:, 3], PAPER_TABLE2_HZ[:, 3] / 34.7430)
    np.testing.assert_allclose(table.computed_ratio[-1], 1.0, rtol=1e-15)


def test_clamped_free_analytic_limit():
    # A bare link (no hub, no payload, clamped): 1 + cos x cosh x = 0,
    # x = 1.875104, 4.694091 (Blevins, Formulas for natural frequency, table 8-1).
    link = FlexibleLink(length=0.5, linear_density=0.3, flexural_rigidity=2.0)
    arm = ArmDescription(links=(link,), joints=(Joint(stiffness=math.inf),))
    t = frequency_table(arm, (math.inf, 0.0))
    scale = math.sqrt(2.0 / 0.3) / 0.5**2 / (2 * math.pi)
    np.testing.assert_allclose(
        t.computed_hz[0], scale * np.array([1.875104, 4.694091]) ** 2, rtol=2e-6
    )
    # Hinged (sigma = 0), the rigid rotation left out: tan x = tanh x,
    # x = 3.926602, 7.068583 (Blevins, table 8-1, pinned-free).
    np.testing.assert_allclose(
        t.computed_hz[1], scale * np.array([3.926602, 7.068583]) ** 2, rtol=2e-6
    )
    assert not t.has_paper


@settings(max_examples=15, deadline=None)
@given(
    sigma=st.lists(
        st.floats(min_value=1.0, max_value=1e5), min_size=2, max_size=4, unique=True
    )
)
def test_frequencies_rise_with_stiffness_to_the_clamped_values(table1, sigma):
    # Rayleigh: a stiffer restraint cannot lower a frequency; the clamped is the bound.
    sig = sorted(sigma)
    t = frequency_table(table1, sig)
    assert np.all(np.diff(t.computed_hz, axis=0) >= -1e-9)
    assert np.all(t.computed_ratio <= 1.0 + 1e-12)


def test_markdown_and_csv_rows(table, tmp_path):
    md = table.to_markdown()
    assert md.count("\n| inf |") == 2
    assert "0.9963" in md
    path = tmp_path / "t.csv"
    table.write_csv(path)
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + 16
    assert lines[1].startswith("150,f11,1,1,")


@pytest.mark.parametrize(
    ("stiffnesses", "kwargs", "field"),
    [
        ((-1.0,), {}, "stiffnesses"),
        ((), {}, "stiffnesses"),
        ((150.0,), {"n_frequencies": 0}, "n_frequencies"),
        (
            (150.0,),
            {"n_frequencies": 3, "compare_with_paper": True},
            "compare_with_paper",
        ),
    ],
)
def test_bad_input(table1, stiffnesses, kwargs, field):
    with pytest.raises(ParameterError, match=f"`{field}`"):
        frequency_table(table1, stiffnesses, **kwargs)


def test_tip_load_fit_reproduces_the_paper_clamped_row(
    table, table1, closed_form_roots
):
    # The fitted (M_L, J_L) put into the closed form (13) (brentq, conftest) must
    # give the paper's clamped frequencies, and its elastic rows the predictions.
    fits = fit_paper_tip_loads(table1, table)
    assert [f.link for f in fits] == [1, 2]
    for fit in fits:
        link = table1.links[fit.link - 1]
        args = (
            link.linear_density,
            link.flexural_rigidity,
            fit.fitted.mass,
            fit.fitted.inertia,
            fit.fitted.coupling,
            link.length,
        )
        assert fit.success
        np.testing.assert_allclose(
            closed_form_roots(math.inf, *args),
            PAPER_TABLE2_HZ[3, 2 * fit.link - 2 : 2 * fit.link],
            rtol=1e-6,
        )
        for a, sigma in enumerate(fit.stiffnesses):
            np.testing.assert_allclose(
                closed_form_roots(sigma, *args), fit.predicted_hz[a], rtol=1e-8
            )
    # MD is kept as printed: m2 d2 + m_p l2 for link 1, 0 for link 2 (MODEL.md §2)
    np.testing.assert_allclose(
        fits[0].fitted.coupling, 0.161 * 0.575 / 2 + 0.113 * 0.575
    )
    assert fits[1].fitted.coupling == 0.0
