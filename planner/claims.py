"""Run planners over seeds on the scenarios and summarise: the paper's claims as a table."""

from __future__ import annotations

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
