"""Cost of a building mesh in a run: reading it, its obstacle map, loading it in PyBullet.

A 10,000-face building (a 4 x 3 grid of rooms with doorways, walls extruded and subdivided)
is written as OBJ and timed: the first scene load (read, cross-sections, validation), a
second load of the same file in the process (the mesh cache), and load_into_bullet.
Run: PYTHONPATH=. python benchmarks/bench_mesh_scene.py [--repeat N]

With ``--collision [--monastery]`` it compares the concave triangle mesh with PyBullet's
V-HACD decomposition (default settings, one convex body per hull): decomposition time, the
free floor in the body band the hulls fill (their cuts every 5 cm against the mesh's own),
whether a hull comes within 0.2 m of a doorway, the start or the goal, and the robot
driving in T (stepSimulation ms, PhysicsMonitor's deepest penetration). Measured on this
machine (two runs each, 2 shared cores):

- generated building, 1.6 m doorways, 456 faces: V-HACD 32-71 s, 27 hulls filling 2.6-3.2 %
  of the free floor, no doorway touched; concave 1.4-3.1 ms/step, V-HACD 1.5-2.0 ms/step,
  both drive 11 m, deepest penetration 0.3 / 0.2 mm.
- samurai_monastry.obj, 124,789 faces: V-HACD 43-53 s, 89 hulls filling 85 % of the
  courtyard, start and goal inside; concave 2.0-2.3 ms/step and 13.4 m driven, V-HACD
  1.6-1.7 ms/step and 0.27 m driven (trapped in a hull, pushed to z = -0.65 m).

So scenes keep the concave mesh (no ``collision: vhacd`` option): no faster within the
spread, and a real mesh's decomposition closes the free space the planner plans in.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pybullet as p
import shapely
import trimesh

from amoeba_bullet.scene import load_into_bullet, load_scene_file, mesh_io, slicing


def building(faces_wanted: int = 10_000, door_m: float = 1.0) -> trimesh.Trimesh:
    """Walls of a 16 x 9 m building, 4 x 3 rooms joined by ``door_m`` doorways, 1.5 m
    high."""
    h = door_m / 2
    outer = shapely.box(0, 0, 16, 9)
    rooms = [shapely.box(4 * i + 0.1, 3 * j + 0.1, 4 * i + 3.9, 3 * j + 2.9)
             for i in range(4) for j in range(3)]
    doors = [shapely.box(4 * i + 3.8, 3 * j + 1.5 - h, 4 * i + 4.2, 3 * j + 1.5 + h)
             for i in range(3) for j in range(3)]
    doors += [shapely.box(4 * i + 2 - h, 3 * j + 2.8, 4 * i + 2 + h, 3 * j + 3.2)
              for i in range(4) for j in range(2)]
    walls = outer.difference(shapely.union_all(rooms + doors))
    mesh = trimesh.util.concatenate([trimesh.creation.extrude_polygon(part, 1.5)
                                     for part in shapely.get_parts(walls)])
    while len(mesh.faces) < faces_wanted:
        mesh = mesh.subdivide()
    return mesh


# ------------------------------------------------------------------ concave vs V-HACD
#: Heights (m) at which the hulls of a decomposition are cut to measure the free floor
#: they fill: the robot's body band, every 5 cm.
BAND_CUTS = np.arange(0.05, 0.45, 0.05)


@contextlib.contextmanager
def _quiet_stdout():
    """Silence the C library's stdout (V-HACD prints its progress there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
    try:
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def vhacd_hulls(mesh: trimesh.Trimesh, tmp: Path) -> tuple[list[np.ndarray], float]:
    """PyBullet's V-HACD (default settings) of ``mesh``: the vertices of each convex hull,
    and the seconds it took."""
    src, out = tmp / "vhacd_in.obj", tmp / "vhacd_out.obj"
    mesh.export(src)
    cid = p.connect(p.DIRECT)
    t = time.perf_counter()
    with _quiet_stdout():
        p.vhacd(str(src), str(out), str(tmp / "vhacd.log"), physicsClientId=cid)
    took = time.perf_counter() - t
    p.disconnect(cid)
    hulls, verts = [], []
    for line in out.read_text().splitlines() + ["o end"]:
        if line.startswith("o ") and verts:
            hulls.append(np.array(verts))
            verts = []
        elif line.startswith("v "):
            verts.append([float(v) for v in line.split()[1:4]])
    return hulls, took


def hull_band_region(hulls: list[np.ndarray]):
    """Union of the hulls' cross-sections at :data:`BAND_CUTS` (each hull is convex)."""
    cuts = []
    for verts in hulls:
        hull = trimesh.convex.convex_hull(verts)
        for z in BAND_CUTS:
            if hull.bounds[0, 2] < z < hull.bounds[1, 2]:
                sec = hull.section(plane_origin=(0, 0, z), plane_normal=(0, 0, 1))
                if sec is not None:
                    cuts.append(shapely.MultiPoint(sec.vertices[:, :2]).convex_hull)
    return shapely.union_all(cuts)


