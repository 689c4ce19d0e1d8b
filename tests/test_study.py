"""The navigation study: a small one runs, writes its page and figures, and resumes."""

import json

from amoeba_bullet.study import StudyPlan, planner_rows, run_study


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
