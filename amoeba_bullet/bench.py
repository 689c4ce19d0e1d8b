"""Speed figures of the simulator: physics, the loop around it, scans, planning, batches.

:func:`run_bench` measures every figure ``amoeba-bullet bench`` prints, each repeated and
given as its median with the spread (min, max and every value) over the repeats:

* ``physics_rtf``: simulated seconds per wall second while the robot drives a fixed route
  (grid path, computed once) through a fixed generated building with its own closed-loop
  follower; ``physics_rtf_cpu`` the same per CPU second of this process (steadier when
  other processes share the cores). ``step_ms``: wall time of one ``stepSimulation``.
* ``loop_overhead_ratio``: a whole bullet-engine run (scans, planning, recording, the
  robot's own Python) over the time inside ``stepSimulation`` (counted by
  :meth:`amoeba_bullet.world.World.step`).
* ``scan_ms`` / ``scan_wrapper_ratio``: :meth:`LaserScanner.scan` against raw
  ``rayTestBatch`` on the same rays, interleaved (:func:`compare_scan`, a physics step
  before each cast as in a run), for a planar 360-beam scan and the simulation's 10 x 360
  scanner on the robot; ``raw_ray_ms`` the bare cast with the robot's links skipped as
  ``scan()`` skips them.
* ``plan_ms``: median ``decide()`` at 360 obstacle points, c3 = 16, every planner.
* ``scan_route_s``: CPU seconds of one route through the scan (:func:`scan_route_times`),
  the median of each repeat's plans.
* ``map_decide_ms``: the mapping planner's ``decide()`` over a whole planar run on a
  generated 20 x 12 m building (:data:`MAP_BUILDING_SEED`, 0.05 m map): the run's median
  and P90 (``run_median``, ``run_p90``), and the median of its plans (``plan``).
* ``planar_decisions_per_s``: whole planar-engine runs, one core, every planner.
* ``batch_speedup_2_workers``: :func:`amoeba_bullet.batch.run_batch` with 2 workers over 1,
  each batch a fresh Python process as the command is (``batch_cpu_s``: their CPU time).
* ``rss_growth_mb_per_100_runs``: resident memory growth over bullet runs that reuse one
  loaded world, as batch workers do.

Everything runs through the public APIs (``Simulation(...).run()``, ``Robot``, ``World``,
``run_batch``); ``benchmarks/bench_scanner.py`` and ``bench_planner.py`` use the same
measuring functions.
"""

from __future__ import annotations

import gc
import os
import platform
import statistics
import tempfile
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: The fixed building of the physics and loop figures: 10 x 6 m, two rooms joined by a
#: doorway the travelling shape fits, rubble on the floor (generator defaults otherwise).
BENCH_BUILDING = {"seed": 4, "extent": (10.0, 6.0), "rooms": (2, 1), "d_only_rooms": 0,
                  "n_d_gaps": 0, "n_narrow_gaps": 0, "start_goal": "rooms"}

#: Clearance kept from the occupancy grid's obstacles by the route, beyond half the
#: travelling shape's width, m.
ROUTE_MARGIN_M = 0.04

#: Cell size of the grid the route is planned on, m.
ROUTE_RESOLUTION_M = 0.05

#: The generated building (generator defaults: 20 x 12 m, six rooms) of ``map_decide_ms``:
#: the study's second building, whose run takes about 60 decisions.
MAP_BUILDING_SEED = 1001


