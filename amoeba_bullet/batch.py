"""Batch runs: a sweep of scenes x planners x seeds x parameter grids, run headless in
parallel worker processes (or on a Dask cluster), appended to ``results.jsonl`` as each run
ends, and resumable.

The sweep file (YAML)::

    scenes: [narrow-passage, my/scene.yaml]   # files or preset names
    generator_seeds: [3, 4]                   # collapsed buildings generated on the fly
    planners: [shape-shifting, fixed]
    seeds: 5                                  # 0..4, or a list [0, 7, 9]
    engine: planar                            # or bullet
    configuration: T                          # optional start shape / fixed planner's shape
    params: {c3: [12, 16], d_s: [0.1]}        # grid: every combination is run
    max_time_s: 600                           # optional budgets
    max_decisions: 600
    workers: 2                                # optional; --workers overrides it

Every line of ``results.jsonl`` has the fields of ``result.json`` plus ``run_key`` and the
sweep keys (``scene``, ``scene_label``, ``planner``, ``seed``, ``engine`` and the grid
values under ``grid``). Only the parent process writes the file, one whole line per
finished run, so a killed batch loses at most the runs in flight; running the same command
again skips every ``run_key`` already in the file. A second batch started on a folder
while one runs there is refused (the folder is locked, see :mod:`amoeba_bullet.locks`), so
no run is done twice. The key holds everything that decides a
run (a scene file by name and content digest, planner, seed, engine, grid values, start
configuration, budgets), so changing any of them runs again instead of reusing old lines.
A run that raises is appended to ``failed.jsonl`` instead, and the other runs go on.
Physics runs are always made in worker processes replaced every
:data:`BULLET_RUNS_PER_WORKER` runs (with ``workers: 1`` too); planar runs with one worker
run in the batch's own process.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from pathlib import Path

import yaml

from amoeba_bullet.errors import UserInputError
from planner.checks import is_int

BULLET_RUNS_PER_WORKER = 20
"""A worker process of a physics sweep makes this many runs, then a new one takes over
(a few seconds to start). One process making physics runs one after another grows
(``benchmarks/bench_soak.py --in-process``: +30 to +95 MB of resident memory per 100 runs
of 40 decisions), in native memory used during the runs: not Python objects (tracemalloc
flat but for the oracle's bounded masks) and not closed worlds (100 worlds of two mesh
scenes loaded and closed in a row: +1 to +2 MB). A new process starts from nothing, so the
memory of a physics sweep stays bounded whatever its length. A sweep with one worker
makes its physics runs in such a process too, never in the batch's own."""

SPEC_KEYS = ("scenes", "generator_seeds", "planners", "seeds", "engine", "configuration",
             "params", "max_time_s", "max_decisions", "workers")


def load_spec(path: str | os.PathLike) -> dict:
    """Read and check a sweep file; raises :class:`UserInputError` naming the bad key."""
    path = Path(path)
    if not path.is_file():
        raise UserInputError(f"sweep file {str(path)!r} does not exist")
    try:
        spec = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise UserInputError(f"sweep file {str(path)!r} is not valid YAML: "
                             f"{str(exc).splitlines()[0]}") from None
    if not isinstance(spec, dict):
        raise UserInputError(f"sweep file {str(path)!r}: expected a mapping of keys")
    return check_spec(spec, base_dir=path.parent)


def check_spec(spec: dict, base_dir: Path = Path(".")) -> dict:
    """Check a sweep (the sweep file's mapping; paths relative to ``base_dir``) and return
    it completed: scene paths resolved, seeds as a list, the parameter grid as lists."""
    import planner as planner_pkg

    if not isinstance(spec, dict):
        raise UserInputError(f"sweep: expected a mapping of keys, got {type(spec).__name__}")
    for key in spec:
        if key not in SPEC_KEYS and key != "scene_names":  # scene_names: set by a check
            raise UserInputError(f"sweep file: unknown key {key!r}; valid keys are "
                                 f"{', '.join(SPEC_KEYS)}")
    out = dict(spec)
    out.update(_check_scenes(spec, base_dir))
    planners = spec.get("planners")
    if not planners or not isinstance(planners, list):
        raise UserInputError("sweep file: 'planners' must be a non-empty list")
    planners = [_planner_entry(name, base_dir, planner_pkg.PLANNER_NAMES) for name in planners]
    out["planners"] = planners
    _no_duplicates("planners", planners)
    out["seeds"] = _check_seeds(spec.get("seeds", 1))
    out.update(_check_budgets(spec))
    cfg = spec.get("configuration")
    if cfg is not None:
        from amoeba_bullet.configurations import default_catalogue

        names = default_catalogue().names
        if cfg not in names:
            raise UserInputError(f"sweep file: configuration {cfg!r}; valid names are "
                                 f"{', '.join(names)}")
    engine = spec.get("engine", "planar")
    if engine not in ("bullet", "planar"):
        raise UserInputError(f"sweep file: engine {engine!r}; expected bullet or planar")
    out["engine"] = engine
    out["params"] = _check_grid(spec.get("params") or {})
    return out


