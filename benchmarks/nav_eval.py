"""Navigation on generated buildings: reach rate, path / oracle, end statuses.

Generates ``amoeba-bullet scene generate --seed N`` buildings (generator defaults) and runs
planners on each in the planar engine with ``max_decisions`` decisions, e.g.

    PYTHONPATH=$PWD python benchmarks/nav_eval.py --seeds 0-29 --planners shape-shifting,fixed
    PYTHONPATH=$PWD python benchmarks/nav_eval.py --seeds 100-129 --workers 2 --json out.jsonl
    PYTHONPATH=$PWD python benchmarks/nav_eval.py --seeds 7000-7011 --building extent=30,16 \
        --building rooms=4,3      # another layout (any BuildingParams field)

"Reachable" is the generator's own record (``reachable_by``: the shapes for which its grid
search joins start and goal); a planner is scored on the buildings reachable for it (any
shape for shape-shifting, T for fixed). The oracle length is an optimistic reference only.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor


def parse_seeds(text: str) -> list[int]:
    """``"0-29"`` or ``"1,5,7"`` or a mix, as a list of ints."""
    out: list[int] = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            out.extend(range(int(lo), int(hi) + 1))
        elif part:
            out.append(int(part))
    return out


def run_seed(job: tuple[int, list[str], int, dict]) -> list[dict]:
    """Every planner on one generated building (they share its oracle length)."""
    from amoeba_bullet.scene.generator import generate_building

    seed, planners, max_decisions, params, building = job
    scene, meta = generate_building(seed, **building)
    return [run_one(scene, meta, seed, planner, max_decisions, params)
            for planner in planners]


def run_one(scene, meta, seed: int, planner: str, max_decisions: int, params: dict) -> dict:
    """One planner on one generated building; the result's main figures."""
    from amoeba_bullet.simulation import Simulation

    t0 = time.perf_counter()
    sim = Simulation(scene, planner=planner, engine="planar", seed=seed,
                     max_decisions=max_decisions, params=params or None)
    try:
        res = sim.run()
    finally:
        sim.close()
    return {"seed": seed, "planner": planner, "status": res["status"],
            "reason": res.get("unreachable_reason"),
            "path_m": res["path_length_m"], "oracle_m": res["oracle_length_m"],
            "decisions": res["decisions"], "bf": res["boundary_following_decisions"],
            "memory_returns": res["memory_returns"],
            "reconfigurations": len(res["reconfigurations"]),
            "reachable_by": list(meta.reachable_by), "wall_s": time.perf_counter() - t0}


def parse_building(items: list[str]) -> dict:
    """``["extent=30,16", "rooms=4,3", "rubble_density=0.4"]`` as generator keyword
    arguments: a comma-separated value is a tuple, each number an int where it is one."""
    def number(text: str):
        try:
            return int(text)
        except ValueError:
            return float(text)
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"--building {item!r}: expected KEY=VALUE")
        try:
            vals = [number(v) for v in value.split(",")]
        except ValueError:
            out[key] = value
            continue
        out[key] = tuple(float(v) if key == "extent" else v for v in vals) \
            if len(vals) > 1 else vals[0]
    return out


def reachable_for(row: dict) -> bool:
    """Whether the generator says this planner can reach the goal."""
    shapes = row["reachable_by"]
    return "T" in shapes if row["planner"] == "fixed" else bool(shapes)


def summarise(rows: list[dict]) -> None:
    """Print one line per planner and the rows that did not reach a reachable goal."""
    for planner in dict.fromkeys(r["planner"] for r in rows):
        mine = [r for r in rows if r["planner"] == planner]
        reach = [r for r in mine if reachable_for(r)]
        ok = [r for r in reach if r["status"] == "reached"]
        ratios = [r["path_m"] / r["oracle_m"] for r in ok if r["oracle_m"]]
        statuses: dict[str, int] = {}
        for r in mine:
            statuses[r["status"]] = statuses.get(r["status"], 0) + 1
        med = statistics.median(ratios) if ratios else float("nan")
        p90 = sorted(ratios)[int(0.9 * (len(ratios) - 1))] if ratios else float("nan")
        print(f"{planner:28s} reached {len(ok)}/{len(reach)} reachable "
              f"({100 * len(ok) / max(len(reach), 1):.0f} %), path/oracle median {med:.2f} "
              f"p90 {p90:.2f}; statuses {statuses}; decisions "
              f"{sum(r['decisions'] for r in mine)}")
        for r in mine:
            if r["status"] != "reached":
                print(f"    seed {r['seed']:3d} {r['status']:11s} reachable={reachable_for(r)!s:5s}"
                      f" path {r['path_m']:7.1f} oracle {r['oracle_m']} dec {r['decisions']}"
                      f" bf {r['bf']} {r['reason'] or ''}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-29")
    ap.add_argument("--planners", default="shape-shifting,fixed")
    ap.add_argument("--max-decisions", type=int, default=1500)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--param", action="append", default=[], help="KEY=VALUE (float)")
    ap.add_argument("--json", help="write the rows as JSON lines here")
    ap.add_argument("--building", action="append", default=[],
                    help="generator parameter KEY=VALUE, repeatable (e.g. extent=30,16)")
    args = ap.parse_args(argv)
    params = {}
    for item in args.param:
        key, value = item.split("=", 1)
        params[key] = float(value) if value.replace(".", "", 1).replace("-", "", 1).isdigit() \
            else value
    planners = args.planners.split(",")
    building = parse_building(args.building)
    jobs = [(s, planners, args.max_decisions, params, building)
            for s in parse_seeds(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = [row for rows in pool.map(run_seed, jobs) for row in rows]
    rows.sort(key=lambda r: (planners.index(r["planner"]), r["seed"]))
    if args.json:
        with open(args.json, "w") as fh:
            for r in rows:
                fh.write(json.dumps(r) + "\n")
    summarise(rows)
    print(f"{len(rows)} runs in {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
