"""Arm-file key paths (flexarm.io.key_paths): each path sets the key the arm file names.

The reference for every setter is the arm file itself: the example file with the one
line edited by hand, read by `load_arm`.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from flexarm.exceptions import ParameterError
from flexarm.io.arm_file import load_arm
from flexarm.io.key_paths import KEY_PATHS, get_value, parse_key_path, set_values

EXAMPLE = Path(__file__).parents[2] / "examples" / "tekweme_two_link.toml"


@pytest.fixture(scope="module")
def arm():
    return load_arm(EXAMPLE)


def _edited(tmp_path: Path, old: str, new: str, count: int = 1):
    text = EXAMPLE.read_text()
    assert text.count(old) >= count
    out = tmp_path / "edited.toml"
    out.write_text(text.replace(old, new, count))
    return load_arm(out)


@pytest.mark.parametrize(
    ("path", "value", "old", "new", "count"),
    [
        # joint 2 is the second [[joints]] table: its stiffness line is the 2nd one
        ("joints.*.stiffness", 300.0, "stiffness = 150.0 ", "stiffness = 300.0 ", 2),
        ("joints.2.hub_mass", 0.5, "hub_mass = 0.347", "hub_mass = 0.5", 1),
        (
            "links.1.flexural_rigidity",
            7.0,
            "flexural_rigidity = 5.434  # N m^2, (EI)_1",
            "flexural_rigidity = 7.0",
            1,
        ),
        ("links.2.mass", 0.2, "mass = 0.161", "mass = 0.2", 1),
        ("payload.mass", 0.25, "mass = 0.113", "mass = 0.25", 1),
        ("links.*.modes", 4, "modes = 2", "modes = 4", 2),
    ],
)
def test_a_key_path_sets_what_the_file_line_sets(
    arm, tmp_path, path, value, old, new, count
):
    expected = _edited(tmp_path, old, new, count)
    got = set_values(arm, {path: value})
    assert got.links == expected.links
    assert got.joints == expected.joints
    assert got.payload == expected.payload


def test_joints_are_numbered_from_one(arm):
    got = set_values(arm, {"joints.2.stiffness": "inf"})
    assert [j.stiffness for j in got.joints] == [150.0, math.inf]
    assert get_value(got, "joints.2.stiffness") == math.inf
    assert get_value(got, "joints.*.stiffness") == (150.0, math.inf)
    assert parse_key_path("links.1.length", arm).indices == (0,)


def test_length_keeps_the_section_and_mass_keeps_the_length(arm):
    longer = set_values(arm, {"links.2.length": 2 * arm.links[1].length})
    assert longer.links[1].linear_density == arm.links[1].linear_density
    assert longer.links[1].flexural_rigidity == arm.links[1].flexural_rigidity
    assert longer.links[1].mass == pytest.approx(2 * arm.links[1].mass, rel=1e-15)
    heavier = set_values(arm, {"links.1.mass": 0.33})
    assert heavier.links[0].length == arm.links[0].length
    assert heavier.links[0].mass == pytest.approx(0.33, rel=1e-15)


def test_every_form_parses_on_a_two_link_arm(arm):
    for form in KEY_PATHS:
        for n in ("1", "2", "*"):
            path = form.replace(".N.", f".{n}.")
            key = parse_key_path(path, arm)
            assert key.unit
            if ".N." not in form:
                break


@pytest.mark.parametrize(
    ("values", "match"),
    [
        ({"joints.3.stiffness": 1.0}, "numbered from 1 to 2"),
        ({"joints.0.stiffness": 1.0}, "numbered from 1 to 2"),
        ({"links.1.colour": 1.0}, "links keys"),
        ({"payload.length": 1.0}, "payload keys"),
        ({"links.1.modes": 2.5}, "`links.1.modes` must be an integer"),
        ({"joints.1.stiffness": -1.0}, r"`joints.1.stiffness` must be in \[0, inf\]"),
        ({"links.2.length": 1e-300}, r"`links.2.length` must be in \[1e-09"),
        ({"payload.mass": "heavy"}, "`payload.mass` must be a number"),
        ({"links.1.tip_load.mass": 1.0}, "no tip_load override"),
    ],
)
def test_refusals_name_the_key_path(arm, values, match):
    with pytest.raises(ParameterError, match=match):
        set_values(arm, values)