@dataclass(frozen=True)
class BenchSettings:
    """How much of each figure to measure; :meth:`quick` is the smoke-test size."""

    repeats: int = 3
    route_s: float = 120.0  # simulated seconds of the physics route at most
    loop_decisions: int = 20  # decisions of each bullet-engine run
    scan_repeats: int = 100
    plan_repeats: int = 150
    route_repeats: int = 5  # routes through the scan per repeat
    map_decisions: int = 1500  # decision budget of each mapping-planner run
    planar_decisions: int = 200  # decision budget per planar run
    planar_seeds: int = 2
    batch_seeds: int = 4  # of each of two planners: 8 runs
    batch_engine: str = "bullet"
    batch_decisions: int = 16
    rss_runs: int = 15
    rss_warmup: int = 2
    quick: bool = False

    @classmethod
    def full(cls) -> BenchSettings:
        return cls()

    @classmethod
    def quick_settings(cls) -> BenchSettings:
        return cls(repeats=2, route_s=3.0, loop_decisions=1, scan_repeats=5, plan_repeats=6,
                   route_repeats=1, map_decisions=3, planar_decisions=10, planar_seeds=1,
                   batch_seeds=1, batch_engine="planar", batch_decisions=20, rss_runs=1,
                   rss_warmup=1, quick=True)


def spread(values: list[float], digits: int = 4) -> dict:
    """Median, min, max and every value of a repeated figure."""
    vals = [float(v) for v in values]
    return {"median": round(statistics.median(vals), digits), "min": round(min(vals), digits),
            "max": round(max(vals), digits), "values": [round(v, digits) for v in vals]}


# -- the building and its route ---------------------------------------------------------------
def bench_scene():
    """The fixed generated building (a :class:`~amoeba_bullet.scene.Scene`)."""
    from amoeba_bullet.scene import generate_building

    params = {k: v for k, v in BENCH_BUILDING.items() if k != "seed"}
    scene, _ = generate_building(BENCH_BUILDING["seed"], **params)
    return scene


def grid_route(scene, half_width_m: float) -> list[tuple[float, float]]:
    """Waypoints (m) from the scene's start to its goal: the shortest 8-connected path on
    its occupancy grid inflated by ``half_width_m``, cut into straight pieces that stay on
    free cells. Raises RuntimeError when the goal cannot be reached."""
    from amoeba_bullet.scene.generator import dilate

    res = ROUTE_RESOLUTION_M
    grid, origin, res = scene.occupancy_grid(res)
    free = ~dilate(grid, half_width_m / res)
    ny, nx = free.shape

    def cell(xy):
        return (min(ny - 1, int((xy[1] - origin[1]) / res)),
                min(nx - 1, int((xy[0] - origin[0]) / res)))

    start, goal = cell(scene.start.xy), cell(scene.goal.xy)
    free[start] = free[goal] = True
    prev = {start: None}
    todo = deque([start])
    while todo and goal not in prev:
        j, i = todo.popleft()
        for dj in (-1, 0, 1):
            for di in (-1, 0, 1):
                c = (j + dj, i + di)
                if 0 <= c[0] < ny and 0 <= c[1] < nx and free[c] and c not in prev:
                    prev[c] = (j, i)
                    todo.append(c)
    if goal not in prev:
        raise RuntimeError(f"bench route: no path from {scene.start.xy} to {scene.goal.xy}")
    cells = [goal]
    while prev[cells[-1]] is not None:
        cells.append(prev[cells[-1]])
    cells.reverse()

    def line_free(a, b) -> bool:
        n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
        return all(free[round(a[0] + (b[0] - a[0]) * t), round(a[1] + (b[1] - a[1]) * t)]
                   for t in np.linspace(0.0, 1.0, n))

    keep, k = [cells[0]], 0
    while k < len(cells) - 1:
        far = k + 1
        while far + 1 < len(cells) and line_free(cells[k], cells[far + 1]):
            far += 1
        keep.append(cells[far])
        k = far
    xy = [(origin[0] + (i + 0.5) * res, origin[1] + (j + 0.5) * res) for j, i in keep[1:]]
    return xy[:-1] + [tuple(scene.goal.xy)]


