"""Reconfiguration sweep envelopes: the catalogue, the planar world and the planner."""

import math

import numpy as np
import pytest

from planner import make_planner
from planner.footprint import Footprint, FootprintCatalogue
from planner.observation import Decision, Observation, PlannerState
from planner.params import PlannerParams
from planner.planar_world import PlanarWorld, run_episode
from planner.scenarios import EXAMPLE_FOOTPRINTS, box, fig9_narrow_gap

SWEEPS = {("T", "d"): Footprint("T<->d", "0", 2.60, 1.84)}
D_S = PlannerParams().safe_distance_m


def swept_catalogue():
    return FootprintCatalogue(EXAMPLE_FOOTPRINTS, travelling="T", sweeps=SWEEPS)


def test_default_sweep_holds_both_footprints(catalogue):
    env = catalogue.sweep("T", "d")
    assert (env.length_m, env.width_m) == pytest.approx((2.56, 1.08))
    assert catalogue.sweep("d", "T").length_m == pytest.approx(2.56)
    env = catalogue.sweep("T", "L")  # L is offset (0.3, 0.1)
    assert env.offset_m[0] == pytest.approx(0.3) and env.length_m == pytest.approx(1.6)
    assert env.width_m == pytest.approx(1.09)  # y from -0.54 (T) to 0.55 (L)
    assert catalogue.sweep("T", "T") is catalogue["T"]


def test_given_sweep_serves_both_directions():
    cat = swept_catalogue()
    assert cat.sweep("T", "d").width_m == pytest.approx(1.84)
    assert cat.sweep("d", "T").width_m == pytest.approx(1.84)
    assert cat.sweep("T", "s").width_m == pytest.approx(1.08)  # missing pair: default
    with pytest.raises(ValueError, match="unknown configuration"):
        FootprintCatalogue(EXAMPLE_FOOTPRINTS, sweeps={("T", "x"): SWEEPS[("T", "d")]})
    with pytest.raises(ValueError, match="Footprint"):
        FootprintCatalogue(EXAMPLE_FOOTPRINTS, sweeps={("T", "d"): (1, 2)})


def test_world_rejects_a_reconfiguration_whose_sweep_hits():
    cat = swept_catalogue()
    world = PlanarWorld([box(1.0, -2.0, 1.3, 2.0)], (-5, -5, 5, 5))
    # along the wall, 0.8 m from it, d itself fits (its sides 0.64 m off) but the envelope
    # (1.84 m wide, 0.92 m each side) overlaps the wall
    dec = Decision((0.2, 0.0), "d", PlannerState.NARROW_SPACE, heading_rad=math.pi / 2)
    assert world.clearance((0.2, 0.0), cat["d"], math.pi / 2) > 0.5
    res = world.step((0.2, 0.0, math.pi / 2), "T", dec, cat)
    assert res.collided and res.reconfiguration_ok is False and res.configuration == "T"
    # far from the wall the same change is made
    dec = Decision((-2.0, 0.0), "d", PlannerState.NARROW_SPACE, heading_rad=0.0)
    res = world.step((-2.0, 0.0, 0.0), "T", dec, cat)
    assert res.reconfiguration_ok and res.configuration == "d" and not res.collided


def test_planner_reconfigures_only_where_the_sweep_is_clear():
    cat = swept_catalogue()
    sc = fig9_narrow_gap()
    world = sc.world()
    through = 0
    for seed in range(6):
        pl = make_planner("shape-shifting", cat, seed=seed)
        rec = run_episode(world, pl, sc.start_pose, sc.goal, max_decisions=400,
                          record_decisions=True)
        assert rec.contacts_with_scene == 0
        for i, dec in enumerate(rec.decision_list):
            old = rec.configurations[i]
            if dec.configuration != old:
                pose = rec.path[i]
                turn_first = cat[old].bounding_radius_m <= cat[dec.configuration].bounding_radius_m
                heading = dec.heading_rad if turn_first else rec.headings[i]
                env = cat.sweep(old, dec.configuration)
                assert world.clearance(pose, env, heading) >= D_S - 0.01
        through += rec.status == "reached" and rec.reconfiguration_count > 0 and \
            rec.boundary_following_decisions == 0
    assert through >= 4  # it backs off to reconfigure and passes the gap


def test_plan_backs_off_to_a_reconfiguration_position():
    cat = swept_catalogue()
    world = PlanarWorld([box(1.0, -3.0, 1.2, -0.35), box(1.0, 0.35, 1.2, 3.0)], (-5, -4, 6, 4))
    pl = make_planner("shape-shifting", cat, seed=0)
    pose = (0.2, 0.0, 0.0)  # 0.8 m before the wall: the T<->d envelope has no room here
    pl.reset(pose, (4.0, 0.0), "T")
    obs = world.observe(pose, "T", (4.0, 0.0))
    dec = pl.decide(obs)
    assert dec.configuration == "T" and dec.info.get("plan") == "to_reconfiguration_position"
    assert dec.target_xy[0] < pose[0]
    res = world.step(pose, "T", dec, cat)
    dec2 = pl.decide(world.observe(res.pose, "T", (4.0, 0.0)))
    assert dec2.configuration == "d"
    assert world.clearance(res.pose[:2], cat.sweep("T", "d"), dec2.heading_rad) >= D_S


def test_observation_api_unchanged():
    obs = Observation((0, 0, 0), "T", np.zeros((0, 2)), (1, 0), last_reconfiguration_ok=False)
    assert obs.last_reconfiguration_ok is False
