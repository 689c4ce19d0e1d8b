"""The sense-plan-act loop on both engines, its result fields and determinism."""

import json
import math

import numpy as np
import pytest

from amoeba_bullet.commands.params import parse_params
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.simulation import Simulation

RESULT_KEYS = {
    "status", "planner", "engine", "seed", "scene", "params", "path_length_m",
    "straight_line_m", "oracle_length_m", "decisions", "sim_time_s", "wall_time_s",
    "reconfigurations", "deadlocks", "boundary_following_decisions", "memory_returns",
    "min_clearance_m", "contacts_with_scene", "final_distance_m", "state_counts",
    "final_configuration", "unreachable_reason",
}


def _strip(result):
    return {k: v for k, v in result.items() if k != "wall_time_s"}


def test_planar_run_has_every_result_field():
    with Simulation("narrow-passage", planner="shape-shifting", engine="planar") as sim:
        rec = sim.step()
        assert rec.index == 0 and rec.n_points > 0
        result = sim.run()
    assert RESULT_KEYS <= set(result)
    assert result["status"] == "reached"  # the README: 10 of 10 seeds reach it
    assert result["straight_line_m"] == pytest.approx(10.0)
    # the oracle's executable path ends within the goal tolerance of the goal
    tolerance = result["params"]["goal_tolerance_m"]
    assert result["straight_line_m"] - tolerance <= result["oracle_length_m"]
    assert result["decisions"] == sum(result["state_counts"].values())
    json.dumps(result)  # serialisable


def test_same_seed_same_planar_result():
    a = Simulation("narrow-passage", planner="shape-shifting", engine="planar", seed=3).run()
    b = Simulation("narrow-passage", planner="shape-shifting", engine="planar", seed=3).run()
    assert _strip(a) == _strip(b)


def test_params_reach_the_planner_by_symbol_and_name():
    sim = Simulation("narrow-passage", engine="planar", params={"c3": 12, "d_s": 0.12})
    assert sim.result()["params"]["safe_distance_m"] == pytest.approx(0.12)


@pytest.mark.parametrize("kwargs, match", [
    ({"planner": "dijkstra"}, "unknown planner 'dijkstra'"),
    ({"configuration": "Z"}, "unknown configuration 'Z'"),
    ({"engine": "mujoco"}, "unknown engine 'mujoco'"),
    ({"params": {"c3": 0}}, "c3"),
    ({"params": {"warp": 1}}, "warp"),
])
def test_bad_input_is_a_clear_error(kwargs, match):
    with pytest.raises(UserInputError, match=match):
        Simulation("narrow-passage", **{"engine": "planar", **kwargs})


def test_unreadable_scene_is_a_clear_error(tmp_path):
    with pytest.raises(UserInputError, match="nope"):
        Simulation(str(tmp_path / "nope.yaml"), engine="planar")


def test_parse_params():
    assert parse_params(["c3=16", "d_s=0.1", "x=true"]) == {"c3": 16, "d_s": 0.1, "x": True}
    for bad in ("c3", "=1", "c3=abc"):
        with pytest.raises(UserInputError, match="--param"):
            parse_params([bad])


@pytest.mark.slow
def test_bullet_run_actuates_and_is_deterministic():
    kw = dict(planner="shape-shifting", engine="bullet", seed=0, max_decisions=25)
    with Simulation("narrow-passage", **kw) as sim:
        a = sim.run()
        q = np.array([[r[f"q_{i}"] for i in range(4)] for r in sim.trajectory])
    with Simulation("narrow-passage", **kw) as sim:
        b = sim.run()
    assert _strip(a) == _strip(b)
    assert a["path_length_m"] > 1.0
    # The robot changes to "d" before the gap within these decisions, and the joint angles
    # recorded from physics sweep from the T shape (about 1.57 rad) towards in line.
    assert any(r["ok"] and r["to"] == "d" for r in a["reconfigurations"]), a
    assert np.ptp(q[:, 0]) > 1.0


@pytest.mark.slow
def test_reused_context_gives_the_same_run():
    from amoeba_bullet.simulation import BulletContext, load_scene

    scene = load_scene("narrow-passage")
    kw = dict(planner="fixed", engine="bullet", seed=1, max_decisions=8)
    fresh = Simulation(scene, **kw).run()
    ctx = BulletContext(scene, "T")
    try:
        Simulation(scene, context=ctx, **kw).run()
        again = Simulation(scene, context=ctx, **kw).run()
    finally:
        ctx.close()
    assert _strip(fresh) == _strip(again)
    assert math.isfinite(fresh["path_length_m"])


