"""The file cache of slow, fixed results: read instead of computed, keyed by inputs and
code, off when asked, never fatal; the planner catalogue and the oracle lengths it keeps
are the ones computed."""

from __future__ import annotations

import json
import os

import pytest

from amoeba_bullet import disk_cache
from amoeba_bullet.configurations import (
    TURNS_IN_PLACE,
    _planner_catalogue,
    _sweep_envelopes,
    default_catalogue,
)

CODE = ("amoeba_bullet.disk_cache",)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AMOEBA_BULLET_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


def counting(value):
    calls = []

    def compute():
        calls.append(1)
        return value
    return compute, calls


def test_computed_once_then_read(cache):
    compute, calls = counting({"a": [1.5, 0.1 + 0.2]})
    first = disk_cache.cached("t", {"x": 1}, CODE, compute)
    second = disk_cache.cached("t", {"x": 1}, CODE, compute)
    assert first == second == {"a": [1.5, 0.1 + 0.2]}  # floats come back exactly
    assert len(calls) == 1
    assert len(list(cache.glob("t-*.json"))) == 1


def test_other_inputs_or_code_make_other_entries(cache):
    compute, calls = counting(3)
    disk_cache.cached("t", {"x": 1}, CODE, compute)
    disk_cache.cached("t", {"x": 2}, CODE, compute)
    disk_cache.cached("t", {"x": 1}, ("amoeba_bullet.paths",), compute)
    assert len(calls) == 3 and len(list(cache.glob("t-*.json"))) == 3


def test_off_computes_every_time(monkeypatch, tmp_path):
    monkeypatch.setenv("AMOEBA_BULLET_CACHE", "off")
    assert disk_cache.cache_dir() is None
    compute, calls = counting(None)
    for _ in range(2):
        assert disk_cache.cached("t", {}, CODE, compute) is None
    assert len(calls) == 2


def test_default_folder_follows_xdg(monkeypatch, tmp_path):
    monkeypatch.delenv("AMOEBA_BULLET_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert disk_cache.cache_dir() == tmp_path / "amoeba-bullet"


def test_a_torn_entry_is_computed_again(cache):
    compute, calls = counting([1, 2])
    disk_cache.cached("t", {}, CODE, compute)
    (entry,) = cache.glob("t-*.json")
    entry.write_text('{"kind": "t", "val', encoding="utf-8")
    assert disk_cache.cached("t", {}, CODE, compute) == [1, 2]
    assert len(calls) == 2 and json.loads(entry.read_text())["value"] == [1, 2]


def test_a_folder_that_cannot_be_written_is_no_error(monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("AMOEBA_BULLET_CACHE", str(blocker / "cache"))
    compute, calls = counting(7)
    assert disk_cache.cached("t", {}, CODE, compute) == 7
    assert disk_cache.cached("t", {}, CODE, compute) == 7
    assert len(calls) == 2


def test_a_value_json_cannot_hold_raises_and_leaves_no_file(cache):
    with pytest.raises(TypeError):
        disk_cache.cached("t", {}, CODE, lambda: {1, 2})
    assert not cache.exists() or not os.listdir(cache)


def test_cached_sweeps_are_the_computed_ones(cache, monkeypatch):
    cat = default_catalogue()
    names = tuple(n for n in cat.names if n in TURNS_IN_PLACE)
    computed = _sweep_envelopes(cat, names)
    assert len(list(cache.glob("sweeps-*.json"))) == 1
    monkeypatch.setattr(cat, "transition_envelope", None)  # reading needs no sweep
    assert _sweep_envelopes(cat, names) == computed
    env = computed["T->d"]
    assert env[0] >= cat["d"].footprint.length_m and env[1] >= cat["T"].footprint.width_m
    _planner_catalogue.cache_clear()


def test_cached_oracle_length_is_the_planned_one(cache, monkeypatch):
    from amoeba_bullet.simulation import Simulation, _oracle_length

    _oracle_length.cache_clear()
    sim = Simulation("narrow-passage", engine="planar")
    planned = sim.oracle_length()
    assert planned is not None and len(list(cache.glob("oracle-length-*.json"))) == 1
    _oracle_length.cache_clear()
    import planner.oracle

    monkeypatch.setattr(planner.oracle.Oracle, "plan", None)  # a read plans nothing
    assert sim.oracle_length() == planned
    _oracle_length.cache_clear()
