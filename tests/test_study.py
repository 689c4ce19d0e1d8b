"""The navigation study: a small one runs, writes its page and figures, and resumes."""

import json
from pathlib import Path

from amoeba_bullet.study import StudyPlan, planner_rows, run_study, scene_key

SCENES = Path(__file__).resolve().parents[1] / "assets" / "scenes"


def test_a_small_study_writes_its_page_and_resumes(tmp_path):
    plan = StudyPlan(buildings=1, bullet_buildings=1, presets=("narrow-passage",),
                     planar_planners=("shape-shifting", "fixed"), max_decisions=120,
                     workers=1)
    page = run_study(tmp_path, plan, engines=("planar",), progress=False)
    text = page.read_text()
    assert "| shape-shifting |" in text and "| fixed |" in text
    for name in ("success.png", "path_ratio.png"):
        assert (tmp_path / name).stat().st_size > 1000
    lines = (tmp_path / "runs-planar" / "results.jsonl").read_text().splitlines()
    assert len(lines) == 4  # 2 scenes x 2 planners
    run_study(tmp_path, plan, engines=("planar",), progress=False)  # nothing left to run
    assert (tmp_path / "runs-planar" / "results.jsonl").read_text().splitlines() == lines
    rows = {r["planner"]: r for r in planner_rows([json.loads(x) for x in lines])}
    assert rows["shape-shifting"]["runs"] == 2
    assert 0 <= rows["shape-shifting"]["success"] <= 1


def test_success_counts_only_goals_the_oracle_reaches():
    base = {"path_length_m": 12.0, "decisions": 10, "reconfigurations": [],
            "boundary_following_decisions": 0, "memory_returns": 0, "min_clearance_m": 0.2}
    results = [
        {**base, "planner": "p", "status": "reached", "oracle_length_m": 10.0},
        {**base, "planner": "p", "status": "timeout", "oracle_length_m": 8.0},
        {**base, "planner": "p", "status": "unreachable", "oracle_length_m": None},
    ]
    (row,) = planner_rows(results)
    assert (row["reachable"], row["reached"]) == (2, 1)
    assert row["success"] == 0.5
    assert row["ratio_median"] == 1.2
    assert row["statuses"] == {"reached": 1, "timeout": 1, "unreachable": 1}


def _ref(scene, planner, status, oracle=10.0, oracle_t=10.0):
    """A run as the batch writes it, with the fields :func:`scene_key` reads."""
    return {"planner": planner, "status": status, "scene_label": scene,
            "scene_ref": ["generated", scene], "grid": {},
            "run_key": json.dumps({"configuration": None, "planner": planner}),
            "path_length_m": 12.0, "decisions": 10, "reconfigurations": [],
            "boundary_following_decisions": 0, "memory_returns": 0, "min_clearance_m": 0.1,
            "oracle_length_m": oracle, "oracle_length_in_start_shape_m": oracle_t}


def test_success_at_the_safe_distance_counts_the_goals_the_stricter_oracle_reaches():
    from amoeba_bullet.study import below_safe_distance, markdown

    results = [_ref("a", "shape-shifting", "reached", oracle_t=None),
               _ref("b", "shape-shifting", "unreachable", oracle_t=None),
               _ref("c", "shape-shifting", "timeout"),
               _ref("a", "fixed", "unreachable", oracle_t=None),
               _ref("b", "fixed", "unreachable", oracle_t=None),
               _ref("c", "fixed", "reached")]
    # b's goal: the oracle reaches it with every shape, but not keeping d_s to the cells
    reach = {scene_key(results[0]): (True, False), scene_key(results[1]): (False, False),
             scene_key(results[2]): (True, True)}
    assert scene_key(results[0]) == scene_key(results[3])  # the planner does not count
    loose = {r["planner"]: r for r in planner_rows(results)}
    assert loose["shape-shifting"]["success"] == 1 / 3
    assert loose["shape-shifting"]["reachable_at_ds"] is None
    rows = planner_rows(results, reach)
    by = {r["planner"]: r for r in rows}
    ss, fx = by["shape-shifting"], by["fixed"]
    assert (ss["reachable"], ss["reached"], ss["reachable_at_ds"]) == (3, 1, 2)
    assert ss["success"] == 1 / 3 and ss["success_at_ds"] == 0.5  # a of a and c
    assert (fx["reachable"], fx["reachable_at_ds"], fx["success_at_ds"]) == (1, 1, 1.0)
    table = markdown(rows, "t")
    assert "| success | at d_s | success at d_s |" in table
    assert "| shape-shifting | 3 | 3 | 1 | 33 % | 2 | 50 % |" in table
    assert "| at d_s |" not in markdown(planner_rows(results), "t")
    sentence = below_safe_distance(results, reach)
    assert sentence.startswith("1 goal the oracle reaches but not keeping d_s")
    assert "b (shape-shifting unreachable)" in sentence
    assert below_safe_distance(results[2:3], reach) is None


