"""The navigation study: every planner on many generated buildings and the presets, in the
planar engine, and the main planners on a few buildings in physics, summarised in one
Markdown page with figures.

``amoeba-bullet study --out docs/results`` runs it (resumable: the runs go through
:func:`amoeba_bullet.batch.run_batch`, one ``results.jsonl`` per engine) and writes
``results.md``, ``success.png`` and ``path_ratio.png`` into ``--out``. The buildings' seeds
start at :data:`FIRST_SEED`, far from the seeds the defaults were ever tried on.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FIRST_SEED = 1000
"""The first generator seed of the study's buildings."""

PLANAR_PLANNERS = ("shape-shifting", "shape-shifting-no-memory", "shape-shifting-map", "fixed",
                   "bug2", "apf", "oracle")
BULLET_PLANNERS = ("shape-shifting", "shape-shifting-map", "fixed")
PRESETS = ("narrow-passage", "building-s7", "building-small")
FIXED_SHAPE_PLANNERS = ("fixed", "bug2", "apf")
"""Planners that keep their start shape: measured against the oracle in that shape."""


@dataclass(frozen=True)
class StudyPlan:
    """How big the study is: ``buildings`` planar buildings (seeds from :data:`FIRST_SEED`),
    the first ``bullet_buildings`` of them also in physics, the presets, the budgets."""

    buildings: int = 50
    bullet_buildings: int = 10
    presets: tuple = PRESETS
    planar_planners: tuple = PLANAR_PLANNERS
    bullet_planners: tuple = BULLET_PLANNERS
    max_decisions: int = 1500
    max_time_s: float = 1800.0
    workers: int = 2
    seeds: tuple = field(default=(0,))

    def spec(self, engine: str) -> dict:
        """The batch sweep of one engine."""
        from amoeba_bullet.batch import check_spec

        bullet = engine == "bullet"
        n = self.bullet_buildings if bullet else self.buildings
        spec = {
            "scenes": [] if bullet else list(self.presets),
            "generator_seeds": list(range(FIRST_SEED, FIRST_SEED + n)),
            "planners": list(self.bullet_planners if bullet else self.planar_planners),
            "seeds": list(self.seeds), "engine": engine,
            "max_decisions": self.max_decisions, "max_time_s": self.max_time_s,
        }
        if not spec["scenes"]:
            spec.pop("scenes")
        return check_spec(spec)


def _read(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()
            if line.strip()]


def _pct(values, q: float) -> float:
    return float(np.percentile(values, q)) if len(values) else math.nan


def _planner_order(names) -> list[str]:
    """The planners named, each once: the study's own in :data:`PLANAR_PLANNERS` order (a
    resumed study's results file holds them in the order they finished), then others."""
    seen = list(dict.fromkeys(names))
    rank = {n: k for k, n in enumerate(PLANAR_PLANNERS)}
    return sorted(seen, key=lambda n: (rank.get(n, len(rank)), seen.index(n)))


def planner_rows(results: list[dict], at_safe_distance: dict | None = None) -> list[dict]:
    """One row per planner: success where the oracle reaches the goal, path / oracle (mean,
    median, P90 over the reached runs), statuses and the method's counts.

    ``at_safe_distance`` ({:func:`scene_key`: (with every shape, in the start shape)} from
    :func:`reach_at_safe_distance`) adds ``reachable_at_ds``, the goals the oracle reaches
    keeping d_s to every cell of its finer grid (surely reachable keeping d_s), and
    ``success_at_ds``, the reached share of those; ``success`` stays over every goal the
    oracle reaches."""
    rows = []
    for name in _planner_order(r["planner"] for r in results):
        runs = [r for r in results if r["planner"] == name]
        reachable = [r for r in runs if _reachable_for(r)]
        reached = [r for r in reachable if r["status"] == "reached"]
        strict = None
        if at_safe_distance is not None:
            strict = [r for r in reachable if _reachable_at_ds(r, at_safe_distance)]
        got = None if strict is None else [r for r in strict if r["status"] == "reached"]
        ratios = [r["path_length_m"] / _oracle_for(r) for r in reached if _oracle_for(r)]
        statuses: dict[str, int] = {}
        for r in runs:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        clear = [r["min_clearance_m"] for r in runs if r.get("min_clearance_m") is not None]
        rows.append({
            "planner": name, "runs": len(runs), "reachable": len(reachable),
            "reached": len(reached),
            "success": len(reached) / len(reachable) if reachable else math.nan,
            "reachable_at_ds": None if strict is None else len(strict),
            "success_at_ds": math.nan if not strict else len(got) / len(strict),
            "ratio_mean": float(np.mean(ratios)) if ratios else math.nan,
            "ratio_median": _pct(ratios, 50), "ratio_p90": _pct(ratios, 90),
            "ratio_min": min(ratios) if ratios else math.nan,
            "decisions": float(np.mean([r["decisions"] for r in runs])),
            "reconfigurations": float(np.mean([sum(1 for c in r["reconfigurations"]
                                                   if c.get("ok"))
                                               for r in runs])),
            "bf_decisions": float(np.mean([r["boundary_following_decisions"] for r in runs])),
            "memory_returns": float(np.mean([r["memory_returns"] for r in runs])),
            "min_clearance_m": min(clear) if clear else math.nan,
            "statuses": statuses, "ratios": ratios,
        })
    return rows