# -- physics ----------------------------------------------------------------------------------
def physics_once(scene, route, route_s: float) -> dict:
    """Load the building and the robot, drive the route for at most ``route_s`` simulated
    seconds; simulated time, wall and CPU time, and the time inside stepSimulation."""
    from amoeba_bullet.simulation import BulletContext

    ctx = BulletContext(scene)
    try:
        world, robot = ctx.world, ctx.robot
        ctx.reset()
        t_sim0, steps0 = world.sim_time_s, world.steps
        step_s0, step_c0 = world.step_wall_s, world.step_cpu_s
        wall0, cpu0 = time.perf_counter(), time.process_time()
        reached = 0
        for target in route:
            left = route_s - (world.sim_time_s - t_sim0)
            if left <= 0:
                break
            res = robot.drive_segment(target, timeout_s=min(left, 60.0))
            reached += bool(res.reached)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        sim = world.sim_time_s - t_sim0
        steps, step_s = world.steps - steps0, world.step_wall_s - step_s0
        step_cpu = world.step_cpu_s - step_c0
    finally:
        ctx.close()
    return {"sim_s": sim, "wall_s": wall, "cpu_s": cpu, "steps": steps, "step_s": step_s,
            "step_cpu_s": step_cpu,
            "segments_reached": reached}


def measure_physics(settings: BenchSettings, scene=None) -> dict:
    from amoeba_bullet.configurations import default_catalogue

    scene = scene or bench_scene()
    fp = default_catalogue()["T"].footprint
    route = grid_route(scene, 0.5 * fp.width_m + ROUTE_MARGIN_M)
    runs = [physics_once(scene, route, settings.route_s) for _ in range(settings.repeats)]
    return {
        "physics_rtf": spread([r["sim_s"] / r["wall_s"] for r in runs], 2),
        "physics_rtf_cpu": spread([r["sim_s"] / r["cpu_s"] for r in runs], 2),
        "step_ms": spread([1e3 * r["step_s"] / r["steps"] for r in runs]),
        "physics_route": {"waypoints": len(route), "sim_s": round(runs[0]["sim_s"], 2),
                          "segments_reached": runs[0]["segments_reached"]},
    }


# -- the whole loop in physics ----------------------------------------------------------------
def measure_loop(settings: BenchSettings, scene=None) -> dict:
    """Whole bullet-engine runs (shape-shifting planner): wall time of ``run()`` over the
    time inside ``stepSimulation`` during it."""
    from amoeba_bullet.simulation import Simulation

    scene = scene or bench_scene()
    ratios, cpu_ratios, rtfs = [], [], []
    for rep in range(settings.repeats):
        with Simulation(scene, planner="shape-shifting", engine="bullet", seed=rep,
                        max_decisions=settings.loop_decisions) as sim:
            world = sim.world
            s0, c0, t0 = world.step_wall_s, world.step_cpu_s, world.sim_time_s
            wall0, cpu0 = time.perf_counter(), time.process_time()
            sim.run()
            wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
            ratios.append(wall / max(world.step_wall_s - s0, 1e-9))
            cpu_ratios.append(cpu / max(world.step_cpu_s - c0, 1e-9))
            rtfs.append((world.sim_time_s - t0) / wall)
    return {"loop_overhead_ratio": spread(ratios, 3),
            "loop_overhead_ratio_cpu": spread(cpu_ratios, 3), "loop_rtf": spread(rtfs, 2)}


