"""Collapsed-building generator: determinism, variety, gaps sized to the footprints."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from amoeba_bullet.errors import UserInputError
from amoeba_bullet.scene import load_into_bullet, load_scene_file, preset_names, resolve_scene
from amoeba_bullet.scene.generator import BuildingParams, generate_building, write_building

SMALL = {"extent": (12.0, 9.0), "rooms": (2, 2)}


def test_same_seed_gives_identical_files(tmp_path):
    files = []
    for run in ("a", "b"):
        scene, meta = generate_building(4, **SMALL)
        files.append(write_building(scene, meta, tmp_path / run))
    for kind in ("scene", "mesh", "metadata", "grid", "png"):
        assert files[0][kind].read_bytes() == files[1][kind].read_bytes(), kind
    again = load_scene_file(files[0]["scene"])
    grid, _, _ = again.occupancy_grid(0.05)
    assert np.array_equal(grid, np.load(files[0]["grid"]))


def test_five_seeds_five_buildings_each_with_a_d_only_gap():
    signatures = set()
    for seed in range(5):
        scene, meta = generate_building(seed)
        d_only = [g for g in meta.gaps if g["fits"] == ["d"]]
        assert d_only, seed
        lo, hi = BuildingParams().d_gap_range()
        for gap in d_only:
            assert lo <= gap["width_m"] <= hi and 0.55 <= gap["width_m"] <= 0.9
            assert gap["fits_on_grid"] == ["d"]  # T's width blocked at the gap, d's not
        for gap in meta.gaps:
            if gap["kind"] == "narrow":
                assert gap["width_m"] < 0.3 and gap["fits_on_grid"] == []
            if gap["kind"] == "doorway":
                assert gap["width_m"] >= 1.4 and "T" in gap["fits_on_grid"]
        # the lattice oracle, with the robot's turning and sweep room, joins start and goal
        assert "any" in meta.reachable_by and meta.oracle_length_m > 0
        assert not scene.point_blocked(scene.start.xy) and not scene.point_blocked(scene.goal.xy)
        signatures.add(meta.grid.tobytes())
    assert len(signatures) == 5


def test_thresholds_follow_the_footprints():
    default = BuildingParams()
    assert default.d_gap_range() == pytest.approx((0.55, 0.90))
    assert default.doorway_range()[0] >= 1.4
    assert default.narrow_range()[1] < 0.3
    wide = BuildingParams(footprint_T_m=(0.8, 1.4), footprint_d_m=(2.6, 0.5))
    lo, hi = wide.d_gap_range()
    assert lo == pytest.approx(0.5 + 0.2 + 0.03) and hi == pytest.approx(1.4 - 0.18)
    assert wide.fits(0.8) == ["d"] and wide.fits(2.0) == ["T", "d"]
    with pytest.raises(UserInputError, match="footprints"):
        BuildingParams(footprint_T_m=(0.7, 0.5))


def test_bad_parameters():
    with pytest.raises(UserInputError, match="rooms"):
        generate_building(1, rooms=(1, 1))
    with pytest.raises(UserInputError, match="unknown parameter 'roms'"):
        generate_building(1, roms=(2, 2))
    with pytest.raises(UserInputError, match="seed"):
        generate_building(-1)


def test_generator_key_in_a_scene_file(tmp_path):
    path = tmp_path / "gen.yaml"
    path.write_text(
        "name: g\nsize: [12.0, 9.0]\n"
        "generator: {kind: collapsed_building, seed: 2, rooms: [2, 2]}\n"
    )
    scene = load_scene_file(path)
    direct, meta = generate_building(2, **SMALL)
    assert scene.start == direct.start and scene.goal == direct.goal
    assert len(scene.solids()) == len(direct.solids())
    path.write_text("name: g\nsize: [12.0, 9.0]\ngenerator: {seed: 2, rooms: [2, 2], colour: 1}\n")
    with pytest.raises(UserInputError, match="colour"):
        load_scene_file(path)


def test_presets_load_and_go_into_bullet():
    assert {"narrow-passage", "building-s7", "building-small"} <= set(preset_names())
    cid = p.connect(p.DIRECT)
    try:
        for name in preset_names():
            scene = load_scene_file(resolve_scene(name))
            handle = load_into_bullet(cid, scene, collision="convex")
            assert len(handle.body_ids) == len(scene.solids())
            handle.remove()
            handle = load_into_bullet(cid, scene)  # concave meshes by default
            assert handle.collision == "concave" and handle.body_ids
            handle.remove()
    finally:
        p.disconnect(cid)


def test_start_and_goal_across_a_d_gap():
    for seed in (5, 9):
        scene, meta = generate_building(seed, extent=(12.0, 8.0), rooms=(2, 2), d_only_rooms=0,
                                        n_d_gaps=1, start_goal="across_d_gap")
        gap = next(g for g in meta.gaps if g["kind"] == "d_gap")
        axis = 0 if gap["wall_axis"] == "y" else 1  # the gap's normal
        s, g_, c = scene.start.xy, scene.goal.xy, gap["center"]
        assert s[1 - axis] == pytest.approx(c[1 - axis], abs=1e-3)
        assert g_[1 - axis] == pytest.approx(c[1 - axis], abs=1e-3)
        assert s[axis] < c[axis] < g_[axis]


def test_start_goal_option_is_checked():
    with pytest.raises(UserInputError, match="start_goal"):
        generate_building(1, start_goal="diagonal")


def test_the_openings_asked_for_are_placed_when_the_walls_allow():
    for seed in range(12):  # with the defaults (3 x 2 rooms) every opening gets a wall
        _, meta = generate_building(seed, oracle_check=False)  # the layout only
        kinds = [g["kind"] for g in meta.gaps]
        assert meta.openings == {"d_gap": [2, 2], "narrow": [1, 1]}, seed
        assert kinds.count("d_gap") == 2 and kinds.count("narrow") == 1, seed
        assert meta.shortfall() is None
        assert "d" in meta.reachable_by  # on the grid (the flood fill of d's width)


def test_too_few_walls_for_the_openings_is_reported(tmp_path):
    # 2 x 2 rooms have four interior walls; three hold the doorways of a spanning tree
    _, meta = generate_building(1, **SMALL, d_only_rooms=0, n_d_gaps=2, n_narrow_gaps=1,
                                oracle_check=False)  # the layout only
    kinds = [g["kind"] for g in meta.gaps]
    placed = {k: meta.openings[k][0] for k in meta.openings}
    assert placed == {"d_gap": kinds.count("d_gap"), "narrow": kinds.count("narrow")}
    assert sum(placed.values()) == 1
    line = meta.shortfall()
    assert line is not None and "\n" not in line and "--rooms" in line
    written = write_building(*generate_building(1, **SMALL, d_only_rooms=0, n_d_gaps=2,
                                                oracle_check=False),
                             tmp_path, png=False)
    import json

    assert json.loads(written["metadata"].read_text())["openings"]["d_gap"][1] == 2


def test_fewer_d_gaps_than_d_only_rooms_is_refused():
    with pytest.raises(UserInputError, match="n_d_gaps: 0 is fewer than d_only_rooms 1"):
        generate_building(1, n_d_gaps=0, d_only_rooms=1)


def test_start_and_goal_are_never_drawn_next_to_each_other():
    # seed 8005: after the goal moved to any room it was drawn 0.2 m from the start (a run
    # "reached" it in 0 decisions); the keep-clear squares round them may not overlap
    from amoeba_bullet.scene.generator import KEEP_CLEAR_M

    scene, meta = generate_building(8005)
    gap = np.abs(np.subtract(scene.goal.xy, scene.start.xy))
    assert gap.max() >= 2 * KEEP_CLEAR_M, (scene.start.xy, scene.goal.xy)
    assert meta.reachable_by