def _reachable_for(result: dict) -> bool:
    """Whether the oracle says this run's robot can reach the goal: in its one shape for a
    fixed-shape planner (``oracle_length_in_start_shape_m``), with every shape for the
    others."""
    if result["planner"] in FIXED_SHAPE_PLANNERS and "oracle_length_in_start_shape_m" in result:
        return result["oracle_length_in_start_shape_m"] is not None
    return result.get("oracle_length_m") is not None


def _start_configuration(result: dict) -> str:
    """The configuration a batch run started in (its ``run_key``'s; default T)."""
    cfg = json.loads(result["run_key"]).get("configuration") if "run_key" in result else None
    return cfg or "T"


def scene_key(result: dict) -> str:
    """What decides the oracle's answer for a run: its scene, start configuration and
    parameters (the start and goal are the scene's)."""
    return json.dumps([result.get("scene_ref"), _start_configuration(result),
                       result.get("grid") or {}], sort_keys=True)


def reach_at_safe_distance(results: list[dict], progress: bool = False) -> dict:
    """{:func:`scene_key`: (reached with every shape, reached in the start shape)} by the
    oracle that keeps d_s to every occupied cell of a 0.05 m grid
    (:meth:`~amoeba_bullet.simulation.Simulation.oracle_length` with ``at_safe_distance``),
    for every scene of the runs. A goal it reaches is reachable keeping d_s; one it does
    not may still be (an obstacle fills a cell only in part, and the lattice holds only
    some poses). A scene that cannot be loaded again (a file since moved) is left out."""
    from amoeba_bullet.batch import _scene_for
    from amoeba_bullet.simulation import Simulation

    out = {}
    keys = {scene_key(r): r for r in results if r.get("scene_ref")}
    for k, (key, r) in enumerate(keys.items()):
        if progress:
            print(f"study: goals at d_s, {k + 1}/{len(keys)} {r.get('scene_label', '')}",
                  flush=True)
        try:
            scene = _scene_for(r["scene_ref"], None)
        except (OSError, ValueError):
            continue
        with Simulation(scene, planner="fixed", engine="planar",
                        configuration=_start_configuration(r),
                        params=r.get("grid") or None) as sim:
            out[key] = (sim.oracle_length(at_safe_distance=True) is not None,
                        sim.oracle_length(only_start_shape=True, at_safe_distance=True)
                        is not None)
    return out


def _reachable_at_ds(result: dict, at_safe_distance: dict) -> bool:
    """Whether the oracle keeping d_s to the cells reaches this run's goal (in its one
    shape for a fixed-shape planner); True when the scene was not checked."""
    reach = at_safe_distance.get(scene_key(result))
    if reach is None:
        return True
    return reach[1] if result["planner"] in FIXED_SHAPE_PLANNERS else reach[0]


def _missed_at_ds(result: dict, at_safe_distance: dict) -> bool:
    """Whether the oracle keeping d_s to the cells was asked about this run's goal and
    does not reach it with every shape."""
    reach = at_safe_distance.get(scene_key(result))
    return reach is not None and not reach[0]


def _oracle_for(result: dict) -> float | None:
    """The oracle length a run is measured against: in its one shape for a fixed-shape
    planner, with every shape for the others."""
    if result["planner"] in FIXED_SHAPE_PLANNERS and "oracle_length_in_start_shape_m" in result:
        return result["oracle_length_in_start_shape_m"]
    return result.get("oracle_length_m")


