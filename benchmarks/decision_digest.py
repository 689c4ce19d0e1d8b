"""Digest of every planner decision over a set of planar episodes, to show that a change
to the planner's speed leaves every decision as it was.

    PYTHONPATH=. python benchmarks/decision_digest.py write  out/digest-before.json
    PYTHONPATH=. python benchmarks/decision_digest.py check  out/digest-before.json
    PYTHONPATH=. python benchmarks/decision_digest.py check  out/a.json,out/b.json fig9 map

``write`` runs every episode (the planner presets with every planner of :data:`PLANNERS`,
the oracle and the mapping planner; the generated buildings 0..9 as the study builds them,
with the planners of :data:`PLANNERS`) and stores, per episode, a SHA-256 over every
decision (target, configuration, state, heading, reason, clearance, unreachable) and every
pose, the episode's end and the routes through the scan it planned (their states).
``check`` runs them again and names each episode whose digest differs (or has no
reference); several reference files may be given, comma-separated. Arguments after the
file keep only the episodes whose name holds one of them. Both print what each episode
cost (CPU s, the median and P90 of its decide() in ms, the seconds of its routes through
the scan).
"""

from __future__ import annotations

import hashlib
import json
import statistics
import sys
import time

import numpy as np

PLANNERS = ("shape-shifting", "shape-shifting-no-memory", "fixed")
PRESETS = ("fig9", "fig10", "fig11", "open")
BUILDINGS = tuple(range(10))


def _f(v) -> str:
    return repr(float(v))


def decision_text(d) -> str:
    """Every field of a decision that the loop or a rule reads, floats exactly."""
    return "|".join([_f(d.target_xy[0]), _f(d.target_xy[1]), d.configuration, str(d.state),
                     _f(d.heading_rad), str(d.reason), _f(d.clearance_m),
                     str(d.target_goal and tuple(_f(v) for v in d.target_goal)),
                     str(d.unreachable), str(d.index)])


def route_text(path) -> str:
    if path is None:
        return "none"
    return "|".join([np.asarray(path.points, float).tobytes().hex(),
                     np.asarray(path.headings, float).tobytes().hex(),
                     ",".join(path.configurations), _f(path.length_m), _f(path.cost)])


class RouteRecorder:
    """Wraps planner.state_scan_route.plan_scan_route: keeps each result and its time."""

    def __init__(self):
        import planner.state_scan_route as ssr

        self.mod, self.orig = ssr, ssr.plan_scan_route
        self.texts, self.seconds = [], []

    def __enter__(self):
        def wrapped(*a, **kw):
            t = time.process_time()
            out = self.orig(*a, **kw)
            self.seconds.append(time.process_time() - t)
            self.texts.append(route_text(out))
            return out

        self.mod.plan_scan_route = wrapped
        return self

    def __exit__(self, *exc):
        self.mod.plan_scan_route = self.orig


class TimedPlanner:
    """Forwards to a planner, timing each decide()."""

    def __init__(self, inner):
        self.inner, self.times = inner, []

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def reset(self, *a, **kw):
        return self.inner.reset(*a, **kw)

    def decide(self, obs):
        t = time.perf_counter()
        d = self.inner.decide(obs)
        self.times.append(time.perf_counter() - t)
        return d


def digest_result(res, routes: list[str]) -> str:
    h = hashlib.sha256()
    for d in res.decision_list:
        h.update(decision_text(d).encode())
    h.update(np.asarray(res.path, float).tobytes())
    h.update(np.asarray(res.headings, float).tobytes())
    h.update(f"{res.status}|{res.unreachable_reason}|{res.final_configuration}".encode())
    for r in routes:
        h.update(r.encode())
    return h.hexdigest()