def _check_scenes(spec: dict, base_dir: Path) -> dict:
    """The sweep's ``scenes`` resolved to files (and their names as given) and its
    ``generator_seeds`` checked."""
    from amoeba_bullet.scene import resolve_scene

    scenes = spec.get("scenes") or []
    gen = spec.get("generator_seeds") or []
    if not isinstance(scenes, list) or not isinstance(gen, list):
        raise UserInputError("sweep file: 'scenes' and 'generator_seeds' must be lists")
    if not scenes and not gen:
        raise UserInputError("sweep file: give at least one of 'scenes' or 'generator_seeds'")
    resolved = []
    for s in scenes:
        candidate = Path(str(s))
        if not candidate.is_absolute() and (base_dir / candidate).is_file():
            candidate = base_dir / candidate
            resolved.append(str(candidate.resolve()))
            continue
        try:
            resolved.append(str(resolve_scene(str(s))))
        except UserInputError:
            from amoeba_bullet.scene.presets import preset_names

            raise UserInputError(
                f"sweep file: scenes entry {s!r} is neither a scene file (paths are relative "
                f"to the sweep file's folder) nor a preset; presets: "
                f"{', '.join(preset_names())}") from None
    _no_duplicates("scenes", [str(Path(r).resolve()) for r in resolved], scenes)
    for g in gen:
        if not is_int(g) or g < 0:
            raise UserInputError(f"sweep file: generator_seeds entry {g!r} is not an integer "
                                 ">= 0")
    _no_duplicates("generator_seeds", gen)
    return {"scenes": resolved, "scene_names": [str(s) for s in scenes]}


def _check_seeds(seeds) -> list:
    """A count of seeds (0..N-1) or a list of seeds, as a list."""
    if is_int(seeds) and seeds >= 1:
        return list(range(seeds))
    if isinstance(seeds, list) and seeds and all(is_int(s) and s >= 0 for s in seeds):
        _no_duplicates("seeds", seeds)
        return seeds
    raise UserInputError(f"sweep file: 'seeds' {seeds!r} must be a count >= 1 or a list "
                         "of integers >= 0")


def _check_budgets(spec: dict) -> dict:
    """``max_time_s``, ``max_decisions`` and ``workers``, those given or defaulted."""
    out = {}
    for key, default, kind, low in (("max_time_s", 600.0, "a number", 0.0),
                                    ("max_decisions", 600, "an integer", 0),
                                    ("workers", None, "an integer", 0)):
        value = spec.get(key, default)
        if value is None:
            continue
        number = is_int(value) or (kind == "a number" and isinstance(value, float)
                                    and math.isfinite(value))
        if not number or value <= low:
            raise UserInputError(f"sweep file: {key} {value!r}: expected {kind} > {low:g}")
        out[key] = value
    return out


def _check_grid(params) -> dict:
    """The parameter grid: every key to a list of values, each combination valid."""
    from planner.params import PlannerParams

    if not isinstance(params, dict):
        raise UserInputError("sweep file: 'params' must map parameter names to lists")
    grid = {}
    for key, values in params.items():
        values = values if isinstance(values, list) else [values]
        if not values:
            raise UserInputError(f"sweep file: params {key!r} has no values")
        _no_duplicates(f"params {key!r}", [json.dumps(v) for v in values], values)
        grid[str(key)] = values
    for combo in _grid(grid):
        try:
            PlannerParams.from_mapping(combo).validate()
        except ValueError as exc:
            raise UserInputError(f"sweep file: params {combo}: {exc}") from None
    return grid