def _f(v, fmt: str = "{:.2f}") -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else \
        fmt.format(v)


def markdown(rows: list[dict], title: str) -> str:
    strict = any(r.get("reachable_at_ds") is not None for r in rows)
    head = ("| planner | runs | oracle reaches | reached | success | "
            + ("at d_s | success at d_s | " if strict else "")
            + "path/oracle mean | median | P90 | min | decisions | reconfigurations | "
            "BF decisions | memory returns | min clearance m | statuses |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
            + ("---|---|" if strict else ""))
    lines = [f"### {title}", "", head]
    for r in rows:
        st = ", ".join(f"{k} {v}" for k, v in sorted(r["statuses"].items()))
        at_ds = (f"{_f(r.get('reachable_at_ds'), '{}')} | "
                 f"{_f(100 * r.get('success_at_ds', math.nan), '{:.0f} %')} | "
                 if strict else "")
        lines.append(
            f"| {r['planner']} | {r['runs']} | {r['reachable']} | {r['reached']} | "
            f"{_f(100 * r['success'], '{:.0f} %')} | {at_ds}{_f(r['ratio_mean'])} | "
            f"{_f(r['ratio_median'])} | {_f(r['ratio_p90'])} | {_f(r['ratio_min'])} | "
            f"{r['decisions']:.0f} | {r['reconfigurations']:.1f} | {r['bf_decisions']:.0f} | "
            f"{r['memory_returns']:.1f} | {_f(r['min_clearance_m'], '{:.3f}')} | {st} |")
    return "\n".join(lines) + "\n"


SAME_PATH = 0.01
"""Two paths within this fraction of each other are the same path (the claims' reading)."""


def _by_scene(results: list[dict], planner: str) -> dict:
    """{scene label: result} of one planner's runs (seed 0 of the study's runs)."""
    return {r.get("scene_label", r.get("scene")): r for r in results
            if r["planner"] == planner}


def claims(results: list[dict]) -> list[str]:
    """The paper's three claims read from one engine's runs, each sentence computed from
    them and saying whether the claim holds here: goals a fixed shape cannot reach, shorter
    paths than the fixed shape, less boundary following with the memory. Claims whose
    planners are not in the runs are left out."""
    ss, fixed = _by_scene(results, "shape-shifting"), _by_scene(results, "fixed")
    nomem = _by_scene(results, "shape-shifting-no-memory")
    out = []
    if ss and fixed:
        only = [k for k, r in ss.items() if k in fixed and r.get("oracle_length_m") is not None
                and fixed[k].get("oracle_length_in_start_shape_m", 0.0) is None]
        got_ss = sum(ss[k]["status"] == "reached" for k in only)
        got_fx = sum(fixed[k]["status"] == "reached" for k in only)
        if only:
            holds = "holds" if got_ss > got_fx else "does not hold"
            out.append(f"- Goals a fixed shape cannot reach: of the {len(only)} goals the "
                       f"oracle reaches with every shape but not in T, shape-shifting reaches "
                       f"{got_ss}, the fixed T {got_fx}: the claim {holds} here.")
        both = [k for k, r in ss.items() if k in fixed and r["status"] == "reached"
                and fixed[k]["status"] == "reached"]
        if both:
            ratio = np.array([ss[k]["path_length_m"] / fixed[k]["path_length_m"]
                              for k in both])
            shorter = int(np.sum(ratio < 1.0 - SAME_PATH))
            longer = int(np.sum(ratio > 1.0 + SAME_PATH))
            holds = "holds" if shorter > longer else "does not hold"
            why = "" if shorter > longer else (
                ": where the T gets through, the shape-shifting robot mostly keeps its "
                "travelling shape and drives the same path; the paper's shorter paths come "
                "from gaps only the narrow shape fits, the goals counted above")
            out.append(f"- Shorter paths: on the {len(both)} buildings both reach, the "
                       f"shape-shifting path is shorter than the fixed T's on {shorter}, the "
                       f"same (within {100 * SAME_PATH:.0f} %) on {len(both) - shorter - longer} "
                       f"and longer on {longer} (median ratio {float(np.median(ratio)):.2f}): "
                       f"the claim {holds} here{why}.")
    if ss and nomem:
        pairs = [k for k in ss if k in nomem]
        bf_m = float(np.mean([ss[k]["boundary_following_decisions"] for k in pairs]))
        bf_n = float(np.mean([nomem[k]["boundary_following_decisions"] for k in pairs]))
        got_m = sum(ss[k]["status"] == "reached" for k in pairs)
        got_n = sum(nomem[k]["status"] == "reached" for k in pairs)
        diff = {k: ss[k]["boundary_following_decisions"] -
                nomem[k]["boundary_following_decisions"] for k in pairs}
        fewer = sum(d < 0 for d in diff.values())
        more = sum(d > 0 for d in diff.values())
        returned = sum(bool(ss[k].get("memory_returns")) for k in pairs)
        top = max(pairs, key=lambda k: diff[k])
        most = ""
        if diff[top] > 0:
            most = (f"; {top} alone adds {diff[top]} ({ss[top]['status']} with the memory, "
                    f"{nomem[top]['status']} without)")
        holds = "holds" if bf_m < bf_n else "does not hold"
        why = "" if bf_m < bf_n else (
            ": the memory acts only where a deadlock comes within l of a reconfiguration "
            "position, and after its return rule 2 bars the change there, so the robot "
            "follows other ways round, which in these buildings are longer than the way "
            "on; elsewhere the route through the scan, which both use, does what the memory "
            "did")
        out.append(f"- Less boundary following with the memory: {bf_m:.0f} boundary-following "
                   f"decisions a run with it against {bf_n:.0f} without, over the same "
                   f"{len(pairs)} runs, {got_m} and {got_n} reached; fewer on {fewer} "
                   f"buildings, the same on {len(pairs) - fewer - more}, more on {more}, "
                   f"the memory returning in {returned} runs{most}: the claim {holds} "
                   f"here{why}.")
    return out