def preset_episode(preset: str, planner_name: str, seed: int = 0, max_decisions: int = 600):
    """(result, routes, decide seconds, route seconds) of one preset episode."""
    from planner import make_planner
    from planner.planar_world import run_episode
    from planner.scenarios import SCENARIOS, example_catalogue

    sc = SCENARIOS[preset]()
    world = sc.world()
    kw = {"bounds": sc.bounds} if planner_name == "shape-shifting-map" else {}
    if planner_name == "oracle":
        grid, origin, res = world.to_grid(0.1)
        kw = {"grid": grid, "origin_xy": origin, "resolution_m": res}
    pl = TimedPlanner(make_planner(planner_name, example_catalogue(), {}, seed=seed, **kw))
    with RouteRecorder() as rec:
        res = run_episode(world, pl, sc.start_pose, sc.goal, max_decisions=max_decisions)
    return res, rec.texts, pl.times, rec.seconds


def building_episode(seed: int, planner_name: str, max_decisions: int = 600):
    """The same for generated building ``seed`` (generator defaults, as the study runs it)
    through :class:`amoeba_bullet.simulation.Simulation` on the planar engine."""
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(seed)
    sim = Simulation(scene, planner=planner_name, engine="planar", seed=0,
                     max_decisions=max_decisions)
    pl = TimedPlanner(sim.planner)
    sim.episode.planner = pl
    with RouteRecorder() as rec:
        res = sim.episode.run()
    sim.close()
    return res, rec.texts, pl.times, rec.seconds


def episodes():
    for p in PRESETS:
        for name in (*PLANNERS, "oracle", "shape-shifting-map"):
            yield f"{p}/{name}", lambda p=p, name=name: preset_episode(p, name)
    for s in BUILDINGS:
        for name in PLANNERS:
            yield f"building{s}/{name}", lambda s=s, name=name: building_episode(s, name)


def run_all(only=None) -> dict:
    out = {}
    for key, fn in episodes():
        if only and not any(o in key for o in only):
            continue
        c0 = time.process_time()
        res, routes, dec, rt = fn()
        cpu = time.process_time() - c0
        ms = np.array(dec) * 1e3
        out[key] = {"digest": digest_result(res, routes), "status": res.status,
                    "decisions": len(res.decision_list), "routes": len(routes), "cpu_s": cpu,
                    "decide_median_ms": float(np.median(ms)) if len(ms) else 0.0,
                    "decide_p90_ms": float(np.percentile(ms, 90)) if len(ms) else 0.0,
                    "decide_total_s": float(ms.sum() / 1e3),
                    "route_s": [round(v, 3) for v in rt]}
        r = out[key]
        print(f"{key:40s} {r['status']:11s} n={r['decisions']:4d} routes={r['routes']:2d} "
              f"cpu={cpu:6.2f}s decide med={r['decide_median_ms']:.3f} "
              f"p90={r['decide_p90_ms']:.3f} ms route_s={sum(rt):.2f}", flush=True)
    return out


def main(argv) -> int:
    mode, path, only = argv[1], argv[2], argv[3:]
    out = run_all(only)
    total = {k: round(sum(v[k] for v in out.values()), 2)
             for k in ("cpu_s", "decide_total_s")}
    total["route_s"] = round(sum(sum(v["route_s"]) for v in out.values()), 2)
    total["decisions"] = sum(v["decisions"] for v in out.values())
    allms = statistics.median(v["decide_median_ms"] for v in out.values())
    print("total", total, "median of episode medians", round(allms, 3))
    if mode == "write":
        with open(path, "w", encoding="utf-8") as f:
            json.dump({"episodes": out, "total": total}, f, indent=1)
        return 0
    ref = {}
    for one in path.split(","):  # several reference files: their episodes together
        with open(one, encoding="utf-8") as f:
            ref.update(json.load(f)["episodes"])
    missing = [k for k in out if k not in ref]
    bad = [k for k in out if k in ref and ref[k]["digest"] != out[k]["digest"]]
    for k in bad:
        print("DIFFERS", k, ref[k]["status"], ref[k]["decisions"], "->", out[k]["status"],
              out[k]["decisions"])
    for k in missing:
        print("NO REFERENCE", k)
    print("identical" if not bad else f"{len(bad)} episodes differ", f"({len(out)} checked)")
    return 1 if bad or missing else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
