"""A planner written outside the package runs through the one loop in both engines and from
the command line; a bad --planner is one line; a planner's "unreachable" ends the run."""

import json
import math
import re
from pathlib import Path

import pytest
import yaml

from amoeba_bullet.cli import main
from amoeba_bullet.errors import UserInputError
from amoeba_bullet.simulation import Simulation
from planner.base import Planner
from planner.observation import Decision, PlannerState

HERE = Path(__file__).resolve()
README = HERE.parents[1] / "README.md"


class StraightPlanner(Planner):
    """Half a metre a decision straight at the goal, in the shape the robot is in."""

    name = "straight"

    def decide(self, obs):
        x, y, yaw = obs.pose
        gx, gy = obs.goal
        dist = math.hypot(gx - x, gy - y)
        step = min(0.5, dist)
        heading = math.atan2(gy - y, gx - x) if dist > 1e-9 else yaw
        target = (x + step * math.cos(heading), y + step * math.sin(heading))
        return Decision(target, obs.configuration, PlannerState.REACHING_GOAL, heading)


class GiveUpPlanner(StraightPlanner):
    """Drives two steps, then says the goal cannot be reached."""

    def decide(self, obs):
        if self.decision_count >= 2:
            return Decision(obs.pose[:2], obs.configuration, PlannerState.REACHING_GOAL,
                            obs.pose[2], unreachable="closed room (test)")
        self.decision_count += 1
        return super().decide(obs)


class NoDecide:
    def reset(self, start_pose, goal_xy, configuration=None):
        pass


@pytest.fixture
def room(tmp_path):
    scene = {"name": "room", "size": [8.0, 4.0], "boundary": {"height": 1.0, "thickness": 0.2},
             "start": {"xy": [1.2, 2.0], "yaw_deg": 0}, "goal": {"xy": [4.2, 2.0]}}
    path = tmp_path / "room.yaml"
    path.write_text(yaml.safe_dump(scene))
    return path


@pytest.mark.parametrize("engine", ["planar", pytest.param("bullet", marks=pytest.mark.slow)])
@pytest.mark.parametrize("how", ["class", "object", "spec"])
def test_own_planner_reaches_the_goal(room, engine, how):
    spec = {"class": StraightPlanner, "spec": f"{HERE}:StraightPlanner"}.get(how)
    if how == "object":
        from amoeba_bullet.simulation import planner_catalogue

        spec = StraightPlanner(planner_catalogue(), seed=0)
    with Simulation(room, planner=spec, engine=engine, max_decisions=40) as sim:
        result = sim.run()
    assert result["status"] == "reached", result
    assert result["planner"] == "straight"
    # 3 m less the arrival tolerance (0.3 m + 0.05 m), more for the tracks' wiggle
    assert 2.6 <= result["path_length_m"] <= 3.6
    assert result["decisions"] >= 6  # half a metre a decision over 3 m


@pytest.mark.parametrize("engine", ["planar", pytest.param("bullet", marks=pytest.mark.slow)])
def test_cli_runs_a_planner_from_a_file(room, tmp_path, engine, capsys):
    out = tmp_path / "out"
    assert main(["run", "--scene", str(room), "--planner", f"{HERE}:StraightPlanner",
                 "--engine", engine, "--max-decisions", "40", "--out", str(out)]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "reached" and result["planner"] == "straight"


@pytest.mark.parametrize("engine", ["planar", pytest.param("bullet", marks=pytest.mark.slow)])
def test_unreachable_ends_the_run_with_its_reason(room, engine):
    with Simulation(room, planner=GiveUpPlanner, engine=engine, max_decisions=40) as sim:
        result = sim.run()
    assert result["status"] == "unreachable"
    assert result["unreachable_reason"] == "closed room (test)"
    assert result["decisions"] == 3  # two steps, then the verdict, which is not executed
    assert 0.9 <= result["path_length_m"] <= 1.1


@pytest.mark.parametrize("value, match", [
    ("tests/nowhere.py:X", r"no file tests/nowhere.py"),
    ("no_such_module_xyz:X", r"cannot import module 'no_such_module_xyz'"),
    (f"{HERE}:Missing", r"has no 'Missing'"),
    (f"{HERE}:NoDecide", r"has no decide\(\)"),
    ("json:dumps", r"has no reset\(\) or decide\(\)"),
    ("dijkstra", r"unknown planner 'dijkstra'"),
])
def test_bad_planner_is_one_line(room, tmp_path, capsys, value, match):
    with pytest.raises(UserInputError, match=match):
        Simulation(room, planner=value, engine="planar")
    assert main(["run", "--scene", str(room), "--planner", value, "--engine", "planar",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and re.search(match, err), err


def test_the_readme_example_planner_runs(room):
    text = README.read_text(encoding="utf-8")
    block = re.search(r"<!-- example planner -->\s*```python\n(.*?)```", text, re.S)
    assert block, "README has no example planner block"
    code = block.group(1)
    assert len(code.strip().splitlines()) <= 25
    namespace: dict = {}
    exec(compile(code, "README example", "exec"), namespace)  # noqa: S102
    with Simulation(room, planner=namespace["GoalSeeker"], engine="planar",
                    max_decisions=60) as sim:
        assert sim.run()["status"] == "reached"


def test_batch_runs_a_planner_from_a_file(room, tmp_path):
    from amoeba_bullet.batch import check_spec, run_batch

    spec = check_spec({"scenes": [str(room)], "planners": [f"{HERE}:StraightPlanner"],
                       "seeds": 2, "engine": "planar", "max_decisions": 40})
    run_batch(spec, tmp_path / "sweep", workers=1, progress=False)
    rows = [json.loads(x) for x in (tmp_path / "sweep" / "results.jsonl").read_text()
            .splitlines()]
    assert [r["status"] for r in rows] == ["reached", "reached"]
    with pytest.raises(UserInputError, match="no file"):
        check_spec({"scenes": [str(room)], "planners": ["nowhere.py:X"]}, base_dir=tmp_path)