# -- scans ------------------------------------------------------------------------------------
def compare_scan(cid: int, scanner, repeats: int, pose=None,
                 between: Callable[[], None] | None = None) -> dict:
    """``scanner.scan(pose)`` against rayTestBatch on the same rays with the same thread
    count and ray mask, interleaved so that load changes hit both alike: medians (ms), their
    ratio, and the median difference of each pair (us, what the wrapper adds).
    ``between`` (untimed) runs before each cast, e.g. a physics step: in a run every scan
    follows steps, and the robot's links cost rays more after a step than right after the
    scanner put them back (:meth:`LaserScanner.skipping_excluded`)."""
    import pybullet as p

    params = scanner.params
    frame = scanner.sensor_frame(pose)
    dirs = params.directions() @ frame[:3]
    start = frame[3] + dirs * params.range_min_m
    end = frame[3] + dirs * params.range_max_m
    kw = {} if scanner.ray_mask == -1 else {"collisionFilterMask": scanner.ray_mask}

    def raw():
        # the bodies the scanner looks through are skipped the way scan() skips them
        with scanner.skipping_excluded():
            for k in range(0, len(start), 16383):  # rayTestBatch takes at most 16383 rays
                p.rayTestBatch(start[k : k + 16383], end[k : k + 16383],
                               numThreads=params.threads, physicsClientId=cid, **kw)

    raw()
    scanner.scan(pose=pose)
    raw_t, scan_t = [], []
    for _ in range(repeats):
        if between:
            between()
        t0 = time.perf_counter()
        raw()
        t1 = time.perf_counter()
        if between:
            between()
        t1b = time.perf_counter()
        scanner.scan(pose=pose)
        t2 = time.perf_counter()
        raw_t.append(t1 - t0)
        scan_t.append(t2 - t1b)
    raw_ms, scan_ms = 1e3 * statistics.median(raw_t), 1e3 * statistics.median(scan_t)
    added_us = 1e6 * statistics.median(s - r for r, s in zip(raw_t, scan_t, strict=True))
    return {"raw_ms": raw_ms, "scan_ms": scan_ms, "ratio": scan_ms / raw_ms,
            "added_us": added_us, "threads": params.threads}


def measure_scans(settings: BenchSettings, scene=None) -> dict:
    """Planar 360 and the simulation's scanner (10 x 360), both on the robot in the building."""
    from amoeba_bullet.scanner import LaserScanner, ScannerParams
    from amoeba_bullet.simulation import Simulation

    scene = scene or bench_scene()
    out: dict[str, dict[str, list]] = {"planar_360": {}, "simulation": {}}
    with Simulation(scene, planner="shape-shifting", engine="bullet", seed=0) as sim:
        cid = sim.world.client
        planar = LaserScanner(cid, ScannerParams(beams=360),
                              mount=(sim.robot.body, sim.robot.laser_link))
        sim.world.step(30)  # on its tracks, in contact with the floor, as in a run
        for _ in range(settings.repeats):
            for name, scanner in (("planar_360", planar), ("simulation", sim.scanner)):
                r = compare_scan(cid, scanner, settings.scan_repeats,
                                 between=lambda: sim.world.step(1))
                for k in ("scan_ms", "raw_ms", "ratio"):
                    out[name].setdefault(k, []).append(r[k])
    return {
        "scan_ms": {n: spread(v["scan_ms"]) for n, v in out.items()},
        "raw_ray_ms": {n: spread(v["raw_ms"]) for n, v in out.items()},
        "scan_wrapper_ratio": {n: spread(v["ratio"]) for n, v in out.items()},
    }


