"""Run planners over seeds on the scenarios and summarise: the paper's claims as a table."""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass

import numpy as np

from planner import make_planner
from planner.episode import EpisodeResult
from planner.oracle import Oracle
from planner.planar_world import run_episode
from planner.scenarios import SCENARIOS


@dataclass
class Summary:
    """Aggregate of one planner on one scenario over seeds (path length over the successes)."""

    scenario: str
    planner: str
    runs: int
    success_rate: float
    mean_path_m: float
    std_path_m: float
    mean_bf_decisions: float
    mean_reconfigurations: float
    mean_memory_returns: float
    min_planner_clearance_m: float
    min_true_clearance_m: float
    oracle_m: float
    records: list

    def row(self) -> str:
        ratio = self.mean_path_m / self.oracle_m if math.isfinite(self.oracle_m) else math.nan
        return (f"| {self.scenario} | {self.planner} | {self.runs} | {100 * self.success_rate:.0f}%"
                f" | {self.mean_path_m:.1f} ± {self.std_path_m:.1f} | {ratio:.2f} |"
                f" {self.mean_bf_decisions:.1f} | {self.mean_reconfigurations:.1f} |"
                f" {self.mean_memory_returns:.1f} | {self.min_planner_clearance_m:.3f} |"
                f" {self.min_true_clearance_m:.3f} |")


HEADER = ("| scenario | planner | seeds | success | path m (mean ± std, successes) | "
          "path / oracle | BF decisions | reconfigurations | memory returns | "
          "min D_k m | min true clearance m |\n|---|---|---|---|---|---|---|---|---|---|---|")


def run_many(scenario: str, planner: str, catalogue, seeds, params=None,
             max_decisions: int = 800, **kw) -> Summary:
    """Run ``planner`` on ``scenario`` once per seed and summarise."""
    sc = SCENARIOS[scenario]()
    world = sc.world()
    records: list[EpisodeResult] = []
    for seed in seeds:
        extra = dict(kw)
        if planner == "oracle":
            extra.setdefault("world", world)
        pl = make_planner(planner, catalogue, params, seed=seed, **extra)
        records.append(run_episode(world, pl, sc.start_pose, sc.goal,
                                   max_decisions=max_decisions))
    ok = [r for r in records if r.status == "reached"]
    lengths = np.array([r.path_length_m for r in ok])
    oracle = Oracle.from_world(world, catalogue).path_length(sc.start_pose[:2], sc.goal, "T")
    moved = [r for r in records if math.isfinite(r.min_planner_clearance_m)]
    return Summary(
        scenario, planner, len(records), len(ok) / max(len(records), 1),
        float(lengths.mean()) if len(ok) else math.nan,
        float(lengths.std()) if len(ok) else math.nan,
        float(np.mean([r.boundary_following_decisions for r in records])),
        float(np.mean([r.reconfiguration_count for r in records])),
        float(np.mean([r.memory_returns for r in records])),
        min((r.min_planner_clearance_m for r in moved), default=math.inf),
        min((r.min_true_clearance_m for r in moved), default=math.inf),
        oracle, records,
    )


# -- the claims over sizes ----------------------------------------------------------------
#: The sizes the claims are checked at: each figure's sizes varied one at a time about its
#: default and crossed with the gap, every gap one that only the narrow shape fits (the
#: example catalogue's "d" needs 0.52 m with d_s, its "T" 1.28 m).
SIZE_GRID = {
    "fig9": {"gap_width_m": (0.6, 0.8, 1.1), "wall_half_length_m": (3.0, 4.0, 6.0)},
    "fig10": {"gap_width_m": (0.6, 0.8, 1.1), "room_depth_m": (2.7, 3.7, 5.0),
              "room_half_width_m": (1.5, 2.0, 3.0)},
    "fig11": {"gap_width_m": (0.6, 0.8, 1.1), "pocket_depth_m": (2.0, 3.0, 4.5),
              "pocket_half_width_m": (1.0, 1.5, 2.5)},
}

#: The planners each figure's claim compares, the claimant first.
CLAIM_PLANNERS = {"fig9": ("shape-shifting", "fixed"), "fig10": ("shape-shifting", "fixed"),
                  "fig11": ("shape-shifting", "shape-shifting-no-memory")}

#: The share of seeds a planner must reach the goal in for a path comparison to count.
CLAIM_SUCCESS = 0.8


def scenario_sizes(figure: str) -> dict:
    """The preset sizes of one figure's scenario: its keyword parameters and their
    defaults."""
    params = inspect.signature(SCENARIOS[figure]).parameters.values()
    return {q.name: q.default for q in params if q.default is not inspect.Parameter.empty}


