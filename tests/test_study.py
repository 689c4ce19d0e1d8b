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
