"""Torque inputs: spec grammar, tables, piecewise-linear segments."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.exceptions import ParameterError
from flexarm.simulation.inputs import (
    TorqueTable,
    as_torque,
    bang_bang_torque,
    parse_torque_spec,
    read_torque_table,
)


def test_zero_and_constant():
    assert np.all(parse_torque_spec("zero", 3)(1.7) == 0.0)
    np.testing.assert_array_equal(
        parse_torque_spec("constant:0.1,-2", 2)(5.0), [0.1, -2.0]
    )


def test_step_is_right_continuous():
    u = parse_torque_spec("step:0.5:0.1,0", 2)
    np.testing.assert_array_equal(u(0.4999), [0.0, 0.0])
    np.testing.assert_array_equal(u(0.5), [0.1, 0.0])
    np.testing.assert_array_equal(u(9.0), [0.1, 0.0])


def test_bang_bang_levels():
    # +A on [0, TS), -A on [TS, TE), 0 after
    u = parse_torque_spec("bang-bang:0.4:0.8:0.2,-0.1", 2)
    np.testing.assert_array_equal(u(0.0), [0.2, -0.1])
    np.testing.assert_array_equal(u(0.39), [0.2, -0.1])
    np.testing.assert_array_equal(u(0.4), [-0.2, 0.1])
    np.testing.assert_array_equal(u(0.8), [0.0, 0.0])
    # the impulse of a bang-bang input is zero: integral of the linear pieces
    stops, start, value, slope = u.segments(0.0, 2.0)
    np.testing.assert_allclose(stops, [0.4, 0.8])
    widths = np.diff(np.r_[start, 2.0])
    impulse = (value * widths[:, None] + 0.5 * slope * widths[:, None] ** 2).sum(axis=0)
    np.testing.assert_allclose(impulse, 0.0, atol=1e-15)


def test_table_from_csv_is_linear_interpolation(tmp_path):
    p = tmp_path / "u.csv"
    p.write_text("t,u_1,u_2\n0,0,1\n1,2,1\n3,-2,0\n")
    u = parse_torque_spec(f"table:{p}", 2)
    ts = np.linspace(-1, 4, 51)
    # numpy's interp is an independent linear interpolator, constant outside the range
    np.testing.assert_allclose(
        u.evaluate(ts)[:, 0], np.interp(ts, [0, 1, 3], [0, 2, -2])
    )
    np.testing.assert_allclose(
        u.evaluate(ts)[:, 1], np.interp(ts, [0, 1, 3], [1, 1, 0])
    )
    # a relative path is resolved against base_dir
    rel = parse_torque_spec("table:u.csv", 2, base_dir=tmp_path)
    np.testing.assert_allclose(rel.evaluate(ts), u.evaluate(ts))


@settings(max_examples=40, deadline=None)
@given(
    knots=st.lists(st.floats(0.01, 1.0), min_size=1, max_size=6),
    vals=st.lists(st.floats(-5.0, 5.0), min_size=7, max_size=7),
    jump=st.booleans(),
)
def test_segments_reproduce_the_table(knots, vals, jump):
    # the integrator sees u = value[s] + (t - start[s]) slope[s] on piece s
    times = np.cumsum(knots)
    values = np.array(vals[: times.size])
    if jump and times.size >= 2:
        times = np.insert(times, 1, times[1])
        values = np.insert(values, 1, vals[-1])
    table = TorqueTable(times=times, values=values[:, None])
    t1 = times[-1] + 0.5
    _, start, value, slope = table.segments(0.0, t1)
    edges = np.r_[start, t1]
    for s in range(start.size):
        ts = np.linspace(edges[s], edges[s + 1], 9)[:-1]
        lin = value[s] + (ts - start[s])[:, None] * slope[s]
        np.testing.assert_allclose(lin, table.evaluate(ts), atol=1e-9)


def test_as_torque_accepts_numbers_and_callables():
    np.testing.assert_array_equal(as_torque([0.5, 0.0], 2)(3.0), [0.5, 0.0])
    f = as_torque(lambda t, q, qd: [t, 0.0], 2)
    np.testing.assert_array_equal(f(2.0, np.zeros(6), np.zeros(6)), [2.0, 0.0])


@pytest.mark.parametrize(
    "spec",
    [
        "",
        "ramp:1",
        "constant:",
        "constant:0.1",  # one value for two joints
        "constant:0.1,abc",
        "step:0.5",
        "step:-1:0,0",
        "bang-bang:0.5:0.2:1,1",  # end before switch
        "bang-bang:0.5:1,1",
        "zero:1",
    ],
)
def test_bad_specs_raise_one_line_parameter_error(spec):
    with pytest.raises(ParameterError, match="`") as info:
        parse_torque_spec(spec, 2)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("t,u_1\n0,1\n1,2\n", "columns"),  # one torque column for two joints
        ("t,u_1,u_2,u_3\n0,1,1,1\n", "columns"),
        ("t,u_1,u_2\n0,1,1\n1,1\n", "columns"),  # short row
        ("t,u_1,u_2\n0,1,1\n1,1,1\n1,2,2\n", "strictly increasing"),
        ("t,u_1,u_2\n0,1,1\n2,1,1\n1,2,2\n", "strictly increasing"),
        ("t,u_1,u_2\n0,1,x\n", "numbers"),
        ("t,u_1,u_2\n", "no data"),
    ],
)
def test_bad_tables_raise(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ParameterError, match=match) as info:
        read_torque_table(p, 2)
    assert "`torque table`" in str(info.value)
    assert "\n" not in str(info.value)


def test_bang_bang_requires_positive_times():
    with pytest.raises(ParameterError, match="switch time"):
        bang_bang_torque(0.0, 1.0, [1.0])
