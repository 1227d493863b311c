"""QA of the steady VPP and the simulator CLIs: every user mistake below gave a traceback,
a silent wrong run or an overwritten input before the QA pass; now one line, exit status 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"
TACK = (ROOT / "scenarios" / "tack.toml").read_text().replace(
    'boat = "boats/yd41.toml"', f'boat = "{YD41}"')
GOOD_POLAR = {"tws_kn": [8, 10], "twa_deg": [60, 90], "speed_kn": [[5, 6], [5.5, 6.5]],
              "beat_angle_deg": [42, 41], "beat_vmg_kn": [4, 4.5],
              "run_angle_deg": [150, 150], "run_vmg_kn": [5, 6]}


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# (id, replace this in tack.toml, by this, expected message fragment)
SCENARIOS = [
    ("dt 5 s", "dt_s = 0.02", "dt_s = 5", "dt_s = 5: must be between 0.0001 and 0.2 s"),
    ("dt 0", "dt_s = 0.02", "dt_s = 0", "dt_s = 0: must be greater than 0"),
    ("negative duration", "duration_s = 120.0", "duration_s = -5",
     "duration_s = -5: must be greater than 0"),
    ("out of order", "t_s = 30.0", 't_s = 30.0\n[[manoeuvres]]\ntype = "tack"\nt_s = 10.0',
     "manoeuvres[1].t_s = 10.0: manoeuvres must be listed in time order"),
    ("past the end", "t_s = 30.0", "t_s = 300.0",
     "manoeuvres[0].t_s = 300.0: after the end of the run (duration_s = 120.0)"),
    ("initial twa 200", 'twa_deg = "beat"', "twa_deg = 200",
     "initial.twa_deg = 200: must be between -180 and 180"),
    ("trim flat 3", "auto = true", "auto = false\nflat = 3", "trim.flat = 3: must be between"),
    ("gate pct 195", "speed_recovered_pct = 95.0", "speed_recovered_pct = 195.0",
     "gates.speed_recovered_pct = 195.0: must be greater than 0 and at most 100 %"),
    ("steady in no wind", "tws_kn = 12.0", "tws_kn = 0.0",
     "initial.mode = 'steady' with wind.tws_kn = 0"),
    ("unknown sail set", 'sail_set = "main+jib"', 'sail_set = "main+genoa"',
     "initial.sail_set = 'main+genoa': allowed:"),
    ("ensemble of 0", "seed = 1", "seed = 1\n[ensemble]\nmembers = 0",
     "ensemble.members = 0: must be an integer between 1 and 100000"),
    ("unknown key", "seed = 1", "seed = 1\nfoo = 3", "foo = 3: unknown key"),
    ("missing boat", f'boat = "{YD41}"', 'boat = "nothere.toml"',
     "boat = 'nothere.toml': no such boat file"),
]


@pytest.mark.parametrize("old,new,expected", [c[1:] for c in SCENARIOS],
                         ids=[c[0] for c in SCENARIOS])
def test_scenario_mistakes(tmp_path, capsys, old, new, expected) -> None:
    assert old in TACK
    f = tmp_path / "s.toml"
    f.write_text(TACK.replace(old, new, 1))
    assert main(["run", str(f), "--no-log"]) == 2
    line = _one_line(capsys)
    assert str(f) in line and expected in line


def _polar_file(t: Path, **over) -> str:
    f = t / "p.json"
    f.write_text(json.dumps({**GOOD_POLAR, **over}))
    return str(f)


CLI = [
    ("realtime nan", lambda t: ["run", str(ROOT / "scenarios" / "tack.toml"), "--no-log",
                                "--realtime", "nan"], "--realtime = nan: must be a number"),
    ("run rerun onto the scenario", lambda t: ["run", _copy(t, "s.toml", TACK), "--no-log",
                                               "--rerun", str(t / "s.toml"), "--force"],
     "--rerun writes a .rrd file"),
    ("prescribed without a table", lambda t: ["run", str(ROOT / "scenarios" / "tack.toml"),
                                              "--no-log", "--controller", "prescribed"],
     "prescribed is missing: controller 'prescribed' needs [prescribed]"),
    ("polar twa unsorted", lambda t: ["polar", str(YD41), "--tws-kn", "10", "--twa-deg",
                                      "90,60"], "--twa-deg = [90.0, 60.0]: give the values in "
     "increasing order"),
    ("polar twa negative", lambda t: ["polar", str(YD41), "--tws-kn", "10", "--twa-deg",
                                      "-90"], "--twa-deg = [-90.0]: true wind angles must be"),
    ("polar orc-data onto the boat", lambda t: ["polar", _copy(t, "b.toml", YD41.read_text()),
                                                "--orc-data", str(t / "b.toml"), "--force"],
     "--orc-data writes a .json file"),
    ("polar rerun extension", lambda t: ["polar", str(YD41), "--rerun", str(t / "x.png")],
     "--rerun writes a .rrd file"),
    ("polar two outputs one file", lambda t: ["polar", str(YD41), "-o", str(t / "a.json"),
                                              "--orc-data", str(t / "a.json")],
     "named by both -o and --orc-data"),
    ("certificate onto the boat", lambda t: ["certificate", _copy(t, "b.txt", "x"), "-o",
                                             str(t / "b.txt"), "--force"],
     "-o would overwrite the input file"),
    ("handicap tws text", lambda t: ["handicap", _polar_file(t, tws_kn="x")],
     "tws_kn: not a list of numbers"),
    ("handicap tws unsorted", lambda t: ["handicap", _polar_file(t, tws_kn=[10, 8])],
     "tws_kn = [10, 8]: expected a list of increasing wind speeds > 0 kn"),
    ("handicap twa 0", lambda t: ["handicap", _polar_file(t, twa_deg=[0, 90])],
     "twa_deg = [0, 90]: expected a list of increasing angles in (0, 180] deg"),
    ("handicap negative speed", lambda t: ["handicap", _polar_file(
        t, speed_kn=[[-5, 6], [5, 6]])], "speed_kn: -5: speeds must be finite and >= 0 kn"),
    ("handicap vmg text", lambda t: ["handicap", _polar_file(t, beat_vmg_kn=["a", 1])],
     "beat_vmg_kn: not a list of numbers"),
]


def _copy(t: Path, name: str, text: str) -> str:
    (t / name).write_text(text)
    return str(t / name)


@pytest.mark.parametrize("argv,expected", [c[1:] for c in CLI], ids=[c[0] for c in CLI])
def test_cli_mistakes(tmp_path, capsys, argv, expected) -> None:
    args = argv(tmp_path)
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}
    assert main(args) == 2
    assert expected in _one_line(capsys)
    assert {p: p.read_bytes() for p in tmp_path.iterdir()} == before  # nothing written


def test_good_polar_json_still_loads(tmp_path, capsys) -> None:
    assert main(["handicap", _polar_file(tmp_path), "--json"]) == 0
    h = json.loads(capsys.readouterr().out)
    # W/L TA at 8 kn = mean(3600/4, 3600/5) = (900 + 720) / 2 = 810 s/NM
    assert h["windward_leeward_s_per_nm"][0] == pytest.approx(810.0)


def test_balanced_vmg_counts_the_leeway() -> None:
    """Balanced TWA is from the heading; the track is `leeway` further off the wind, so
    VMG = V cos(TWA + leeway) (it was V cos(TWA): +9 % on the YD-41 beat at 12 kn)."""
    import numpy as np
    from yachtsim.vpp.grids import solve_polar

    p = solve_polar(YD41, tws_kn=(12,), twa_deg=(90,), mode="balanced")
    b = p.beat
    assert b["leeway_deg"][0] > 3.0
    track = np.radians(b["angle_deg"][0] + b["leeway_deg"][0])
    assert b["vmg_kn"][0] == pytest.approx(b["speed_kn"][0] * np.cos(track), rel=1e-9)


def test_autotrim_crew_comes_in_head_to_wind() -> None:
    """The crew is on the centreline at AWA 0 and back on the rail by AWA 10 deg, so it
    crosses during a tack (a sportboat heeled 41 deg on the new tack before)."""
    import numpy as np
    from yachtsim.sim.autotrim import trim_table_from_points

    t = trim_table_from_points(np.radians([20.0, 60.0]), [1.0, 1.0], [1.0, 1.0], [1.0, 0.8],
                               "test")
    crew = t.at(np.radians([0.0, -5.0, 10.0, 20.0, 60.0]))[2]
    assert crew == pytest.approx([0.0, 0.5, 1.0, 1.0, 0.8])


def test_diverging_run_is_one_line_not_a_traceback() -> None:
    """dt 0.5 s makes the YD-41 tack diverge (it raised OverflowError deep in the hydro model;
    0.3 s diverged before the fixes of issue 13, the tack now runs at up to 0.3 s)."""
    import warnings

    from yachtsim.forces.errors import UserError
    from yachtsim.sim.api import execute, setup_scenario

    setup = setup_scenario(str(ROOT / "scenarios" / "tack.toml"), dt_s=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # overflow on the way to infinity
        with pytest.raises(UserError, match="dt_s = 0.5: the simulation diverged at t = "):
            execute(setup)
