"""QA: user mistakes give one clear line (file, field/option, value, what is allowed) and exit 2.

Each case here was a traceback or an unclear / wrong message before the QA pass.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from yachtsim.forces.boat.load import dumps_toml

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
BOATS = ROOT / "scenarios" / "boats"
YD41 = BOATS / "yd41.toml"
ORC40 = BOATS / "orc40.toml"
HULL = ROOT / "scenarios" / "hulls" / "orc40.off"
STATE = ["--tws-kn", "12", "--twa-deg", "45", "--speed-kn", "6.5", "--heel-deg", "20"]


def _run(argv: list[str], capsys) -> tuple[int, str]:
    rc = main(argv)
    err = capsys.readouterr().err
    return rc, err


def _one_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _mutated(tmp_path: Path, src: Path, path: tuple, value) -> Path:
    data = tomllib.loads(src.read_text())
    d = data
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    out = tmp_path / "boat.toml"
    out.write_text(dumps_toml(data))
    return out


# (boat file, field path, bad value, expected fragment); these divided by zero before.
BAD_FIELDS = [
    (YD41, ("rig", "isp_m"), 0.0, "rig.isp_m = 0.0: must be between 0.5 and 75 m"),
    (YD41, ("rig", "tps_m"), 0.0, "rig.tps_m = 0.0: must be between 0.2 and 25 m"),
    (ORC40, ("rig", "spl_m"), 0.0, "rig.spl_m = 0.0: must be between 0.2 and 25 m"),
    (ORC40, ("spinnakers", 0, "sfl_m"), 0.0,
     "spinnakers[0].sfl_m = 0.0: must be between 0.2 and 50 m"),
    (ORC40, ("spinnakers", 0, "slu_m"), 0.0,
     "spinnakers[0].slu_m = 0.0: must be between 0.5 and 80 m"),
    (ORC40, ("mainsail", "mqw_m"), 0.0,
     "mainsail.mqw_m = 0.0: must be greater than 0 and at most 25 m"),
    (ORC40, ("flying_headsails", 0, "hlp_m"), 0.0,
     "flying_headsails[0].hlp_m = 0.0: must be between 0.1 and 50 m"),
    (YD41, ("hull", "amax_m2"), 2.0, "hull.amax_m2 = 2.0: must be at most hull.bwl_m x "
     "hull.tc_m = 1.272 m^2 (midship coefficient Cm <= 1)"),
    (YD41, ("hull", "volume_m3"), 12.53, "hull.volume_m3 = 12.53: must be at most hull.amax_m2 x "
     "hull.lwl_m = 12.51 m^3 (prismatic coefficient Cp <= 1)"),
]


@pytest.mark.parametrize("src,path,value,expected", BAD_FIELDS,
                         ids=[".".join(map(str, c[1])) for c in BAD_FIELDS])
@pytest.mark.parametrize("command", ["boat", "sails", "forces"])
def test_bad_boat_field(tmp_path, capsys, src, path, value, expected, command) -> None:
    f = _mutated(tmp_path, src, path, value)
    argv = {"boat": ["boat", "check", str(f)], "sails": ["sails", str(f)],
            "forces": ["forces", str(f), *STATE]}[command]
    rc, err = _run(argv, capsys)
    assert rc == 2
    assert _one_line(err) == f"yachtsim: error: {f}: {expected}"


def test_shipped_boats_still_valid(capsys) -> None:
    for b in sorted(BOATS.glob("*.toml")):
        assert main(["boat", "check", str(b)]) == 0, b
    capsys.readouterr()


def _folder(tmp_path: Path) -> Path:
    d = tmp_path / "afolder"
    d.mkdir()
    return d


def _binary(tmp_path: Path, name: str) -> Path:
    f = tmp_path / name
    f.write_bytes(bytes(range(256)) * 8)
    return f


CASES = [
    ("boat folder", lambda t: ["boat", "check", str(_folder(t))],
     "{t}/afolder: is a folder; give a boat file (.toml)"),
    ("boat binary", lambda t: ["sails", str(_binary(t, "b.toml"))],
     "{t}/b.toml: not a text file; a boat file is UTF-8 TOML"),
    ("offsets folder", lambda t: ["hydrostatics", str(_folder(t))],
     "{t}/afolder: is a folder; give an offsets file (.off)"),
    ("forces leeway nan", lambda t: ["forces", str(YD41), *STATE, "--leeway-deg", "nan"],
     "--leeway-deg = nan: allowed -90.0 .. 90.0"),
    ("forces leeway 500", lambda t: ["forces", str(YD41), *STATE, "--leeway-deg", "500"],
     "--leeway-deg = 500.0: allowed -90.0 .. 90.0"),
    ("generate into a folder", lambda t: ["hydrostatics", "--generate", str(YD41), "-o",
                                          str(_folder(t) / ".."), "--force"],
     "--output = {t}/afolder/..: the offsets file must end in .off"),
    ("generate folder named .off", lambda t: ["hydrostatics", "--generate", str(YD41), "-o",
                                              str(_mk(t / "x.off")), "--force"],
     "{t}/x.off: is a folder; give a file name for the output"),
    ("generate wrong extension", lambda t: ["hydrostatics", "--generate", str(YD41), "-o",
                                            str(t / "hull.txt")],
     "--output = {t}/hull.txt: the offsets file must end in .off"),
    ("view folder", lambda t: ["view", str(_folder(t))],
     "{t}/afolder: is a folder; give a run log (.mcap) or a polar (.json)"),
    ("view rerun extension", lambda t: ["view", str(_binary(t, "r.mcap")), "--rerun",
                                        str(t / "out.txt")],
     "--rerun = {t}/out.txt: the recording must end in .rrd"),
    ("replay folder", lambda t: ["replay", str(_folder(t))],
     "{t}/afolder: is a folder; give a log (.nmea, .csv, .gpx, .mcap, candump)"),
    ("replay corrupt mcap", lambda t: ["replay", str(_binary(t, "c.mcap"))],
     "{t}/c.mcap: not an MCAP file"),
    ("replay binary nmea", lambda t: ["replay", str(_binary(t, "j.nmea"))],
     "{t}/j.nmea: 0 usable samples; nothing to replay (skipped: "
     "{{'malformed: not an NMEA sentence': 9, 'empty line': 8}})"),
    ("replay -o onto its input", lambda t: ["replay", str(_binary(t, "in.mcap")), "-o",
                                            str(t / "in.mcap"), "--force"],
     "{t}/in.mcap: the same file as an input log; give another output name"),
]


def _mk(d: Path) -> Path:
    d.mkdir()
    return d


@pytest.mark.parametrize("name,argv,expected", CASES, ids=[c[0] for c in CASES])
def test_user_error_line(tmp_path, capsys, name, argv, expected) -> None:
    args = argv(tmp_path)
    rc, err = _run(args, capsys)
    assert rc == 2
    line = _one_line(err)
    assert line == "yachtsim: error: " + expected.format(t=tmp_path)


def test_view_rerun_onto_input_refused(tmp_path, capsys) -> None:
    src = tmp_path / "log.rrd"  # a (bad) input whose name ends in .rrd
    src.write_bytes(b"\x89MCAP0\r\n")
    rc, err = _run(["view", str(src), "--rerun", str(src), "--force"], capsys)
    assert rc == 2
    assert _one_line(err) == (f"yachtsim: error: --rerun = {src}: the same file as the input; "
                              "give another name")
    assert src.read_bytes() == b"\x89MCAP0\r\n"


@pytest.mark.parametrize("line,value", [(101, "99999999"), (3367, "-99999")])
def test_offsets_point_out_of_range(tmp_path, capsys, line, value) -> None:
    """A point 100 km (or 100 m) from the axes was accepted (or crashed in a spline)."""
    lines = HULL.read_text().splitlines()
    f = lines[line - 1].split(",")
    f[0] = " " + value
    lines[line - 1] = ",".join(f)
    bad = tmp_path / "bad.off"
    bad.write_text("\n".join(lines) + "\n")
    rc, err = _run(["hydrostatics", str(bad)], capsys)
    assert rc == 2
    msg = _one_line(err)
    assert msg.startswith(f"yachtsim: error: {bad}:{line}: expected station ")
    assert "with |Z| and |Y| at most LOA = 12.190 m (header line 4), got" in msg


HINT = "(level to the lowest sheer point the hull displaces about 45427 kg)"
FLOTATION = [
    (["--displacement-kg", "nan"], "displacement_kg = nan: must be a finite number"),
    (["--displacement-kg", "1e9"], f"displacement_kg = 1e+09 kg: no waterline found {HINT}"),
    (["--waterline-z-m", "50"], f"waterline_z_m = 50 m: the water would be above the sheer {HINT}"),
    (["--waterline-z-m", "-50"],
     f"waterline_z_m = -50 m: the hull does not reach the water {HINT}"),
    (["--waterline-z-m", "nan"], "waterline_z_m = nan: must be a finite number"),
    (["--freeboard-fwd-m", "-1", "--freeboard-aft-m", "1"],
     "freeboard_fwd_m = -1: must be at least 0 m (the water below the sheer)"),
    (["--freeboard-fwd-m", "5", "--freeboard-aft-m", "5"],
     f"freeboard_fwd_m = 5 m: the hull does not reach the water {HINT}"),
    (["--vcg-m", "nan"], "vcg_m = nan: must be a finite number"),
    (["--displacement-kg", "7800", "--lcg-m", "500"],
     "lcg_m = 500: must lie on the hull, 0.000 .. 12.190 m from the stem"),
]


@pytest.mark.parametrize("opts,expected", FLOTATION, ids=[" ".join(c[0]) for c in FLOTATION])
def test_hydrostatics_flotation_errors(capsys, opts, expected) -> None:
    """These printed a table of NaN (or a 48 t hull with the sheer under water), exit 0."""
    rc, err = _run(["hydrostatics", str(HULL), *opts], capsys)
    assert rc == 2
    assert _one_line(err) == f"yachtsim: error: {HULL}: {expected}"


def test_replay_opponent_without_overlap_is_flagged(capsys) -> None:
    data = ROOT / "tests" / "data"
    rc = main(["replay", str(data / "tallinn-2024-05-08-excerpt.csv"), "--opponent",
               str(data / "tallinn-2023-09-27-excerpt.gpx")])
    out = capsys.readouterr().out
    assert rc == 0
    assert ("tallinn-2023-09-27-excerpt.gpx: 2023-09-27T14:31:56Z to 2023-09-27T14:45:18Z does "
            "not overlap the log (2024-05-08T15:38:37Z to 2024-05-08T16:13:17Z): the two boats "
            "are never on the water together") in out


@pytest.mark.parametrize("text,expected", [
    ('{"tws_kn": [1], "twa_deg": "x", "speed_kn": [[3]]}', "twa_deg = 'x': must be numbers"),
    ('{"tws_kn": [6, 8], "twa_deg": [40, 90], "speed_kn": [[5, 6], [6, "a"]]}',
     "speed_kn = [[5, 6], [6, 'a']]: must be numbers"),
    ('{"tws_kn": [6, 8], "twa_deg": [40, 90], "speed_kn": 5}',
     "speed_kn: must be a list of rows (one per TWS) of speeds"),
])
def test_view_bad_polar_json_names_the_field(tmp_path, capsys, text, expected) -> None:
    """Was "could not convert string to float: 'x'" (or a TypeError traceback)."""
    p = tmp_path / "polar.json"
    p.write_text(text)
    rc, err = _run(["view", str(p), "--rerun", str(tmp_path / "p.rrd")], capsys)
    assert rc == 2
    assert _one_line(err) == f"yachtsim: error: {p}: {expected}"
    assert not (tmp_path / "p.rrd").exists()


def test_boat_with_offsets_names_the_boat_field(tmp_path, capsys) -> None:
    """A flotation problem of a boat with hull.offsets_file names the boat file's field."""
    (tmp_path / "boats").mkdir()
    (tmp_path / "hulls").mkdir()
    (tmp_path / "hulls" / "orc40.off").write_text(HULL.read_text())
    src = (BOATS / "orc40-offsets.toml").read_text()
    for old, new, expected in [
        ("mass_kg = 7840.0", "mass_kg = 100000.0",
         f"mass.mass_kg = 100000 kg: no waterline found {HINT}"),
        ("mass_kg = 7840.0", "mass_kg = 7840.0\nlcg_m = 30.0",
         "mass.lcg_m = 30: must lie on the hull, -1.279 .. 10.911 m aft of FP"),
    ]:
        assert old in src
        f = tmp_path / "boats" / "b.toml"
        f.write_text(src.replace(old, new))
        rc, err = _run(["boat", "check", str(f)], capsys)
        assert rc == 2
        assert _one_line(err) == (f"yachtsim: error: {f}: {expected} "
                                  f"(hull {tmp_path}/boats/../hulls/orc40.off)")