def below_safe_distance(results: list[dict], at_safe_distance: dict) -> str | None:
    """One sentence naming the goals the oracle reaches with every shape but not keeping
    d_s to the cells of its finer grid, and how the planners ended there (a planner that
    reached one shows that the test missed a route keeping d_s); None when there are
    none."""
    goals: dict = {}
    for r in results:
        if r.get("oracle_length_m") is not None and _missed_at_ds(r, at_safe_distance):
            goals.setdefault(r.get("scene_label", r.get("scene")), []).append(r)
    if not goals:
        return None
    parts = []
    for label, runs in goals.items():
        ends = ", ".join(f"{r['planner']} {r['status']}"
                         for r in sorted(runs, key=lambda r: r["planner"])
                         if r["planner"] not in FIXED_SHAPE_PLANNERS)
        parts.append(f"{label} ({ends})" if ends else label)
    n = len(goals)
    return (f"{n} goal{'' if n == 1 else 's'} the oracle reaches but not keeping d_s to the "
            f"cells of its 0.05 m grid: {'; '.join(parts)}.")


PENETRATION_TARGET_M = 0.02
"""The deepest penetration into an obstacle the physics runs should stay under, m."""


def physics_checks(results: list[dict]) -> str | None:
    """One sentence on the physics checks of the runs (``result.json``'s
    ``max_penetration_m``, ``max_tilt_deg``, ``nan_pose``, status ``physics_error``), or
    None when no run measured them (the planar engine)."""
    runs = [r for r in results if r.get("max_penetration_m") is not None]
    if not runs:
        return None
    deep = max(runs, key=lambda r: r["max_penetration_m"])
    tilt = max(float(r.get("max_tilt_deg") or 0.0) for r in runs)
    errors = sum(1 for r in results if r.get("status") == "physics_error")
    nan = sum(1 for r in results if r.get("nan_pose"))
    verdict = "under" if deep["max_penetration_m"] < PENETRATION_TARGET_M else "not under"
    return (f"Physics checks over the {len(runs)} runs: deepest penetration into an obstacle "
            f"{deep['max_penetration_m']:.4f} m ({deep.get('scene_label') or deep['scene']}, "
            f"{deep['planner']}; {verdict} the {PENETRATION_TARGET_M:g} m target), largest "
            f"tilt {tilt:.1f} deg, {errors} run{'' if errors == 1 else 's'} ending in "
            f"`physics_error`, {nan} with a non-finite pose.")