# -- planning ---------------------------------------------------------------------------------
def decision_latency(name: str, repeats: int, catalogue=None) -> list[float]:
    """Seconds of each ``decide()`` of planner ``name`` with 360 obstacle points and
    c3 = 16, at three poses near the Fig. 9 wall (in a small walled field, so that all 360
    beams hit within 8 m)."""
    from planner import make_planner
    from planner.planar_world import PlanarWorld
    from planner.scenarios import example_catalogue, fig9_narrow_gap

    catalogue = catalogue or example_catalogue()
    world = PlanarWorld(list(fig9_narrow_gap().polygons), (-2.0, -4.5, 7.5, 4.5))
    goal = (7.0, 0.0)
    kw = {}
    if name == "oracle":
        grid, origin, res = world.to_grid(0.1)
        kw = {"grid": grid, "origin_xy": origin, "resolution_m": res}
    out = []
    for pose in [(3.0, 0.1, 0.0), (1.0, 0.0, 0.0), (3.2, -1.5, 1.6)]:
        obs = world.observe(pose, "T", goal)
        if len(obs.obstacle_points) != 360:
            raise RuntimeError(f"expected 360 obstacle points at {pose}, got "
                               f"{len(obs.obstacle_points)}")
        pl = make_planner(name, catalogue, {"c3": 16}, seed=0, **kw)
        pl.reset(pose, goal, "T")
        for _ in range(max(1, repeats // 3)):
            t = time.perf_counter()
            pl.decide(obs)
            out.append(time.perf_counter() - t)
    return out


#: Where :func:`scan_route_times` plans: the robot in Fig. 11's dead end, facing back out of
#: it (where the paper's method without memory plans its first route), and the goal.
SCAN_ROUTE_POSE = (5.19, 0.47, 3.07)
SCAN_ROUTE_GOAL = (9.0, 0.0)


def scan_route_times(repeats: int) -> list[float]:
    """CPU seconds of each :func:`planner.scan_route.plan_scan_route` (T and the narrow
    shape, d_s and the goal tolerance of the defaults) through one 360-beam scan of Fig. 11
    from :data:`SCAN_ROUTE_POSE`, moved by 1 mm more for each repeat so that every plan is
    on a new grid (new masks and search; the kernels are kept between plans, as in a run)."""
    from planner.params import PlannerParams
    from planner.scan_route import plan_scan_route
    from planner.scenarios import example_catalogue, fig11_dead_end

    catalogue, prm = example_catalogue(), PlannerParams()
    world = fig11_dead_end().world()
    out = []
    for k in range(repeats):
        pose = (SCAN_ROUTE_POSE[0] + 1e-3 * k, *SCAN_ROUTE_POSE[1:])
        pts = world.observe(pose, "T", SCAN_ROUTE_GOAL).obstacle_points
        t = time.process_time()
        plan_scan_route(pts, pose, "T", SCAN_ROUTE_GOAL, catalogue, ["T", catalogue.narrow],
                        prm.safe_distance_m, prm.goal_tolerance_m)
        out.append(time.process_time() - t)
    return out


def measure_planning(settings: BenchSettings) -> dict:
    from planner import PLANNER_NAMES

    plan: dict[str, list[float]] = {n: [] for n in PLANNER_NAMES}
    routes: list[float] = []
    for _ in range(settings.repeats):
        for name in PLANNER_NAMES:
            plan[name].append(1e3 * statistics.median(decision_latency(name,
                                                                       settings.plan_repeats)))
        routes.append(statistics.median(scan_route_times(settings.route_repeats)))
    med, p90, plans = [], [], []
    for _ in range(settings.repeats):
        dec, pl = map_decision_times(settings.map_decisions)
        med.append(1e3 * float(np.median(dec)))
        p90.append(1e3 * float(np.percentile(dec, 90)))
        plans.append(1e3 * float(np.median(pl)) if pl else 0.0)
    return {"plan_ms": {n: spread(v) for n, v in plan.items()},
            "scan_route_s": spread(routes, 3),
            "map_decide_ms": {"run_median": spread(med), "run_p90": spread(p90),
                              "plan": spread(plans)}}


def map_decision_times(max_decisions: int) -> tuple[list[float], list[float]]:
    """Seconds of every ``decide()`` and of every plan of the mapping planner over a
    planar run on the generated building :data:`MAP_BUILDING_SEED`."""
    from amoeba_bullet.scene import generate_building
    from amoeba_bullet.simulation import Simulation

    scene, _ = generate_building(MAP_BUILDING_SEED)
    with Simulation(scene, planner="shape-shifting-map", engine="planar",
                    max_decisions=max_decisions) as sim:
        sim.run()
        return list(sim.planner.decision_times_s), list(sim.planner.plan_times_s)


def measure_planar_loop(settings: BenchSettings, scene=None) -> dict:
    """Decisions per wall second of whole planar-engine runs (one process, one core)."""
    from amoeba_bullet.simulation import Simulation
    from planner import PLANNER_NAMES

    scene = scene or bench_scene()
    rates: dict[str, list[float]] = {n: [] for n in PLANNER_NAMES}
    cpu_rates: dict[str, list[float]] = {n: [] for n in PLANNER_NAMES}
    for rep in range(settings.repeats):
        for name in PLANNER_NAMES:
            n, wall, cpu = 0, 0.0, 0.0
            for seed in range(settings.planar_seeds):
                with Simulation(scene, planner=name, engine="planar", seed=seed + rep,
                                max_decisions=settings.planar_decisions) as sim:
                    t, c = time.perf_counter(), time.process_time()
                    res = sim.run()
                    wall += time.perf_counter() - t
                    cpu += time.process_time() - c
                    n += res["decisions"]
            rates[name].append(n / wall)
            cpu_rates[name].append(n / max(cpu, 1e-9))
    return {"planar_decisions_per_s": {n: spread(v, 1) for n, v in rates.items()},
            "planar_decisions_per_cpu_s": {n: spread(v, 1) for n, v in cpu_rates.items()}}


# -- batches and memory -----------------------------------------------------------------------
#: What one batch of the batch figure runs, in a fresh Python process (``-c``): the sweep
#: ``sys.argv[2]`` (JSON) into folder ``sys.argv[3]`` with ``sys.argv[1]`` workers.
_BATCH_SCRIPT = """
import json, sys
from amoeba_bullet.batch import check_spec, run_batch
info = run_batch(check_spec(json.loads(sys.argv[2])), sys.argv[3], workers=int(sys.argv[1]),
                 progress=False)
print(json.dumps({"ran": info["ran"], "failed": info["failed"]}))
"""


def batch_run(engine: str, workers: int, seeds: int, max_decisions: int) -> dict:
    """One :func:`~amoeba_bullet.batch.run_batch` on narrow-passage with the shape-shifting
    and the fixed planner, ``seeds`` seeds each, in a new Python process, as
    ``amoeba-bullet batch`` runs it: planar runs with 1 worker are made in that process;
    physics runs, and every run with more workers, in worker processes that start,
    import and load the world as well (physics workers replaced every 20 runs). Wall seconds,
    CPU seconds of the process and its workers, and the runs made."""
    import json
    import resource
    import subprocess
    import sys

    spec = {"scenes": ["narrow-passage"], "planners": ["shape-shifting", "fixed"],
            "seeds": seeds, "engine": engine, "max_decisions": max_decisions}
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", _BATCH_SCRIPT, str(workers),
                               json.dumps(spec), out], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"bench batch with {workers} workers failed: "
                           f"{proc.stderr.strip().splitlines()[-1:]}")
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    if info["failed"] or info["ran"] != 2 * seeds:
        raise RuntimeError(f"bench batch with {workers} workers: {info}")
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "ran": info["ran"]}


