"""Writing a run's files: result.json, trajectory.csv, path.png, distance.png, scans.npz,
and a mapping planner's map (map.npz, map.pgm, map.yaml)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from amoeba_bullet import locks
from amoeba_bullet.errors import UserInputError


def prepare_out_dir(out: str | os.PathLike, label: str = "--out", lock: bool = True) -> Path:
    """Create ``out`` (and parents) or raise a one-line error, starting with ``label``, if
    it cannot be written.

    With ``lock`` (the default) the folder is this process's until it exits or prepares
    another folder: a second process preparing it is refused with
    :class:`~amoeba_bullet.locks.FolderBusyError` naming the holder, so two runs never
    write one folder at once (see :mod:`amoeba_bullet.locks`)."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise UserInputError(f"{label} {str(path)!r}: is an existing file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        # Name the culprit when a parent is a file ("--out notes.txt/run1").
        blocker = next((p for p in path.parents if p.exists()), None)
        if blocker is not None and not blocker.is_dir():
            raise UserInputError(f"{label} {str(path)!r}: cannot create the folder "
                                 f"({str(blocker)!r} is a file, not a folder)") from None
        raise UserInputError(
            f"{label} {str(path)!r}: cannot create the folder ({exc.strerror})") from None
    if not path.is_dir() or not os.access(path, os.W_OK):
        raise UserInputError(f"{label} {str(path)!r}: is not a writable folder")
    if lock:
        _hold_prepared(path, label)
    return path


_PREPARED: list[Path] = []  # the folder prepare_out_dir holds for this process


def _hold_prepared(path: Path, label: str) -> None:
    """Hold ``path`` for the process, giving back the folder prepared before it: a command
    prepares one output folder, so a process running many commands (tests, notebooks)
    holds one lock, not one per command."""
    key = path.resolve()
    if _PREPARED and _PREPARED[0] == key and locks.is_taken(key):
        return
    locks.take(path, label)  # first: a refused folder leaves the previous one held
    if _PREPARED:
        locks.give_back(_PREPARED.pop())
    _PREPARED.append(key)


def prepare_out_file(out: str | os.PathLike, suffixes: tuple[str, ...],
                     label: str = "--out") -> Path:
    """Check that the file ``out`` can be written before the work that produces it: the
    name ends in one of ``suffixes``, it is not a folder, its folder exists or is created
    (:func:`prepare_out_dir`) and a file can be opened there. Raises
    :class:`UserInputError` starting with ``label`` and the path; leaves no file behind."""
    path = Path(out)
    if path.suffix.lower() not in suffixes:
        raise UserInputError(
            f"{label} {str(path)!r}: expected a file name ending in {' or '.join(suffixes)}"
        )
    if path.is_dir():
        raise UserInputError(f"{label} {str(path)!r}: is an existing folder, not a file")
    try:
        prepare_out_dir(path.parent, label, lock=False)
    except UserInputError as exc:
        raise UserInputError(f"{label} {str(path)!r}: its folder cannot be used ({exc})") from None
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as exc:
        raise UserInputError(
            f"{label} {str(path)!r}: cannot write the file ({exc.strerror})"
        ) from None
    if not existed:
        path.unlink()
    return path


def atomic_write_text(path: Path, text: str) -> None:
    """Write via a temporary file and rename, so a reader never sees half a file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


#: Files a run may write besides result.json and trajectory.csv (run.gif: ``run --gif``).
OPTIONAL_RUN_FILES = ("scans.npz", "path.png", "distance.png", "run.gif", "map.npz", "map.pgm",
                      "map.yaml")


def write_run(sim, out: str | os.PathLike, figures: bool = True) -> dict:
    """Write every file of a finished :class:`~amoeba_bullet.simulation.Simulation` into
    ``out``; returns the result dict (with ``files``). When ``out`` holds an earlier run
    (its result.json), that run's optional files (scans, figures, animation) are removed
    first, so the folder never mixes two runs (``export-cloud`` would take the old scans).
    The folder is locked while it is written (and stays so when the caller prepared it
    with :func:`prepare_out_dir`): a folder another process holds is refused."""
    out = prepare_out_dir(out, lock=False)
    with locks.held(out):
        return _write_run(sim, out, figures)


def _write_run(sim, out: Path, figures: bool) -> dict:
    from amoeba_bullet.figures import distance_figure, path_figure
    from amoeba_bullet.simulation import write_trajectory_csv

    if (out / "result.json").is_file():  # the folder holds an earlier run
        for name in OPTIONAL_RUN_FILES:
            (out / name).unlink(missing_ok=True)
    result = sim.result()
    files = {"result": "result.json", "trajectory": "trajectory.csv"}
    write_trajectory_csv(sim.trajectory, out / "trajectory.csv")
    if sim.points:
        np.savez_compressed(
            out / "scans.npz",
            points=np.concatenate(sim.points),
            scan_index=np.concatenate([np.full(len(p), i, np.int32)
                                       for i, p in enumerate(sim.points)]),
            time_s=np.array(sim.point_times),
            origins=np.array(sim.sensor_origins),
        )
        files["scans"] = "scans.npz"
    occupancy = None
    if callable(getattr(sim.planner, "occupancy", None)):  # a planner with a map
        from amoeba_bullet.ros_map import write_map

        occupancy = sim.planner.occupancy()
        files.update(write_map(out, *occupancy))
    if figures:
        memory = getattr(sim.planner, "memory", None)
        targets = [row["P_mi"] for row in memory.as_rows()] if memory is not None else None
        path_figure(sim.scene, result, sim.trajectory, out / "path.png",
                    memory_targets=targets or None, occupancy=occupancy)
        dists = [r.distance_to_goal_m for r in sim.decisions]
        distance_figure(dists, out / "distance.png",
                        title=f"{result['planner']}: distance to the goal")
        files.update(path="path.png", distance="distance.png")
    result["files"] = files
    atomic_write_text(out / "result.json", json.dumps(result, indent=2, sort_keys=True) + "\n")
    return result