def drive(scene, hulls, targets, seconds: float) -> dict:
    """The robot in T drives from the scene's start through ``targets`` (m) with the
    closed-loop follower; the scene's obstacles are its concave triangle meshes
    (``hulls`` None) or one convex body per hull. stepSimulation ms, PhysicsMonitor's
    penetration and the distance covered."""
    from amoeba_bullet.physics_sanity import PhysicsMonitor
    from amoeba_bullet.robot import Robot
    from amoeba_bullet.scene.bullet import _add_floor_box, _add_mesh
    from amoeba_bullet.world import World

    world = World(floor=False)
    cid = world.client
    if hulls is None:
        handle = load_into_bullet(cid, scene)
        floor_ids, obstacles = handle.floor_ids, handle.body_ids
    else:
        floor_ids = [_add_floor_box(cid, scene.size)]
        shapes = [trimesh.convex.convex_hull(h) for h in hulls]
        obstacles = [_add_mesh(cid, np.asarray(s.vertices), np.asarray(s.faces),
                               (0.6, 0.6, 0.6), False, 1.0) for s in shapes]
    world.floor_id, world.floor_ids = floor_ids[0], frozenset(floor_ids)
    robot = Robot(world, scene.start.xy, 0.0, "T")
    monitor = PhysicsMonitor(cid, robot.body, obstacles, floor_ids)
    robot.on_control.append(monitor)
    spent, steps = [0.0], [0]
    real_step = world.step

    def timed(n=1):
        t = time.perf_counter()
        real_step(n)
        spent[0] += time.perf_counter() - t
        steps[0] += n

    world.step = timed
    x0 = np.array(robot.pose()[:2])
    travelled = 0.0
    for target in targets:
        robot.drive_to(target, timeout_s=seconds / len(targets))
        x1 = np.array(robot.pose()[:2])
        travelled += float(np.hypot(*(x1 - x0)))
        x0 = x1
    out = {"ms_per_step": 1000 * spent[0] / max(steps[0], 1), "bodies": len(obstacles),
           "travelled_m": travelled, "z_m": float(p.getBasePositionAndOrientation(
               robot.body, physicsClientId=cid)[0][2]), **monitor.as_dict()}
    world.close()
    return out


def compare_collision(name: str, scene, mesh: trimesh.Trimesh, targets, doorways,
                      seconds: float, tmp: Path) -> None:
    """Print concave against V-HACD for one building: decomposition time, free floor the
    hulls fill, doorways they close, and the robot driving ``targets``."""
    hulls, took = vhacd_hulls(mesh, tmp)
    walls = slicing.band_region(mesh.vertices, np.asarray(mesh.faces), 0.03, 0.45)
    filled = hull_band_region(hulls).difference(walls)
    floor = shapely.box(0, 0, *scene.size)
    free = floor.area - walls.intersection(floor).area
    filled = filled.intersection(floor)
    points = [*doorways, scene.start.xy, scene.goal.xy]
    closed = sum(filled.intersects(shapely.Point(d).buffer(0.2)) for d in points)
    print(f"{name}: {len(mesh.faces)} faces; V-HACD {took:.1f} s, {len(hulls)} hulls; "
          f"they fill {filled.area:.2f} m^2 = {100 * filled.area / free:.1f} % of the free "
          f"floor in the band; {closed} of {len(points)} doorways/start/goal within 0.2 m "
          "of a hull")
    for label, h in (("concave", None), ("vhacd", hulls)):
        r = drive(scene, h, targets, seconds)
        pen = r["max_penetration_m"]
        print(f"  {label:8s} {r['ms_per_step']:.3f} ms/step, {r['bodies']} bodies, "
              f"drove {r['travelled_m']:.2f} m, ends at z {r['z_m']:.2f} m, max penetration "
              f"{'-' if pen is None else f'{1000 * pen:.1f} mm'}, "
              f"contacts {r['contacts_with_scene']}")


def collision_main(monastery: bool) -> None:
    """Concave against V-HACD on the generated building with 1.6 m doorways (and on the
    monastery): the robot drives from room to room, through three doorways, then into the
    outer wall."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        mesh = building(0, door_m=1.6)  # T (1.08 m wide) drives through the doorways
        mesh.export(tmp / "b.obj")
        (tmp / "s.yaml").write_text(
            "name: b\nsize: [16, 9]\nstart: {xy: [2.0, 1.5]}\ngoal: {xy: [6.0, 7.5]}\n"
            "meshes:\n  - {file: b.obj}\n")
        scene = load_scene_file(tmp / "s.yaml")
        doorways = [(4 * i + 4, 3 * j + 1.5) for i in range(3) for j in range(3)]
        doorways += [(4 * i + 2, 3 * j + 3) for i in range(4) for j in range(2)]
        compare_collision("generated building", scene, mesh,
                          [(6.0, 1.5), (6.0, 4.5), (6.0, 7.5), (6.0, 9.5)], doorways, 40.0, tmp)
        if monastery:
            import pybullet_data

            from amoeba_bullet.scene.from_mesh import scene_from_mesh

            made = scene_from_mesh(Path(pybullet_data.getDataPath()) / "samurai_monastry.obj",
                                   up="y", check_reachable=False)
            item = made.scene.meshes[0]
            world = trimesh.Trimesh(item.world_vertices(), np.asarray(item.load_mesh().faces),
                                    process=False)
            compare_collision("samurai_monastry.obj", made.scene, world,
                              [made.scene.goal.xy], [], 30.0, tmp)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--collision", action="store_true",
                    help="compare concave triangle meshes with V-HACD hulls instead")
    ap.add_argument("--monastery", action="store_true",
                    help="with --collision, also pybullet_data's samurai_monastry.obj")
    args = ap.parse_args()
    if args.collision:
        collision_main(args.monastery)
        return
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
