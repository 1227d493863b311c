"""The user cache folder (yachtsim/cache.py) and the per-boat answers kept in it (the beat
angle and the auto-trim table of sim/from_vpp.py): where it is, hit, miss, key change,
corruption, a folder that cannot be written, and that a hit gives the very numbers a
solve gives."""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.constants import KNOT
from yachtsim.sim import from_vpp

import yachtsim
from yachtsim import cache

ROOT = Path(__file__).resolve().parents[1]
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"


@pytest.fixture
def cdir(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv(cache.ENV, str(d))
    return d


# ------------------------------------------------------------------ the folder
def test_folder_from_the_environment_xdg_and_home(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.ENV, str(tmp_path / "c"))
    assert cache.cache_dir() == (tmp_path / "c").resolve()
    for off in ("off", "0", "OFF", "none"):
        monkeypatch.setenv(cache.ENV, off)
        assert cache.cache_dir() is None
        assert cache.store("beat", "k", 1) is None and cache.load("beat", "k") is None
    monkeypatch.delenv(cache.ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache.cache_dir() == (tmp_path / "xdg" / "yachtsim").resolve()
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/not/used")  # the XDG spec: absolute only
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    if os.name == "posix" and os.uname().sysname == "Linux":
        assert cache.cache_dir() == (tmp_path / "home" / ".cache" / "yachtsim").resolve()


def test_never_inside_the_installed_package(monkeypatch):
    for inside in (Path(yachtsim.__file__).parent / "c", ROOT / "forces" / "data" / "c"):
        monkeypatch.setenv(cache.ENV, str(inside))
        assert cache.cache_dir() is None
    monkeypatch.delenv(cache.ENV)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    d = cache.default_dir().resolve()
    assert not any(r == d or r in d.parents for r in cache._package_roots())


# ------------------------------------------------------------------ entries
def test_store_then_load_and_a_corrupt_entry_is_a_miss_then_rewritten(cdir):
    key = cache.entry_key({"x": 1.5})
    assert cache.load("beat", key) is None  # miss: no entry
    p = cache.store("beat", key, {"angle_rad": 0.53, "nan": float("nan")})
    assert p == cdir / "beat" / f"{key}.json" and p.is_file()
    v = cache.load("beat", key)
    assert v["angle_rad"] == 0.53 and np.isnan(v["nan"])
    assert not [f for f in p.parent.iterdir() if f.name.endswith(".part")]  # atomic, no rest
    for bad in (b"", b"{not json", b"\xff\xfe", json.dumps({"key": "other", "value": 1})
                .encode(), json.dumps([1, 2]).encode(), json.dumps({"key": key}).encode()):
        p.write_bytes(bad)
        assert cache.load("beat", key) is None
    assert cache.store("beat", key, {"angle_rad": 0.6}) == p  # rewritten over the damage
    assert cache.load("beat", key) == {"angle_rad": 0.6}
    assert cache.load("beat", key, check=lambda v: v["angle_rad"] > 1) is None
    assert cache.load("beat", key, check=lambda v: v["missing"]) is None  # KeyError: a miss


def test_a_folder_that_cannot_be_written_is_no_cache(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv(cache.ENV, str(blocker / "sub"))  # a file where the folder should be
    assert cache.store("beat", "k", 1) is None
    assert cache.load("beat", "k") is None
    d = tmp_path / "c"
    monkeypatch.setenv(cache.ENV, str(d))
    (d / "beat" / "k.json").mkdir(parents=True)  # not a regular file
    assert cache.load("beat", "k") is None and cache.store("beat", "k", 1) is None


def test_the_key_changes_with_inputs_version_and_code(monkeypatch):
    k = cache.entry_key({"tws_ms": 6.0, "sea": "orc"})
    assert k == cache.entry_key({"sea": "orc", "tws_ms": 6.0})  # order does not matter
    assert k != cache.entry_key({"tws_ms": 6.000001, "sea": "orc"})
    assert k != cache.entry_key({"tws_ms": 6.0, "sea": "flat"})
    monkeypatch.setattr(yachtsim, "__version__", "99.0")
    k_ver = cache.entry_key({"tws_ms": 6.0, "sea": "orc"})
    assert k_ver != k
    monkeypatch.setattr(cache, "_fingerprint", "another source tree")
    assert cache.entry_key({"tws_ms": 6.0, "sea": "orc"}) not in (k, k_ver)


def test_the_code_fingerprint_follows_a_changed_source_file(tmp_path, monkeypatch):
    pkg = tmp_path / "forces"
    pkg.mkdir()
    (pkg / "a.py").write_text("x = 1\n")
    monkeypatch.setattr(cache, "_package_roots", lambda: [pkg])
    monkeypatch.setattr(cache, "_fingerprint", None)
    f1 = cache.code_fingerprint()
    (pkg / "a.py").write_text("x = 22\n")
    monkeypatch.setattr(cache, "_fingerprint", None)
    assert cache.code_fingerprint() != f1


# ------------------------------------------------------------------ per-boat answers
@pytest.fixture
def fresh(monkeypatch, cdir):
    """No answers in this process; solves counted."""
    monkeypatch.setattr(from_vpp, "_VPP_CACHE", {})
    calls = {"beat": 0, "trim": 0}
    solve_beat, trim_rows = from_vpp._solve_beat, from_vpp._trim_rows

    def count_beat(*a, **k):
        calls["beat"] += 1
        return solve_beat(*a, **k)

    def count_trim(*a, **k):
        calls["trim"] += 1
        return trim_rows(*a, **k)

    monkeypatch.setattr(from_vpp, "_solve_beat", count_beat)
    monkeypatch.setattr(from_vpp, "_trim_rows", count_trim)
    return calls


def _forget(monkeypatch):
    """A new process: the VPP force wrappers kept, every answer forgotten."""
    keep = {k: v for k, v in from_vpp._VPP_CACHE.items() if len(k) == 2}
    monkeypatch.setattr(from_vpp, "_VPP_CACHE", keep)


def _entries(cdir, kind):
    return sorted((cdir / kind).glob("*.json")) if (cdir / kind).is_dir() else []


@pytest.mark.slow
def test_beat_angle_hit_miss_key_change_and_corruption(fresh, cdir, monkeypatch):
    boat = load_boat(YD41)
    a1 = from_vpp.beat_angle(boat, 12 * KNOT)
    ss1 = from_vpp._VPP_CACHE[("steady", boat, round(12 * KNOT, 9), round(-a1, 9), None, "orc")]
    assert fresh["beat"] == 1 and len(_entries(cdir, "beat")) == 1  # miss: solved, stored
    _forget(monkeypatch)
    a2 = from_vpp.beat_angle(boat, 12 * KNOT)
    assert fresh["beat"] == 1 and a2 == a1  # hit: no solve, the same float
    ss2 = from_vpp._VPP_CACHE[("steady", boat, round(12 * KNOT, 9), round(-a1, 9), None, "orc")]
    assert dataclasses.asdict(ss2) == dataclasses.asdict(ss1)  # and the same steady state
    # from here a stand-in solve (a real one takes seconds): the cache logic is the same
    monkeypatch.setattr(from_vpp, "_solve_beat", lambda *a: (fresh.update(
        beat=fresh["beat"] + 1), (a1, None, True))[1])
    _forget(monkeypatch)
    from_vpp.beat_angle(boat, 12 * KNOT, downwind=True)  # another question: another entry
    from_vpp.beat_angle(boat, 12 * KNOT, sea="flat")
    from_vpp.beat_angle(boat, 12.5 * KNOT)
    assert fresh["beat"] == 4 and len(_entries(cdir, "beat")) == 4
    (entry,) = [p for p in _entries(cdir, "beat")
                if json.loads(p.read_text())["value"]["steady"] is not None]
    entry.write_text('{"key": "truncated')
    _forget(monkeypatch)
    assert from_vpp.beat_angle(boat, 12 * KNOT) == a1 and fresh["beat"] == 5  # solved again
    assert json.loads(entry.read_text())["value"]["angle_rad"] == a1  # and rewritten


def test_a_changed_boat_is_another_key(fresh, cdir, tmp_path, monkeypatch):
    """The boat's model and file bytes are in the key: an edited file, or the same file with
    a field changed in memory (a sweep variant), never reads another boat's answer."""
    monkeypatch.setattr(from_vpp, "_solve_beat",
                        lambda boat, *a: (0.5 + boat.rig.p_m / 1000.0, None, True))
    boat = load_boat(YD41)
    k0 = from_vpp._disk_key(boat, {"kind": "beat"})
    rig = dataclasses.replace(boat.rig, p_m=boat.rig.p_m + 0.5)
    variant = dataclasses.replace(boat, rig=rig)
    assert from_vpp._disk_key(variant, {"kind": "beat"}) != k0
    assert from_vpp.beat_angle(variant, 6.0) != from_vpp.beat_angle(boat, 6.0)
    copy = tmp_path / "yd41.toml"
    copy.write_bytes(YD41.read_bytes() + b"\n# an edit\n")
    assert from_vpp._disk_key(load_boat(copy), {"kind": "beat"}) != k0
    assert from_vpp._disk_key(load_boat(YD41), {"kind": "beat"}) == k0  # same bytes, same key


@pytest.mark.slow
def test_trim_table_hit_equals_the_solve_and_survives_corruption(fresh, cdir, monkeypatch):
    boat = load_boat(YD41)
    t1 = from_vpp.trim_table_for(boat, 12 * KNOT)
    assert fresh["trim"] == 1 and len(_entries(cdir, "trim")) == 1
    _forget(monkeypatch)
    t2 = from_vpp.trim_table_for(boat, 12 * KNOT)
    assert fresh["trim"] == 1  # hit
    assert np.array_equal(t1.tws_ms, t2.tws_ms)
    for r1, r2 in zip(t1.rows, t2.rows, strict=True):
        for k in ("awa_rad", "flat", "reef", "crew"):
            assert np.array_equal(getattr(r1, k), getattr(r2, k), equal_nan=True)
    # from here a stand-in solve (a real one takes seconds): the cache logic is the same
    def fake(boat, tws_list, sail_set, sea):
        fresh["trim"] += 1
        return {t: t1.rows[0] for t in tws_list}

    monkeypatch.setattr(from_vpp, "_trim_rows", fake)
    (entry,) = _entries(cdir, "trim")
    data = json.loads(entry.read_text())
    data["value"]["rows"][0]["flat"] = data["value"]["rows"][0]["flat"][:-1]  # ragged row
    entry.write_text(json.dumps(data))
    _forget(monkeypatch)
    from_vpp.trim_table_for(boat, 12 * KNOT)
    assert fresh["trim"] == 2  # the damaged entry is a miss, solved and rewritten
    assert len(json.loads(entry.read_text())["value"]["rows"][0]["flat"]) == \
        t1.rows[0].flat.size
    _forget(monkeypatch)
    from_vpp.trim_table_for(boat, 13 * KNOT)  # another wind: another table
    from_vpp.trim_table_for(boat, 12 * KNOT, sea="flat")  # another sea
    assert fresh["trim"] == 4 and len(_entries(cdir, "trim")) == 3


def test_cache_off_solves_every_time_and_writes_nothing(fresh, cdir, monkeypatch):
    monkeypatch.setenv(cache.ENV, "off")
    monkeypatch.setattr(from_vpp, "_solve_beat", lambda *a: (0.5, None, True))
    boat = load_boat(YD41)
    assert from_vpp._disk_key(boat, {"kind": "beat"}) is None
    assert from_vpp.beat_angle(boat, 6.0) == 0.5
    assert not cdir.exists()
