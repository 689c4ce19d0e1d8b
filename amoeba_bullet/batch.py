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

Every line of ``results.jsonl`` has the fields of ``result.json`` plus ``run_key`` and the
sweep keys (``scene``, ``planner``, ``seed``, ``engine`` and the grid values under
``grid``). Only the parent process writes the file, one whole line per finished run, so a
killed batch loses at most the runs in flight; running the same command again skips every
``run_key`` already in the file.
"""

from __future__ import annotations

import itertools
import json
import os
from pathlib import Path

import yaml

from amoeba_bullet.errors import UserInputError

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
    for key in spec:
        if key not in SPEC_KEYS:
            raise UserInputError(f"sweep file: unknown key {key!r}; valid keys are "
                                 f"{', '.join(SPEC_KEYS)}")
    return check_spec(spec, base_dir=path.parent)


def check_spec(spec: dict, base_dir: Path = Path(".")) -> dict:
    import planner as planner_pkg
    from amoeba_bullet.scene import resolve_scene

    out = dict(spec)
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
        else:
            resolved.append(str(resolve_scene(str(s))))
    out["scenes"] = resolved
    for g in gen:
        if not isinstance(g, int):
            raise UserInputError(f"sweep file: generator_seeds entry {g!r} is not an integer")
    planners = spec.get("planners")
    if not planners or not isinstance(planners, list):
        raise UserInputError("sweep file: 'planners' must be a non-empty list")
    for name in planners:
        if name not in planner_pkg.PLANNER_NAMES:
            raise UserInputError(f"sweep file: unknown planner {name!r}; valid planners are "
                                 f"{', '.join(planner_pkg.PLANNER_NAMES)}")
    seeds = spec.get("seeds", 1)
    if isinstance(seeds, int) and seeds >= 1:
        out["seeds"] = list(range(seeds))
    elif isinstance(seeds, list) and seeds and all(isinstance(s, int) for s in seeds):
        out["seeds"] = seeds
    else:
        raise UserInputError(f"sweep file: 'seeds' {seeds!r} must be a count >= 1 or a list "
                             "of integers")
    engine = spec.get("engine", "planar")
    if engine not in ("bullet", "planar"):
        raise UserInputError(f"sweep file: engine {engine!r}; expected bullet or planar")
    out["engine"] = engine
    params = spec.get("params") or {}
    if not isinstance(params, dict):
        raise UserInputError("sweep file: 'params' must map parameter names to lists")
    grid = {}
    for key, values in params.items():
        values = values if isinstance(values, list) else [values]
        grid[str(key)] = values
    from planner.params import PlannerParams

    for combo in _grid(grid):
        try:
            PlannerParams.from_mapping(combo).validate()
        except ValueError as exc:
            raise UserInputError(f"sweep file: params {combo}: {exc}") from None
    out["params"] = grid
    return out


def _grid(grid: dict) -> list[dict]:
    keys = sorted(grid)
    return [dict(zip(keys, vals, strict=True))
            for vals in itertools.product(*(grid[k] for k in keys))] or [{}]


def expand(spec: dict) -> list[dict]:
    """Every run of the sweep, in a stable order, each with a unique ``run_key``."""
    scene_refs = [("file", s) for s in spec["scenes"]] + [
        ("generated", g) for g in spec.get("generator_seeds") or []]
    runs = []
    for (kind, ref), planner, seed, combo in itertools.product(
            scene_refs, spec["planners"], spec["seeds"], _grid(spec["params"])):
        run = {"scene_ref": [kind, ref], "planner": planner, "seed": seed,
               "engine": spec["engine"], "grid": combo,
               "configuration": spec.get("configuration"),
               "max_time_s": float(spec.get("max_time_s", 600.0)),
               "max_decisions": int(spec.get("max_decisions", 600))}
        key = {k: run[k] for k in ("scene_ref", "planner", "seed", "engine", "grid",
                                   "configuration")}
        if kind == "file":
            key["scene_ref"] = [kind, Path(ref).name]
        run["run_key"] = json.dumps(key, sort_keys=True)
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
                  worker_pid=os.getpid())
    return result


# -- parent side ----------------------------------------------------------------------------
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


def run_batch(spec: dict, out_dir: str | os.PathLike, workers: int = 2,
              scheduler: str | None = None, progress: bool = True,
              connect_timeout_s: float = 20.0) -> dict:
    """Run every sweep entry not yet in ``out_dir/results.jsonl``; writes the summary table
    at the end. Returns counts and the summary rows."""
    from amoeba_bullet.progress import progress_bar
    from amoeba_bullet.run_output import prepare_out_dir
    from amoeba_bullet.summary import summarise, write_summary

    out = prepare_out_dir(out_dir)
    results_path = out / "results.jsonl"
    _repair_tail(results_path)
    runs = expand(spec)
    done = read_done(results_path)
    todo = [r for r in runs if r["run_key"] not in done]
    gen_dir = str(out / "generated")
    bar = progress_bar(None, total=len(todo), desc="batch", enabled=progress)
    bar = bar if hasattr(bar, "update") else None
    finished = 0

    def record(row):
        nonlocal finished
        _append(results_path, row)
        done[row["run_key"]] = row
        finished += 1
        if bar is not None:
            bar.update(1)

    if todo and scheduler:
        from distributed import Client, as_completed

        try:
            client = Client(scheduler, timeout=f"{connect_timeout_s}s")
        except (OSError, TimeoutError) as exc:
            raise UserInputError(f"--scheduler {scheduler!r}: cannot connect ({exc})") from None
        try:
            futures = [client.submit(execute_run, r, gen_dir, key=f"run-{i}-{os.getpid()}",
                                     pure=False) for i, r in enumerate(todo)]
            for fut in as_completed(futures):
                record(fut.result())
        finally:
            client.close()
    elif todo and workers <= 1:
        for r in todo:
            record(execute_run(r, gen_dir))
    elif todo:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = mp.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [pool.submit(execute_run, r, gen_dir) for r in todo]
            for fut in as_completed(futures):
                record(fut.result())
    if bar is not None:
        bar.close()
    keys = {r["run_key"] for r in runs}
    rows = summarise([row for k, row in done.items() if k in keys])
    write_summary(rows, out)
    return {"runs": len(runs), "skipped": len(runs) - len(todo), "ran": finished,
            "results": str(results_path), "summary": rows}