def measure_batch(settings: BenchSettings) -> dict:
    """The same sweep with 1 and 2 workers, each a fresh process, interleaved: the wall
    time ratio, runs per minute, and the CPU seconds each took (what the second worker's
    start-up costs, whatever the machine's load)."""
    engine, budget = settings.batch_engine, settings.batch_decisions
    speedups, one, two, cpu1, cpu2 = [], [], [], [], []
    for _ in range(settings.repeats):
        r1 = batch_run(engine, 1, settings.batch_seeds, budget)
        r2 = batch_run(engine, 2, settings.batch_seeds, budget)
        one.append(r1["ran"] / r1["wall_s"] * 60.0)
        two.append(r2["ran"] / r2["wall_s"] * 60.0)
        cpu1.append(r1["cpu_s"])
        cpu2.append(r2["cpu_s"])
        speedups.append(r1["wall_s"] / r2["wall_s"])
    return {"batch_speedup_2_workers": spread(speedups, 3),
            "batch_runs_per_min": {"1": spread(one, 1), "2": spread(two, 1)},
            "batch_cpu_s": {"1": spread(cpu1, 2), "2": spread(cpu2, 2)},
            "batch_sweep": {"runs": 2 * settings.batch_seeds, "engine": engine,
                            "max_decisions": budget}}


