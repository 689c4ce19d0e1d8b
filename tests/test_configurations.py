"""The configuration catalogue: codes, footprints by forward kinematics, transitions."""

import math

import numpy as np
import pytest

from amoeba_bullet.configurations import default_catalogue
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.robot_model import DEFAULT_GEOMETRY as G


@pytest.fixture(scope="module")
def cat():
    return default_catalogue()


def test_nine_named_configurations_with_paper_codes(cat):
    assert len(cat) == 9
    assert cat["T"].code == "00" and cat["d"].code == "01"
    codes = [c.code for c in cat]
    assert len(set(int(c, 2) for c in codes)) == 9


def test_footprints_follow_from_geometry(cat):
    d, t = cat["d"].footprint, cat["T"].footprint
    # In line: three modules, four brackets and two arms end to end.
    assert d.length_m == pytest.approx(3 * G.module_length + 4 * G.arm_bracket
                                       + 2 * G.arm_length, abs=1e-6)
    assert d.width_m == pytest.approx(G.module_width, abs=1e-6)
    # Abreast: the arm reaches out a module width and a gap on each side.
    assert t.width_m == pytest.approx(2 * G.arm_length + G.module_width, abs=1e-6)
    assert d.width_m < 0.5 * t.width_m


def test_every_configuration_is_free_of_self_collision(cat):
    for c in cat:
        assert cat.self_collision(c.joint_vector()) == [], c.name


def test_transitions_between_all_pairs_are_collision_free(cat):
    for a in cat:
        for b in cat:
            path = [a.joint_vector(), *cat.transition(a.joint_vector(), b.name)]
            assert np.allclose(path[-1], b.joint_vector())
            for q0, q1 in zip(path, path[1:], strict=False):
                for t in np.linspace(0, 1, 25):
                    assert cat.self_collision(q0 + t * (q1 - q0)) == [], (a.name, b.name, t)


def test_a_straight_swing_that_collides_goes_through_in_line(cat):
    # T to its mirror swings both end modules across the centre: not straight.
    path = cat.transition(cat["T"].joint_vector(), "Tm")
    assert any(np.allclose(q, cat["d"].joint_vector()) for q in path)


def test_unknown_name_lists_valid_names(cat):
    with pytest.raises(UserInputError, match=r"unknown configuration 'X'.*T, d, Tm"):
        cat["X"]


def test_joint_target_outside_limits_is_named(cat):
    with pytest.raises(UserInputError, match=r"front_arm_tip.*outside its limits \[-1.75"):
        cat.check_joint_targets({"front_arm_tip": math.radians(120)})
    with pytest.raises(UserInputError, match=r"unknown joint 'elbow'.*front_arm_base"):
        cat.check_joint_targets({"elbow": 0.0})


def test_match_recognises_configurations(cat):
    assert cat.match(cat["pL"].joint_vector() + 0.005) == "pL"
    assert cat.match(np.array([0.3, 0.0, 0.0, 0.0])) is None
