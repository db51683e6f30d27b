"""Grid specs: lin/log/list values, fixed values, zip, and every refusal in one line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm.exceptions import ParameterError
from flexarm.io.preset_arms import tekweme_two_link
from flexarm.sweep.grid import grid_index
from flexarm.sweep.spec import SweepSpec, parse_values


def test_lin_and_log_include_both_ends():
    lin, spacing = parse_values("payload.mass", "lin:0:0.5:11")
    assert spacing == "lin"
    # evenly spaced by definition: A + k (B - A) / (N - 1)
    np.testing.assert_allclose(lin, [0.05 * k for k in range(11)], rtol=0, atol=1e-16)
    assert lin[0] == 0.0
    assert lin[-1] == 0.5
    log, spacing = parse_values("joints.1.stiffness", "log:1:1e5:50")
    assert spacing == "log"
    assert len(log) == 50
    # geometric by definition: 10 ** (5 k / 49), both ends exact
    np.testing.assert_allclose(log, [10 ** (5 * k / 49) for k in range(50)], rtol=1e-14)
    assert log[0] == 1.0
    assert log[-1] == 1e5
    assert parse_values("x", "log:2:8:1") == ((2.0,), "log")


def test_list_keeps_inf_and_words():
    arm = tekweme_two_link()
    spec = SweepSpec.build(
        arm,
        {"joints.*.stiffness": "list:150,inf", "shaper": "list:zv,zvd",
         "move.time": "1", "move.target.*": 0.5},
        "residual_vibration",
    )  # fmt: skip
    assert spec.shape == (2, 2)
    assert spec.point(1) == (150.0, "zvd")
    assert spec.point(2)[0] == math.inf
    assert [p.path for p in spec.fixed] == ["move.time", "move.target.*"]


def test_points_by_index_in_product_and_zip_order():
    # C order, the last parameter fastest (as numpy.unravel_index)
    for i in range(24):
        assert grid_index((2, 3, 4), i) == tuple(
            int(k) for k in np.unravel_index(i, (2, 3, 4))
        )
    arm = tekweme_two_link()
    zipped = SweepSpec.build(
        arm, {"joints.1.stiffness": "list:1,2,3", "payload.mass": "lin:0:1:3"},
        "link_frequencies", zip=True,
    )  # fmt: skip
    assert zipped.dims == ("point",)
    assert len(zipped) == 3
    assert zipped.point(2) == (3.0, 1.0)
    big = SweepSpec.build(
        arm, {"joints.1.stiffness": "log:1:1e5:1000", "payload.mass": "lin:0:1:100"},
        "link_frequencies",
    )  # fmt: skip
    assert len(big) == 100_000  # made by index, never built
    assert big.point(99_999) == (1e5, 1.0)
    assert big.arm_at(99_999).joints[0].stiffness == 1e5


@pytest.mark.parametrize(
    ("params", "zip_", "message"),
    [
        (
            {"joints.3.stiffness": "list:1"},
            False,
            "unknown key path 'joints.3.stiffness'",
        ),
        ({"joint.1.stiffness": "list:1"}, False, "unknown key path"),
        ({"joints.1.stiffness": "log:1:1e5"}, False, "does not parse"),
        (
            {"joints.1.stiffness": "lin:0:1:0"},
            False,
            "N of 'lin:0:1:0' must be an integer >= 1",
        ),
        ({"joints.1.stiffness": "lin:0:1:2.5"}, False, "integer >= 1"),
        ({"joints.1.stiffness": "log:0:1e5:5"}, False, "A > 0"),
        ({"joints.1.stiffness": "lin:a:1:5"}, False, "A must be a number"),
        ({"joints.1.stiffness": "geo:1:2:3"}, False, "does not parse"),
        ({"joints.1.stiffness": "list:"}, False, "one or more values"),
        ({"joints.1.stiffness": "list:-1"}, False, "joints.1.stiffness"),
        ({"shaper": "list:zv,zzz"}, False, "`shaper` must be one of"),
        ({"servo.kp.3": "list:1"}, False, "numbered from 1 to 2"),
        (
            {"joints.1.stiffness": "list:1,2", "payload.mass": "list:0,1,2"},
            True,
            "--zip",
        ),
        (
            {"joints.*.stiffness": "list:1,2", "joints.1.stiffness": "3"},
            False,
            "same value",
        ),
        ({"payload.mass": "0.1"}, False, "at least one swept parameter"),
    ],
)
def test_bad_specs_are_refused_by_name(params, zip_, message):
    with pytest.raises(
        ParameterError, match=".*".join(map(__import__("re").escape, [message]))
    ):
        SweepSpec.build(tekweme_two_link(), params, "link_frequencies", zip=zip_)


def test_outputs_that_need_settings_say_so():
    arm = tekweme_two_link()
    with pytest.raises(ParameterError, match=r"servo\.kp"):
        SweepSpec.build(arm, {"payload.mass": "list:0,1"}, "whole_arm_servo")
    with pytest.raises(ParameterError, match=r"move\.target"):
        SweepSpec.build(arm, {"payload.mass": "list:0,1"}, "move")
    with pytest.raises(ParameterError, match="unknown output 'frequencies'"):
        SweepSpec.build(arm, {"payload.mass": "list:0,1"}, "frequencies")