def test_view_never_replaces_its_input(tmp_path, capsys, monkeypatch) -> None:
    """Headless `view x.rrd --force` (an MCAP with an .rrd name) overwrote the input."""
    import yachtsim.logs.rerun_view as rv

    monkeypatch.setattr(rv, "has_display", lambda: False)
    src = tmp_path / "x.rrd"
    src.write_bytes(b"\x89MCAP0\r\n")
    rc, err = _run(["view", str(src), "--force"], capsys)
    assert rc == 2
    assert _one_line(err) == (f"yachtsim: error: {src}: the recording would replace the input; "
                              "give --rerun OUT.rrd")
    assert src.read_bytes() == b"\x89MCAP0\r\n"


def test_gpx_cut_short_keeps_its_complete_points(tmp_path, capsys) -> None:
    """A GPX cut in half (a watch that died) gave "0 usable samples" and exit 2."""
    text = (ROOT / "tests" / "data" / "tallinn-2023-09-27-excerpt.gpx").read_text()
    cut = tmp_path / "cut.gpx"
    cut.write_text(text[: len(text) // 2])
    rc = main(["replay", str(cut)])
    out = capsys.readouterr().out
    assert rc == 0
    assert out.startswith(f"{cut}: 74 samples, 336 s")
    assert "the file is cut short or damaged there; the 74 points before it were read" in out


REPLAY_LOG = str(ROOT / "tests" / "data" / "tallinn-2024-05-08-excerpt.csv")
REPLAY = [
    ("mapping binary", lambda t: ["replay", REPLAY_LOG, "--mapping", str(_binary(t, "m.toml"))],
     "{t}/m.toml: not a text file; a CSV mapping is UTF-8 TOML"),
    ("course nan", lambda t: ["replay", REPLAY_LOG, "--branch-at", "100", "--whatif", "tack",
                              "--course", "nan"],
     "--course = nan: allowed -360 .. 360 deg (true)"),
    ("start line latitude", lambda t: ["replay", REPLAY_LOG, "--branch-at", "100", "--whatif",
                                       "tack", "--start-line", "100,2,3,4", "--gun", "200"],
     "--start-line = 100,2,3,4: latitudes -90 .. 90 and longitudes -180 .. 180 deg "
     "(LAT1,LON1,LAT2,LON2)"),
    ("start line nan", lambda t: ["replay", REPLAY_LOG, "--branch-at", "100", "--whatif",
                                  "tack", "--start-line", "nan,2,3,4", "--gun", "200"],
     "--start-line = nan,2,3,4: expected 4 numbers separated by commas"),
    ("boat folder", lambda t: ["replay", REPLAY_LOG, "--boat", str(_folder(t)), "--branch-at",
                               "100", "--whatif", "tack"],
     "--boat {t}/afolder: is a folder; give a boat file (.toml)"),
]


@pytest.mark.parametrize("name,argv,expected", REPLAY, ids=[c[0] for c in REPLAY])
def test_replay_option_errors(tmp_path, capsys, name, argv, expected) -> None:
    """A traceback (binary mapping, start line at latitude 100) or "+nan m" before."""
    rc, err = _run(argv(tmp_path), capsys)
    assert rc == 2
    assert _one_line(err) == "yachtsim: error: " + expected.format(t=tmp_path)


def test_hydrostatics_file_and_generate_together(tmp_path, capsys) -> None:
    """The offsets file was silently ignored."""
    rc, err = _run(["hydrostatics", str(HULL), "--generate", str(YD41), "-o",
                    str(tmp_path / "g.off")], capsys)
    assert rc == 2
    assert _one_line(err) == (f"yachtsim: error: {HULL}: give an offsets file or --generate "
                              "BOAT.toml, not both")
    assert not (tmp_path / "g.off").exists()


@pytest.mark.slow
def test_replay_branch_across_a_gap_is_noted(capsys) -> None:
    """A branch compared with a recorded boat interpolated over 36 min said nothing."""
    log = str(ROOT / "tests" / "data" / "tallinn-2024-05-15-excerpt.csv")
    assert main(["replay", log, "--branch-at", "20", "--whatif", "keep-heading",
                 "--duration", "60"]) == 0
    out = capsys.readouterr().out
    assert ("note: the log has a 2161 s gap inside the branch window: the recorded boat is "
            "interpolated across it") in out