def rss_mb() -> float:
    """Resident set size of this process, MB (from /proc; the peak where /proc is missing)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6
    except OSError:
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


def measure_rss(settings: BenchSettings, scene=None) -> dict:
    """Resident memory growth over short bullet runs that share one loaded world (as batch
    workers run them), after warm-up runs: MB per run (least-squares slope) x 100."""
    from amoeba_bullet.simulation import BulletContext, Simulation

    scene = scene or bench_scene()
    ctx = BulletContext(scene)
    growth = []
    try:
        def one(seed: int) -> None:
            with Simulation(scene, planner="shape-shifting", engine="bullet", seed=seed,
                            max_decisions=2, context=ctx) as sim:
                sim.run()

        for k in range(settings.rss_warmup):
            one(k)
        for rep in range(settings.repeats):
            # the slope of a line through the RSS after every run: one reading swings by
            # megabytes as the allocator keeps or returns freed arrays
            gc.collect()
            samples = [rss_mb()]
            for k in range(settings.rss_runs):
                one(k + rep)
                gc.collect()
                samples.append(rss_mb())
            slope = np.polyfit(np.arange(len(samples)), samples, 1)[0]
            growth.append(100.0 * float(slope))
    finally:
        ctx.close()
    return {"rss_growth_mb_per_100_runs": spread(growth, 2), "rss_mb": round(rss_mb(), 1)}


# -- all of it --------------------------------------------------------------------------------
#: Figure groups in the order they are measured and printed.
GROUPS: tuple[tuple[str, Callable], ...] = (
    ("physics", measure_physics),
    ("loop", measure_loop),
    ("scans", measure_scans),
    ("planning", lambda s, scene=None: measure_planning(s)),
    ("planar loop", measure_planar_loop),
    ("batch", lambda s, scene=None: measure_batch(s)),
    ("memory", measure_rss),
)

#: The keys every bench result holds (the JSON file's top level).
FIGURES = ("physics_rtf", "physics_rtf_cpu", "step_ms", "loop_overhead_ratio", "scan_ms",
           "scan_wrapper_ratio", "plan_ms", "scan_route_s", "map_decide_ms",
           "planar_decisions_per_s",
           "batch_speedup_2_workers", "rss_growth_mb_per_100_runs")


def run_bench(settings: BenchSettings, report: Callable[[str, dict], None] | None = None
              ) -> dict:
    """Every figure; ``report(group, figures)`` is called as each group finishes."""
    import pybullet  # noqa: F401  (its version line prints once, before the figures)

    scene = bench_scene()
    out: dict = {"quick": settings.quick, "repeats": settings.repeats,
                 "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                             "platform": platform.platform()}}
    t0 = time.perf_counter()
    out["group_seconds"] = {}
    for group, fn in GROUPS:
        g_wall, g_cpu = time.perf_counter(), time.process_time()
        figures = fn(settings, scene=scene)
        out.update(figures)
        out["group_seconds"][group] = {"wall": round(time.perf_counter() - g_wall, 2),
                                       "cpu": round(time.process_time() - g_cpu, 2)}
        if report:
            report(group, figures)
    out["bench_wall_s"] = round(time.perf_counter() - t0, 1)
    return out


def format_figures(figures: dict) -> list[str]:
    """Lines ``name: median (min .. max)`` for a group's figures, nested ones by name."""
    lines = []
    for key, val in figures.items():
        if isinstance(val, dict) and "median" in val:
            lines.append(f"  {key}: {val['median']:g} ({val['min']:g} .. {val['max']:g})")
        elif isinstance(val, dict) and all(isinstance(v, dict) and "median" in v
                                           for v in val.values()):
            for sub, v in val.items():
                lines.append(f"  {key}[{sub}]: {v['median']:g} ({v['min']:g} .. {v['max']:g})")
        else:
            lines.append(f"  {key}: {val}")
    return lines


__all__ = ["BENCH_BUILDING", "FIGURES", "BenchSettings", "batch_run", "compare_scan",
           "decision_latency", "scan_route_times",
           "format_figures", "grid_route", "run_bench", "spread"]