def _planner_entry(name, base_dir: Path, builtin: tuple) -> str:
    """A sweep's planner: a built-in name, ``package.module:Class``, or ``file.py:Class``
    (a relative file is found from the sweep file's folder and kept as an absolute path)."""
    if isinstance(name, str) and name in builtin:
        return name
    if not isinstance(name, str) or ":" not in name:
        raise UserInputError(f"sweep file: unknown planner {name!r}; valid planners are "
                             f"{', '.join(builtin)}, or package.module:Class or "
                             "file.py:Class")
    where, _, cls = name.rpartition(":")
    if where.endswith(".py"):
        path = Path(where) if Path(where).is_absolute() else Path(base_dir) / where
        if not path.is_file():
            raise UserInputError(f"sweep file: planner {name!r}: no file {path}")
        return f"{path.resolve()}:{cls}"
    return name


def _no_duplicates(key: str, values: list, shown: list | None = None) -> None:
    """Raise naming the first entry of ``key`` listed twice (``shown``: how to name it)."""
    seen = set()
    for i, value in enumerate(values):
        if value in seen:
            name = (shown or values)[i]
            raise UserInputError(f"sweep file: {key} lists {name!r} twice; each run must be "
                                 "distinct")
        seen.add(value)


def _scene_digest(path: str) -> str:
    """First 16 hex digits of the scene file's SHA-256: two files of the same name are two
    scenes, and an edited file is a new one."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
    except OSError as exc:
        raise UserInputError(f"sweep file: cannot read scene {path!r} ({exc.strerror})") from None


def _grid(grid: dict) -> list[dict]:
    keys = sorted(grid)
    return [dict(zip(keys, vals, strict=True))
            for vals in itertools.product(*(grid[k] for k in keys))] or [{}]


def expand(spec: dict) -> list[dict]:
    """Every run of the sweep, in a stable order, each with a unique ``run_key``.

    The key names what decides a run's result: the scene (a file by its name and the
    digest of its content, so the key survives moving the files; a generated building by
    its seed), planner, seed, engine, grid values, start configuration and the budgets.
    ``scene_label`` is the scene as the sweep file names it (for the summary)."""
    names = spec.get("scene_names") or [Path(s).name for s in spec["scenes"]]
    scene_refs = [("file", s, label, [Path(s).name, _scene_digest(s)])
                  for s, label in zip(spec["scenes"], names, strict=True)]
    scene_refs += [("generated", g, f"building-{g}", g)
                   for g in spec.get("generator_seeds") or []]
    runs, seen = [], {}
    for (kind, ref, label, ident), planner, seed, combo in itertools.product(
            scene_refs, spec["planners"], spec["seeds"], _grid(spec["params"])):
        run = {"scene_ref": [kind, ref], "scene_label": label, "planner": planner,
               "seed": seed, "engine": spec["engine"], "grid": combo,
               "configuration": spec.get("configuration"),
               "max_time_s": float(spec.get("max_time_s", 600.0)),
               "max_decisions": int(spec.get("max_decisions", 600))}
        key = {k: run[k] for k in ("planner", "seed", "engine", "grid", "configuration",
                                   "max_time_s", "max_decisions")}
        key["scene_ref"] = [kind, ident]
        run["run_key"] = json.dumps(key, sort_keys=True)
        if run["run_key"] in seen:
            raise UserInputError(f"sweep file: scenes {seen[run['run_key']]!r} and {label!r} "
                                 "are identical scene files; list one of them")
        seen[run["run_key"]] = label
        runs.append(run)
    return runs


# -- worker side ----------------------------------------------------------------------------
_SCENES: dict = {}
_CONTEXTS: dict = {}


def _scene_for(ref, generated_dir: str | None):
    from amoeba_bullet.simulation import load_scene

    key = tuple(ref)
    if key not in _SCENES:
        kind, value = ref
        if kind == "generated":
            from amoeba_bullet.scene import generate_building, write_building

            scene, meta = generate_building(int(value))
            if generated_dir:
                write_building(scene, meta, Path(generated_dir) / f"building-{value}",
                               png=False)
            _SCENES[key] = scene
        else:
            _SCENES[key] = load_scene(value)
    return _SCENES[key]


def execute_run(run: dict, generated_dir: str | None = None) -> dict:
    """Run one sweep entry in this process; the scene (and for the bullet engine, the loaded
    PyBullet world) is kept per process and reset with a saved state between runs."""
    from amoeba_bullet.simulation import BulletContext, Simulation

    scene = _scene_for(run["scene_ref"], generated_dir)
    cfg = run.get("configuration") or "T"
    context = None
    if run["engine"] == "bullet":
        key = (tuple(run["scene_ref"]), cfg)
        if key not in _CONTEXTS:
            for old in _CONTEXTS.values():  # one world per process at a time
                old.close()
            _CONTEXTS.clear()
            _CONTEXTS[key] = BulletContext(scene, cfg)
        context = _CONTEXTS[key]
    with Simulation(scene, planner=run["planner"], seed=run["seed"], engine=run["engine"],
                    configuration=cfg, params=run["grid"], max_time_s=run["max_time_s"],
                    max_decisions=run["max_decisions"], context=context) as sim:
        sim.run()
        result = sim.result()
    result.update(run_key=run["run_key"], grid=run["grid"], scene_ref=run["scene_ref"],
                  scene_label=run["scene_label"], worker_pid=os.getpid())
    return result


# -- parent side ----------------------------------------------------------------------------
def _needs_recycling(runs: list[dict]) -> bool:
    """Whether the runs go to worker processes replaced every few runs (physics runs)."""
    return any(r.get("engine") == "bullet" for r in runs)


def run_locally(runs: list[dict], workers: int, recycle: bool, fn=None, *args):
    """Make ``fn(run, *args)`` (default :func:`execute_run`) of every run in ``workers``
    spawned processes and yield ``(run, future)`` as each ends. With ``recycle`` (physics
    sweeps) a process makes at most :data:`BULLET_RUNS_PER_WORKER` runs, then a new one
    takes its place, so that no process runs long enough to grow; a process that dies
    (its run's future holds ``BrokenProcessPool``) is replaced too.

    Each worker is a one-process executor given one run at a time and replaced here:
    ``ProcessPoolExecutor(max_tasks_per_child=...)`` stops replacing its processes once
    runs are queued, and the batch then waits forever (CPython issue 115634, Python 3.11
    to 3.13)."""
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    fn = fn or execute_run
    ctx = mp.get_context("spawn")
    limit = BULLET_RUNS_PER_WORKER if recycle else None
    queue = list(runs)[::-1]  # popped from the end: the runs in their order
    pools: list = [None] * max(1, int(workers))
    made = [0] * len(pools)
    flying: dict = {}  # future -> (worker, run)

    def feed(k: int, replace: bool = False) -> None:
        if not queue:
            return
        if pools[k] is None or replace or (limit and made[k] >= limit):
            if pools[k] is not None:
                pools[k].shutdown(wait=True)
            pools[k], made[k] = ProcessPoolExecutor(1, mp_context=ctx), 0
        run = queue.pop()
        made[k] += 1
        flying[pools[k].submit(fn, run, *args)] = (k, run)

    try:
        for k in range(len(pools)):
            feed(k)
        while flying:
            done, _ = wait(list(flying), return_when=FIRST_COMPLETED)
            for fut in done:
                k, run = flying.pop(fut)
                yield run, fut
                feed(k, replace=isinstance(fut.exception(), BrokenProcessPool))
    finally:
        for pool in pools:
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)


def read_done(results_path: Path) -> dict[str, dict]:
    """Finished runs in ``results.jsonl`` by run key; a torn last line is ignored."""
    done = {}
    if results_path.exists():
        for line in results_path.read_text(encoding="utf-8").splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            done[row["run_key"]] = row
    return done


def _append(results_path: Path, row: dict) -> None:
    data = (json.dumps(row, sort_keys=True) + "\n").encode()
    fd = os.open(results_path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, data)
        os.fsync(fd)
    finally:
        os.close(fd)


def _repair_tail(results_path: Path) -> None:
    """Drop a torn last line (a batch killed while writing) so appends start on a new line."""
    if not results_path.exists():
        return
    data = results_path.read_bytes()
    if data and not data.endswith(b"\n"):
        results_path.write_bytes(data[: data.rfind(b"\n") + 1])


def run_batch(spec: dict, out_dir: str | os.PathLike, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True,
              connect_timeout_s: float = 20.0) -> dict:
    """Run every sweep entry not yet in ``out_dir/results.jsonl``; writes the summary table
    at the end. ``workers``: local processes (default the sweep's ``workers``, else 2);
    with one, planar runs are made in this process and physics runs in one worker process
    replaced every :data:`BULLET_RUNS_PER_WORKER` runs (:func:`run_locally`).
    A run that raises (a scene whose start the robot does not fit, a bug) does not stop the
    others: it is appended to ``out_dir/failed.jsonl`` with its error, is not in
    ``results.jsonl``, and so runs again when the batch is resumed.

    Returns counts (``other_lines``: lines of the file that belong to no run of this sweep,
    such as another sweep's or ones written before a run's key held its budgets; they are
    kept and not counted; ``failed``: runs that raised) and the summary rows.

    One batch at a time per folder: ``out_dir`` is locked for the whole batch
    (:mod:`amoeba_bullet.locks`); a second batch on it raises
    :class:`~amoeba_bullet.locks.FolderBusyError` naming the holder (pid, host, start)."""
    from amoeba_bullet import locks
    from amoeba_bullet.run_output import prepare_out_dir

    out = prepare_out_dir(out_dir, lock=False)
    with locks.held(out, "--out"):
        return _run_sweep(spec, out, workers, scheduler, progress, connect_timeout_s)


def _run_sweep(spec: dict, out: Path, workers: int | None, scheduler: str | None,
               progress: bool, connect_timeout_s: float) -> dict:
    """:func:`run_batch` once ``out`` is held."""
    # Longer than 80 lines on purpose: the parent's one loop over local workers or a Dask
    # cluster, with the one writer of results.jsonl and failed.jsonl, kept in one place.
    from amoeba_bullet.progress import progress_bar
    from amoeba_bullet.summary import summarise, write_summary

    workers = int(workers or spec.get("workers") or 2)
    results_path = out / "results.jsonl"
    _repair_tail(results_path)
    runs = expand(spec)
    done = read_done(results_path)
    todo = [r for r in runs if r["run_key"] not in done]
    gen_dir = str(out / "generated")
    bar = progress_bar(None, total=len(todo), desc="batch", enabled=progress)
    bar = bar if hasattr(bar, "update") else None
    finished = 0
    failed: list[dict] = []
    failed_path = out / "failed.jsonl"

    def record(row):
        nonlocal finished
        _append(results_path, row)
        done[row["run_key"]] = row
        finished += 1
        if bar is not None:
            bar.update(1)

    def fail(run, exc: BaseException):
        row = {k: run[k] for k in ("run_key", "scene_label", "planner", "seed", "grid")}
        row["error"] = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
        _append(failed_path, row)
        failed.append(row)
        if bar is not None:
            bar.update(1)

    def collect(fut, run):
        try:
            row = fut.result()
        except Exception as exc:  # noqa: BLE001 - one run's failure must not stop the rest
            fail(run, exc)
        else:
            record(row)

    if todo and scheduler:
        from distributed import Client, as_completed

        try:
            client = Client(scheduler, timeout=f"{connect_timeout_s}s")
        except (OSError, TimeoutError, ValueError) as exc:  # unreachable or malformed
            raise UserInputError(f"--scheduler {scheduler!r}: cannot connect ({exc})") from None
        try:
            futures = {client.submit(execute_run, r, gen_dir, key=f"run-{i}-{os.getpid()}",
                                     pure=False): r for i, r in enumerate(todo)}
            for fut in as_completed(list(futures)):
                collect(fut, futures[fut])
        finally:
            client.close()
    elif todo and workers <= 1 and not _needs_recycling(todo):
        for r in todo:
            try:
                row = execute_run(r, gen_dir)
            except Exception as exc:  # noqa: BLE001 - one run's failure must not stop the rest
                fail(r, exc)
            else:
                record(row)
    elif todo:
        for run, fut in run_locally(todo, workers, _needs_recycling(todo), execute_run,
                                    gen_dir):
            collect(fut, run)
    if bar is not None:
        bar.close()
    keys = {r["run_key"] for r in runs}
    rows = summarise([row for k, row in done.items() if k in keys],
                     by=("scene_label", "planner", "grid"))
    write_summary(rows, out)
    return {"runs": len(runs), "skipped": len(runs) - len(todo), "ran": finished,
            "other_lines": sum(1 for k in done if k not in keys), "failed": len(failed),
            "failures": str(failed_path) if failed else None,
            "first_failure": failed[0]["error"] if failed else None,
            "results": str(results_path), "summary": rows}