def test_goals_are_checked_at_the_safe_distance_in_their_scenes():
    from amoeba_bullet.study import reach_at_safe_distance

    def run(ref):
        return {"planner": "fixed", "scene_label": "s", "scene_ref": ref, "grid": {},
                "run_key": json.dumps({"configuration": None})}
    preset = run(["file", str(SCENES / "narrow-passage" / "narrow-passage.yaml")])
    moved = run(["file", str(SCENES / "no-such-scene.yaml")])
    reach = reach_at_safe_distance([preset, moved])
    assert reach == {scene_key(preset): (True, True)}  # the moved file is left out


def _run(planner, scene, status, path, bf=0, oracle=10.0, oracle_t=10.0):
    return {"planner": planner, "scene_label": scene, "status": status,
            "path_length_m": path, "boundary_following_decisions": bf,
            "oracle_length_m": oracle, "oracle_length_in_start_shape_m": oracle_t}


def test_the_claims_are_read_from_the_runs_and_say_whether_they_hold():
    from amoeba_bullet.study import claims

    results = [
        # a goal only the narrow shape reaches: shape-shifting gets there, the T cannot
        _run("shape-shifting", "a", "reached", 12.0, bf=5, oracle_t=None),
        _run("fixed", "a", "unreachable", 30.0, bf=40, oracle_t=None),
        _run("shape-shifting-no-memory", "a", "reached", 14.0, bf=9, oracle_t=None),
        # both reach: shorter with the shape change on b, the same path on c
        _run("shape-shifting", "b", "reached", 8.0, bf=0),
        _run("fixed", "b", "reached", 16.0, bf=20),
        _run("shape-shifting-no-memory", "b", "reached", 8.0, bf=3),
        _run("shape-shifting", "c", "reached", 9.0),
        _run("fixed", "c", "reached", 9.0),
        _run("shape-shifting-no-memory", "c", "reached", 9.0),
    ]
    text = "\n".join(claims(results))
    assert "of the 1 goals" in text and "shape-shifting reaches 1, the fixed T 0" in text
    assert "shorter than the fixed T's on 1, the same (within 1 %) on 1 and longer on 0" in text
    assert "with it against 4 without" in text  # (5 + 0 + 0) / 3 against (9 + 3 + 0) / 3
    assert "does not hold" not in text
    results[3] = _run("shape-shifting", "b", "reached", 20.0)  # now longer than the T's
    results[2] = _run("shape-shifting-no-memory", "a", "reached", 14.0, bf=0)
    text = "\n".join(claims(results))
    shorter = [x for x in text.splitlines() if x.startswith("- Shorter paths")][0]
    memory = [x for x in text.splitlines() if x.startswith("- Less boundary")][0]
    assert "longer on 1" in shorter and "does not hold" in shorter
    assert "does not hold" in memory
    assert "fewer on 1 buildings, the same on 1, more on 1" in memory
    assert "a alone adds 5 (reached with the memory, reached without)" in memory
    assert claims([r for r in results if r["planner"] == "fixed"]) == []


def test_physics_checks_name_the_deepest_run_and_the_target():
    from amoeba_bullet.study import physics_checks

    assert physics_checks([{"planner": "p", "status": "reached", "max_penetration_m": None}]) \
        is None  # the planar engine measures none
    runs = [{"planner": "p", "scene": "a", "status": "reached", "max_penetration_m": 0.004,
             "max_tilt_deg": 3.0, "nan_pose": False},
            {"planner": "q", "scene": "b", "status": "physics_error",
             "max_penetration_m": 0.031, "max_tilt_deg": 12.5, "nan_pose": True}]
    text = physics_checks(runs)
    assert "0.0310 m (b, q; not under the 0.02 m target)" in text
    assert "12.5 deg" in text and "1 run ending in `physics_error`" in text
    assert "1 with a non-finite pose" in text
    runs[1].update(max_penetration_m=0.01, status="reached", nan_pose=False)
    assert "(b, q; under the 0.02 m target)" in physics_checks(runs)