def size_variants(figure: str) -> list[dict]:
    """The sizes of :data:`SIZE_GRID` for one figure: every size but the gap varied alone
    (the others at their defaults), each at every gap; as keyword dicts."""
    if figure not in SIZE_GRID:
        raise ValueError(f"unknown figure {figure!r}; expected one of {', '.join(SIZE_GRID)}")
    grid = SIZE_GRID[figure]
    sizes = [k for k in grid if k != "gap_width_m"]
    base = scenario_sizes(figure)
    out = []
    for gap in grid["gap_width_m"]:
        seen = set()
        for k in sizes:
            for v in grid[k]:
                kw = {**base, "gap_width_m": gap, k: v}
                key = tuple(sorted(kw.items()))
                if key not in seen:
                    seen.add(key)
                    out.append(kw)
    return out


def variant_runs(figure: str, sizes: dict, planner: str, catalogue, seeds,
                 max_decisions: int = 800) -> dict:
    """One planner on one sized scenario over ``seeds``: statuses, path lengths,
    boundary-following decisions and memory returns per seed (plain lists)."""
    sc = SCENARIOS[figure](**sizes)
    world = sc.world()
    out = {"status": [], "path_m": [], "bf": [], "memory_returns": [], "reconfigurations": [],
           "min_clearance_m": []}
    for seed in seeds:
        rec = run_episode(world, make_planner(planner, catalogue, seed=seed), sc.start_pose,
                          sc.goal, max_decisions=max_decisions)
        out["status"].append(rec.status)
        out["path_m"].append(float(rec.path_length_m))
        out["bf"].append(int(rec.boundary_following_decisions))
        out["memory_returns"].append(int(rec.memory_returns))
        out["reconfigurations"].append(int(rec.reconfiguration_count))
        out["min_clearance_m"].append(float(rec.min_planner_clearance_m))
    return out


def oracle_lengths(figure: str, sizes: dict, catalogue) -> dict:
    """The oracle's path length with every shape and in T alone (inf: none), m."""
    sc = SCENARIOS[figure](**sizes)
    oracle = Oracle.from_world(sc.world(), catalogue)
    start = sc.start_pose[:2]
    return {"any": oracle.path_length(start, sc.goal),
            "T": oracle.path_length(start, sc.goal, "T", ["T"])}


def _reached_mean(runs: dict, key: str) -> float:
    vals = [v for v, st in zip(runs[key], runs["status"], strict=True) if st == "reached"]
    return float(np.mean(vals)) if vals else math.nan


def _all_mean(runs: dict, key: str) -> float:
    return float(np.mean(runs[key])) if runs[key] else math.nan


def success(runs: dict) -> float:
    """The share of runs that reached the goal."""
    return runs["status"].count("reached") / max(len(runs["status"]), 1)


def claim_verdict(figure: str, runs: dict, oracle: dict) -> tuple[str, str]:
    """Whether the figure's claim holds at these sizes, and the figures that say so:
    ("holds" | "fails" | "n/a", one line). Fig. 9: the shape-shifting path is shorter than
    the fixed T's (both reach); Fig. 10: shape-shifting reaches a goal the T cannot (the
    oracle in T finds none and the fixed robot does not reach it); Fig. 11: with the memory
    the path is shorter and boundary following less than without ("n/a" where no deadlock
    came within l of the reconfiguration position, so rule 1 never acted)."""
    a_name, b_name = CLAIM_PLANNERS[figure]
    a, b = runs[a_name], runs[b_name]
    sa, sb = success(a), success(b)
    if figure == "fig10":
        fixed_reached = b["status"].count("reached")
        holds = sa >= CLAIM_SUCCESS and not math.isfinite(oracle["T"]) and fixed_reached == 0
        in_t = f"{oracle['T']:.1f} m" if math.isfinite(oracle["T"]) else "none"
        text = (f"shape-shifting {100 * sa:.0f} %, fixed {fixed_reached}/{len(b['status'])} "
                f"({', '.join(sorted(set(b['status'])))}), oracle in T {in_t}")
        return ("holds" if holds else "fails"), text
    pa, pb = _reached_mean(a, "path_m"), _reached_mean(b, "path_m")
    text = (f"{a_name} {100 * sa:.0f} % {pa:.1f} m, {b_name} {100 * sb:.0f} % {pb:.1f} m")
    if figure == "fig9":
        holds = sa >= CLAIM_SUCCESS and sb >= CLAIM_SUCCESS and pa < pb
        return ("holds" if holds else "fails"), text
    bfa, bfb = _all_mean(a, "bf"), _all_mean(b, "bf")
    text += f"; BF {bfa:.1f} vs {bfb:.1f}, memory returns {_all_mean(a, 'memory_returns'):.1f}"
    if not any(a["memory_returns"]):
        return "n/a", text
    holds = sa >= CLAIM_SUCCESS and sa >= sb and pa < pb and bfa <= bfb
    return ("holds" if holds else "fails"), text