def figures(rows_by_engine: dict, out: Path) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = {}
    fig, ax = plt.subplots(figsize=(7, 3.2), dpi=110)
    width = 0.8 / max(len(rows_by_engine), 1)
    names = _planner_order(r["planner"] for rows in rows_by_engine.values() for r in rows)
    for i, (engine, rows) in enumerate(rows_by_engine.items()):
        by = {r["planner"]: r for r in rows}
        vals = [100 * by[n]["success"] if n in by and math.isfinite(by[n]["success"]) else 0
                for n in names]
        ax.bar(np.arange(len(names)) + i * width, vals, width, label=engine)
    ax.set_xticks(np.arange(len(names)) + width * (len(rows_by_engine) - 1) / 2, names,
                  rotation=20, fontsize=8)
    ax.set_ylabel("reached where the oracle reaches (%)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "success.png")
    plt.close(fig)
    files["success"] = "success.png"
    planar = rows_by_engine.get("planar", [])
    data = [(r["planner"], r["ratios"]) for r in planar if r["ratios"]]
    if data:
        fig, ax = plt.subplots(figsize=(7, 3.2), dpi=110)
        ax.boxplot([d for _, d in data], showfliers=True)
        ax.set_xticks(range(1, len(data) + 1), [n for n, _ in data], rotation=20, fontsize=8)
        ax.axhline(1.0, color="grey", lw=0.8)
        ax.set_ylabel("path / oracle (reached runs)")
        ax.set_yscale("log")
        fig.tight_layout()
        fig.savefig(out / "path_ratio.png")
        plt.close(fig)
        files["path_ratio"] = "path_ratio.png"
    return files


def run_study(out_dir, plan: StudyPlan | None = None, engines=("planar", "bullet"),
              progress: bool = True) -> Path:
    """Run (or resume) the study and write ``results.md``; returns its path."""
    from amoeba_bullet.batch import run_batch
    from amoeba_bullet.run_output import prepare_out_dir

    plan = plan or StudyPlan()
    out = prepare_out_dir(out_dir)
    results_by_engine = {}
    for engine in engines:
        folder = out / f"runs-{engine}"
        run_batch(plan.spec(engine), folder, workers=plan.workers, progress=progress)
        results_by_engine[engine] = _read(folder / "results.jsonl")
    reach = reach_at_safe_distance([r for rs in results_by_engine.values() for r in rs],
                                   progress)
    rows_by_engine, claims_by_engine, checks_by_engine = {}, {}, {}
    below_by_engine = {}
    for engine, results in results_by_engine.items():
        rows_by_engine[engine] = planner_rows(results, reach)
        claims_by_engine[engine] = claims(results)
        checks_by_engine[engine] = physics_checks(results)
        below_by_engine[engine] = below_safe_distance(results, reach)
    files = figures(rows_by_engine, out)
    parts = [
        "# Navigation study",
        "",
        f"Regenerate with `amoeba-bullet study --out {out_dir} --buildings {plan.buildings} "
        f"--bullet-buildings {plan.bullet_buildings}`. Planar engine: "
        f"{plan.buildings} generated buildings (generator defaults, seeds {FIRST_SEED}-"
        f"{FIRST_SEED + plan.buildings - 1}) and the presets {', '.join(plan.presets)}; "
        f"bullet engine: the first {plan.bullet_buildings} buildings. Budgets: "
        f"{plan.max_decisions} decisions, {plan.max_time_s:g} s. \"oracle reaches\" counts "
        "the goals the oracle reaches (for a fixed-shape planner, fixed, bug2 and apf: in "
        "its shape, and its path is measured against that oracle); success is over these. The "
        "oracle keeps d_s less half a 0.1 m cell to the occupied cells, so its paths may "
        "pass 0.05 m from an obstacle: \"at d_s\" counts the goals it reaches on a 0.05 m "
        "grid keeping d_s to every occupied cell, so surely keeping d_s to the obstacles, "
        "and \"success at d_s\" the reached share of those (the test is conservative: a "
        "goal it misses may still be reachable keeping d_s). path/oracle is over the "
        "reached runs. The run folders (`runs-planar/`, "
        "`runs-bullet/`) are not kept in the repository.",
        "",
    ]
    for engine, rows in rows_by_engine.items():
        parts.append(markdown(rows, f"{engine} engine"))
        if below_by_engine[engine]:
            parts += [below_by_engine[engine], ""]
        if checks_by_engine[engine]:
            parts += [checks_by_engine[engine], ""]
        if claims_by_engine[engine]:
            parts += [f"The paper's claims in the {engine} runs:", "",
                      *claims_by_engine[engine], ""]
    for key, name in files.items():
        parts.append(f"![{key}]({name})\n")
    path = out / "results.md"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
