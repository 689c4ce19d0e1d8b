"""Scanner and scene-collision figures (prints a table; not a test).

1. Scan time of LaserScanner.scan against raw rayTestBatch on the same rays, for a 360-beam
   planar scan and a 16 x 360 3-D scan in the building-s7 preset: medians of interleaved
   repeats, the overhead as their ratio and as the median difference of each pair (what the
   wrapper adds: the sensor pose and the ray ends, then, in amoeba_bullet._raycast's C,
   reading the result tuples, the ranges, the points in both frames and the planar points;
   two more planar rows make those steps in numpy, as where that module is not built). The
   raw call's result is dropped unread. Then the same 360 rays in an empty world:
   pybullet's own cost per call, part of every raw figure. Then the simulation's scanner
   on the robot in "d", which looks through the robot by its collision filter group in one
   cast, and the same scanner re-casting past the robot.
2. Physics step time of a robot-like body (a 0.9 x 0.6 m chassis on 6 wheels) driving over
   a rubble field whose concrete chunks are convex pieces vs concave triangle meshes.

Run: .venv/bin/python benchmarks/bench_scanner.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pybullet as p

from amoeba_bullet.bench import compare_scan
from amoeba_bullet.scanner import LaserScanner, ScannerParams
from amoeba_bullet.scene import (
    Box,
    MeshItem,
    Scene,
    load_into_bullet,
    load_scene_file,
    resolve_scene,
)
from amoeba_bullet.scene.generator import concrete_chunk


def compare_row(label, cid, scanner, repeats, pose=None) -> None:
    """Print one row: ``scanner.scan(pose)`` against rayTestBatch on the same rays with the
    same thread count and ray mask, interleaved (:func:`amoeba_bullet.bench.compare_scan`)."""
    r = compare_scan(cid, scanner, repeats, pose)
    print(
        f"{label:>26} {r['threads']:>7} {r['raw_ms']:8.3f} {r['scan_ms']:9.3f} "
        f"{100 * (r['ratio'] - 1):7.1f}% {r['added_us']:8.1f}"
    )


def bench_scans(repeats: int) -> None:
    cid = p.connect(p.DIRECT)
    scene = load_scene_file(resolve_scene("building-s7"))
    load_into_bullet(cid, scene)
    pose = (*scene.start.xy, 0.0)
    print(f"scan time, building-s7 ({len(scene.solids())} bodies), median of {repeats}")
    print(
        f"{'scan':>26} {'threads':>7} {'raw ms':>8} {'scan() ms':>9} {'overhead':>8} "
        f"{'added us':>8}"
    )
    for label, layers in (("360 planar", 1), ("16 x 360 3-D", 16)):
        for threads in (0, 1):
            scanner = LaserScanner(cid, ScannerParams(beams=360, layers=layers, threads=threads))
            compare_row(label, cid, scanner, repeats, pose)
    # the same scan with the per-scan work in numpy, as where amoeba_bullet._raycast is not
    # built (no C compiler)
    for threads in (0, 1):
        scanner = LaserScanner(cid, ScannerParams(beams=360, threads=threads))
        scanner._compiled = False
        compare_row("360 planar, numpy steps", cid, scanner, repeats, pose)
    p.disconnect(cid)
    # pybullet's own cost per call (parsing the rays, building the result tuples), with no
    # body to hit: part of every raw figure above
    empty = p.connect(p.DIRECT)
    scanner = LaserScanner(empty, ScannerParams(beams=360))
    frame = scanner.sensor_frame(pose)
    dirs = scanner.params.directions() @ frame[:3]
    start, end = frame[3] + dirs * 0.05, frame[3] + dirs * 10.0
    for threads in (0, 1):
        t = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            p.rayTestBatch(start, end, numThreads=threads, physicsClientId=empty)
            t.append(time.perf_counter() - t0)
        print(f"{'360 rays, empty world':>26} {threads:>7} {1e3 * statistics.median(t):8.3f}")
    p.disconnect(empty)
    # the simulation's scanner on the robot (8 x 360, 20 degrees down to level) in "d": the
    # robot looked through by its collision group in one cast, or by casting again
    from amoeba_bullet.simulation import Simulation

    sim = Simulation(scene, "shape-shifting", seed=0, engine="bullet")
    sim.robot.reconfigure("d")
    mounted = (sim.robot.body, sim.robot.laser_link)
    cid = sim.world.client
    compare_row("8 x 360 on the robot", cid, sim.scanner, max(10, repeats // 10))
    recast = LaserScanner(cid, sim.scanner.params, mount=mounted, filter_excluded=False)
    compare_row("  the same, re-cast only", cid, recast, max(10, repeats // 10))
    sim.close()


def rubble_scene(seed: int = 1) -> Scene:
    rng = np.random.default_rng(seed)
    chunks, boxes = [], []
    for _ in range(120):
        xy = rng.uniform([1.5, -1.2], [9.0, 1.2])
        chunks.append(concrete_chunk(rng, xy, rng.uniform(0.08, 0.2)))
    import trimesh

    offs = np.cumsum([0] + [len(v) for v, _ in chunks[:-1]])
    mesh = trimesh.Trimesh(
        np.concatenate([v for v, _ in chunks]),
        np.concatenate([f + o for (_, f), o in zip(chunks, offs, strict=True)]),
        process=False,
    )
    for _ in range(20):
        xy = rng.uniform([1.5, -1.2], [9.0, 1.2])
        boxes.append(
            Box(
                (float(xy[0]), float(xy[1]), 0.05),
                (0.41, 0.2, 0.1),
                yaw_deg=float(rng.uniform(-180, 180)),
            )
        )
    scene = Scene("rubble", (12.0, 4.0), boxes=boxes)
    scene.meshes.append(MeshItem(None, mesh=mesh))
    return scene


def wheeled_body(cid: int) -> tuple[int, list[int]]:
    chassis = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.45, 0.3, 0.08], physicsClientId=cid)
    wheel = p.createCollisionShape(p.GEOM_SPHERE, radius=0.14, physicsClientId=cid)
    xs = (-0.35, 0.0, 0.35)
    pos = [[x, y, -0.08] for x in xs for y in (-0.36, 0.36)]
    n = len(pos)
    body = p.createMultiBody(
        20.0,
        chassis,
        basePosition=[0.8, -2.0 + 2.0, 0.3],
        linkMasses=[1.0] * n,
        linkCollisionShapeIndices=[wheel] * n,
        linkVisualShapeIndices=[-1] * n,
        linkPositions=pos,
        linkOrientations=[[0, 0, 0, 1]] * n,
        linkInertialFramePositions=[[0, 0, 0]] * n,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
        linkParentIndices=[0] * n,
        linkJointTypes=[p.JOINT_REVOLUTE] * n,
        linkJointAxis=[[0, 1, 0]] * n,
        physicsClientId=cid,
    )
    return body, list(range(n))


def bench_collision(steps: int) -> None:
    print(f"\nrobot-like body driving over rubble, {steps} steps at 240 Hz")
    print(f"{'collision':>9} {'bodies':>6} {'load ms':>8} {'ms/step':>8} {'x forward m':>11}")
    scene = rubble_scene()
    for mode in ("convex", "concave"):
        cid = p.connect(p.DIRECT)
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        t0 = time.perf_counter()
        handle = load_into_bullet(cid, scene, collision=mode)
        load_ms = 1e3 * (time.perf_counter() - t0)
        body, wheels = wheeled_body(cid)
        p.setJointMotorControlArray(
            body,
            wheels,
            p.VELOCITY_CONTROL,
            targetVelocities=[6.0] * len(wheels),
            forces=[40.0] * len(wheels),
            physicsClientId=cid,
        )
        t0 = time.perf_counter()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=cid)
        step_ms = 1e3 * (time.perf_counter() - t0) / steps
        x = p.getBasePositionAndOrientation(body, physicsClientId=cid)[0][0]
        print(f"{mode:>9} {len(handle.body_ids):>6} {load_ms:8.1f} {step_ms:8.3f} {x:11.2f}")
        p.disconnect(cid)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=300)
    parser.add_argument("--steps", type=int, default=1200)
    args = parser.parse_args()
    bench_scans(args.repeats)
    bench_collision(args.steps)


if __name__ == "__main__":
    main()