def _demo_building():
    from amoeba_bullet.commands.demo_cmd import DEMO_BUILDING
    from amoeba_bullet.scene import generate_building

    params = {k: v for k, v in DEMO_BUILDING.items() if k != "seed"}
    scene, _ = generate_building(DEMO_BUILDING["seed"], **params)
    return scene


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["bullet", "planar"])
def test_generated_building_reached_with_an_actuated_reconfiguration(engine, tmp_path):
    from amoeba_bullet.run_output import write_run

    with Simulation(_demo_building(), planner="shape-shifting", engine=engine,
                    max_time_s=400) as sim:
        sim.run()
        result = write_run(sim, tmp_path)
        q = np.array([[r[f"q_{i}"] for i in range(4)] for r in sim.trajectory])
    assert result["status"] == "reached", result
    assert any(r["ok"] and r["to"] == "d" for r in result["reconfigurations"])
    for name in ("result.json", "trajectory.csv", "path.png", "distance.png"):
        assert (tmp_path / name).stat().st_size > 0
    if engine == "bullet":
        # The joint angles recorded from physics sweep from the T shape to in line and back.
        assert np.ptp(q[:, 0]) > 1.4 and q[:, 0].min() < 0.05
    # the planner kept its clearance d_s at every position it drove to
    assert result["min_clearance_m"] > result["params"]["safe_distance_m"]


def test_demo_fixed_shape_turns_round_in_dead_ends_and_ends_unreachable():
    """The demo's travelling shape has no way to the goal: the fixed T goes round its
    boundary each way and says so (it took 521 decisions while a dead end's turn round left
    the direction of following pointing into the dead end, 67 now)."""
    from planner.geometry import wrap_angle

    sim = Simulation(_demo_building(), planner="fixed", engine="planar", max_decisions=400)
    turns = 0
    while not sim.done():
        rec = sim.step()
        episode = sim.planner.episode
        if rec.reason and "dead_end" in rec.reason and episode is not None and \
                rec.moved_m > 0.05:
            new = sim.engine.pose()
            motion = math.atan2(new[1] - rec.pose[1], new[0] - rec.pose[0])
            # the direction of following is the way the robot turned round to
            assert abs(wrap_angle(episode.direction - motion)) <= math.pi / 2, rec.index
            turns += 1
    result = sim.result()
    assert turns > 0
    assert result["status"] == "unreachable", result["status"]
    assert result["decisions"] < 150, result["decisions"]


def test_oracle_length_follows_the_map_not_the_scene_name():
    from amoeba_bullet.scene import generate_building

    a, _ = generate_building(9, extent=(12.0, 8.0), rooms=(2, 2), d_only_rooms=0,
                             n_d_gaps=1, start_goal="across_d_gap")
    b, _ = generate_building(9)  # same name, another building
    assert a.name == b.name
    la = Simulation(a, engine="planar").oracle_length()
    lb = Simulation(b, engine="planar").oracle_length()
    assert la != lb


@pytest.mark.parametrize("engine", ["planar", "bullet"])
def test_start_where_the_robot_overlaps_a_wall_is_refused(tmp_path, engine):
    import yaml

    from amoeba_bullet.cli import main

    # the start point is free, but "T" (0.67 m long) reaches into the 0.2 m boundary wall
    scene = {"name": "tight", "size": [6.0, 4.0], "boundary": {"height": 1.0, "thickness": 0.2},
             "start": {"xy": [0.45, 2.0], "yaw_deg": 0}, "goal": {"xy": [5.0, 2.0]}}
    path = tmp_path / "tight.yaml"
    path.write_text(yaml.safe_dump(scene))
    with pytest.raises(UserInputError, match=r"start.xy \[0.45, 2\].*'T' .*overlaps"):
        Simulation(path, engine=engine)
    assert main(["run", "--scene", str(path), "--engine", engine, "--out",
                 str(tmp_path / "out")]) == 2
    scene["start"]["xy"] = [0.7, 2.0]  # the robot's half length and the wall clear
    path.write_text(yaml.safe_dump(scene))
    with Simulation(path, engine=engine, max_decisions=1) as sim:
        sim.run()


def test_a_scene_built_in_code_is_checked_like_a_file():
    from amoeba_bullet.scene import Pose2D, Scene

    outside = Scene(name="direct", size=(10.0, 6.0), start=Pose2D((1.0, 3.0), 0.0),
                    goal=Pose2D((12.0, 3.0), 0.0))
    with pytest.raises(UserInputError, match=r"goal.xy: \[12.0, 3.0\] lies outside the floor"):
        Simulation(outside, engine="planar")
    with pytest.raises(UserInputError, match="expected a Scene, a scene file or a preset"):
        Simulation({"name": "x"}, engine="planar")


def test_travelling_configuration_reaches_the_planner():
    with Simulation("narrow-passage", engine="planar", max_decisions=1,
                    params={"travelling_configuration": "d"}) as sim:
        assert sim.fp_catalogue.travelling == "d"
        assert sim.result()["params"]["travelling_configuration"] == "d"
    with pytest.raises(UserInputError, match="travelling_configuration 'Q'"):
        Simulation("narrow-passage", engine="planar", params={"travelling_configuration": "Q"})


def test_planar_trajectory_records_the_shapes_arm_angles():
    with Simulation("narrow-passage", planner="shape-shifting", engine="planar",
                    max_decisions=12) as sim:
        sim.run()
        rows = sim.trajectory
    by_shape = {r["configuration"]: [r[f"q_{i}"] for i in range(4)] for r in rows}
    assert by_shape["T"] == pytest.approx([1.5708] * 4, abs=1e-4)
    assert by_shape["d"] == pytest.approx([0.0] * 4, abs=1e-4)  # it changes to "d" for the gap
