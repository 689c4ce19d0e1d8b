"""``amoeba-bullet bench``: the quick form runs, prints every figure and writes the JSON
(no value is asserted: speed depends on the machine and its load)."""

import json
import subprocess
import sys

import pytest

from amoeba_bullet.bench import FIGURES, grid_route, spread

CLI = [sys.executable, "-m", "amoeba_bullet.cli"]


@pytest.mark.slow
def test_quick_bench_prints_and_writes_every_figure(tmp_path):
    out = tmp_path / "bench.json"
    proc = subprocess.run([*CLI, "bench", "--quick", "--json", str(out)],
                          capture_output=True, text=True, timeout=1500)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["quick"] is True
    from planner import PLANNER_NAMES

    for key in FIGURES:
        assert key in data, key
        assert key in proc.stdout, key
    for key in ("physics_rtf", "step_ms", "loop_overhead_ratio", "batch_speedup_2_workers",
                "rss_growth_mb_per_100_runs"):
        fig = data[key]
        assert len(fig["values"]) == data["repeats"] >= 2
        assert fig["min"] <= fig["median"] <= fig["max"]
    assert set(data["plan_ms"]) == set(PLANNER_NAMES)
    assert set(data["map_decide_ms"]) == {"run_median", "run_p90", "plan"}
    assert set(data["planar_decisions_per_s"]) == set(PLANNER_NAMES)
    assert set(data["scan_wrapper_ratio"]) == {"planar_360", "simulation"}
    assert data["physics_route"]["sim_s"] > 0


def test_bench_json_must_be_a_json_file(tmp_path):
    proc = subprocess.run([*CLI, "bench", "--quick", "--json", str(tmp_path / "b.txt")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "--json" in proc.stderr and ".json" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_spread_of_repeats():
    s = spread([3.0, 1.0, 2.0])
    assert (s["median"], s["min"], s["max"], s["values"]) == (2.0, 1.0, 3.0, [3.0, 1.0, 2.0])


def test_grid_route_stays_on_free_cells_and_ends_at_the_goal():
    from pathlib import Path

    from amoeba_bullet.scene import Scene

    # a 6 x 4 m room with a wall across it and a 1.2 m opening at its top
    scene = Scene.from_dict({
        "name": "route", "size": [6.0, 4.0], "start": {"xy": [1.0, 1.0]},
        "goal": {"xy": [5.0, 1.0]},
        "walls": [{"points": [[3.0, 0.0], [3.0, 2.8]], "thickness": 0.2, "height": 1.0}],
    }, Path("."))
    route = grid_route(scene, 0.3)
    assert route[-1] == (5.0, 1.0)
    assert max(y for _, y in route) > 2.8  # through the opening, not the wall
    with pytest.raises(RuntimeError, match="no path"):
        grid_route(scene, 0.7)  # wider than the opening
