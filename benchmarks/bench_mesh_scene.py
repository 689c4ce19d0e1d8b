"""Cost of a building mesh in a run: reading it, its obstacle map, loading it in PyBullet.

A 10,000-face building (a 4 x 3 grid of rooms with doorways, walls extruded and subdivided)
is written as OBJ and timed: the first scene load (read, cross-sections, validation), a
second load of the same file in the process (the mesh cache), and load_into_bullet.
Run: PYTHONPATH=. python benchmarks/bench_mesh_scene.py [--repeat N]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pybullet as p
import shapely
import trimesh

from amoeba_bullet.scene import load_into_bullet, load_scene_file, mesh_io


def building(faces_wanted: int = 10_000) -> trimesh.Trimesh:
    """Walls of a 16 x 9 m building, 4 x 3 rooms joined by 1 m doorways, 1.5 m high."""
    outer = shapely.box(0, 0, 16, 9)
    rooms = [shapely.box(4 * i + 0.1, 3 * j + 0.1, 4 * i + 3.9, 3 * j + 2.9)
             for i in range(4) for j in range(3)]
    doors = [shapely.box(4 * i + 3.8, 3 * j + 1.0, 4 * i + 4.2, 3 * j + 2.0)
             for i in range(3) for j in range(3)]
    doors += [shapely.box(4 * i + 1.5, 3 * j + 2.8, 4 * i + 2.5, 3 * j + 3.2)
              for i in range(4) for j in range(2)]
    walls = outer.difference(shapely.union_all(rooms + doors))
    mesh = trimesh.util.concatenate([trimesh.creation.extrude_polygon(part, 1.5)
                                     for part in shapely.get_parts(walls)])
    while len(mesh.faces) < faces_wanted:
        mesh = mesh.subdivide()
    return mesh


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    first, second, bullet = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        mesh = building()
        for k in range(args.repeat):
            path = Path(tmp) / f"b{k}.obj"  # a new file each time: a cold read
            mesh.export(path)
            scene_file = Path(tmp) / f"s{k}.yaml"
            scene_file.write_text(
                f"name: b\nsize: [17, 10]\nstart: {{xy: [2.5, 2.0]}}\ngoal: {{xy: [14.5, 8.0]}}\n"
                f"meshes:\n  - {{file: {path.name}, position: [0.5, 0.5, 0]}}\n")
            t = time.perf_counter()
            scene = load_scene_file(scene_file)
            first.append(time.perf_counter() - t)
            t = time.perf_counter()
            load_scene_file(scene_file).obstacle_polygons()
            second.append(time.perf_counter() - t)
            cid = p.connect(p.DIRECT)
            t = time.perf_counter()
            load_into_bullet(cid, scene)
            bullet.append(time.perf_counter() - t)
            p.disconnect(cid)
        mesh_io._CACHE.clear()

    def show(name, values):
        print(f"{name:44s} median {statistics.median(values):6.3f} s  "
              f"(min {min(values):.3f}, max {max(values):.3f})")

    print(f"building mesh: {len(mesh.faces)} faces, {len(mesh.vertices)} vertices; "
          f"{args.repeat} repeats")
    show("first load: read + cross-sections + checks", first)
    show("second load of the same file (cached read)", second)
    show("load_into_bullet (concave triangle mesh)", bullet)
    print("free share of the floor:",
          round(float(1 - np.mean(scene.occupancy_grid(0.05)[0])), 3))


if __name__ == "__main__":
    main()
