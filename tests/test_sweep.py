"""Sweeps without a cluster: dotted names, designs, the sweep file's errors, variants built by
the boat and scenario loaders, results files and the journal (tests/test_sweep_cluster.py
runs them on Dask)."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from yachtsim.forces.boat import load_boat
from yachtsim.forces.boat.load import dumps_toml
from yachtsim.forces.errors import UserError
from yachtsim.sim.sweep import build_variants, load_sweep
from yachtsim.sim.sweep.design import Axis, Draw, count, points, uniforms
from yachtsim.sim.sweep.journal import Journal, journal_dir
from yachtsim.sim.sweep.names import parse_name, set_value
from yachtsim.sim.sweep.results import Table, csv_text, read_table, summary, write_table
from yachtsim.sim.sweep.spec import sweep_from_dict
from yachtsim.sim.sweep.tasks import start_figures

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
BOATS = ROOT / "scenarios" / "boats"
YD41 = BOATS / "yd41.toml"
SWEEPS = ROOT / "scenarios" / "sweeps"


def _sweep(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    p = tmp_path / name
    p.write_text(text.replace("@BOATS@", str(BOATS)).replace("@ROOT@", str(ROOT)))
    return p


def _errors(capsys) -> list[str]:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return [ln for ln in err.splitlines() if ln.strip()]


# -------------------------------------------------------------------------- names
def test_dotted_names_parse_and_set():
    assert parse_name("rig.p_m") == ["rig", "p_m"]
    assert parse_name("headsails[0].hlp_m") == ["headsails", 0, "hlp_m"]
    assert parse_name("wind.shifts[1].t_s") == ["wind", "shifts", 1, "t_s"]
    for bad in ("rig..p_m", "rig.p m", "[0].x", "rig.p_m[", ""):
        assert parse_name(bad) is None
    d = {"rig": {"p_m": 16.6}, "headsails": [{"hlp_m": 5.4}]}
    assert set_value(d, ["rig", "p_m"], 17.0) is None and d["rig"]["p_m"] == 17.0
    assert set_value(d, ["keel", "ballast_kg"], 3000.0) is None  # a table left at its default
    assert d["keel"] == {"ballast_kg": 3000.0}
    assert set_value(d, ["headsails", 0, "hlp_m"], 5.0) is None and d["headsails"][0]["hlp_m"] == 5
    why = set_value(d, ["headsails", 2, "hlp_m"], 5.0)
    assert why is not None and "1 item(s) in headsails" in why
    assert "not a table" in (set_value(d, ["rig", "p_m", "x"], 1.0) or "")
    assert "no spinnakers list" in (set_value(d, ["spinnakers", 0, "area_m2"], 1.0) or "")


# -------------------------------------------------------------------------- designs
def test_ranges_are_exact_decimal_steps_and_factorial_order(tmp_path):
    p = _sweep(tmp_path, '''task = "polar"
base = "@BOATS@/yd41.toml"
[parameters]
rig.p_m = { from = 16.0, to = 16.3, step = 0.1 }
"rig.e_m" = [5.5, 5.6]
"keel.ballast_kg" = { from = 3000, to = 3200, step = 100 }
''')
    s = load_sweep(p)
    assert s.axes[0].values == (16.0, 16.1, 16.2, 16.3)  # not 16.200000000000003
    assert s.axes[2].values == (3000, 3100, 3200) and isinstance(s.axes[2].values[0], int)
    pts = points(list(s.axes), [], "factorial")
    assert len(pts) == s.n_variants == 4 * 2 * 3
    # the first parameter varies slowest, the last fastest
    assert [p.params["rig.p_m"] for p in pts[:6]] == [16.0] * 6
    assert [p.params["keel.ballast_kg"] for p in pts[:3]] == [3000, 3100, 3200]
    lin = sweep_from_dict({"task": "polar", "base": str(YD41),
                           "parameters": {"rig.p_m": {"from": 16, "to": 17, "n": 3}}}, p)
    assert lin.axes[0].values == (16.0, 16.5, 17.0)


def test_zip_puts_lists_side_by_side():
    axes = [Axis("a", (1, 2, 3)), Axis("b", (10, 20, 30)), Axis("c", (7,))]
    pts = points(axes, [], "zip")
    assert [(p.params["a"], p.params["b"], p.params["c"]) for p in pts] == \
        [(1, 10, 7), (2, 20, 7), (3, 30, 7)]
    assert count(axes, "zip", 1) == 3


def test_latin_hypercube_has_one_point_per_stratum():
    u = uniforms(3, "lhs", 20, seed=5)
    assert u.shape == (20, 3)
    for k in range(3):  # each of the 20 strata of each dimension holds exactly one point
        assert sorted(np.floor(u[:, k] * 20).astype(int)) == list(range(20))
    assert np.array_equal(u, uniforms(3, "lhs", 20, seed=5))
    assert not np.array_equal(u, uniforms(3, "lhs", 20, seed=6))


def test_random_draws_belong_to_the_draw_not_to_the_sweep_size():
    d = [Draw("x", "uniform", (0.0, 1.0)), Draw("y", "normal", (10.0, 2.0))]
    few = points([], d, "random", samples=5, seed=11)
    many = points([], d, "random", samples=50, seed=11)
    assert [p.params for p in few] == [p.params for p in many[:5]]  # draw j is draw j
    # with a list, every value of the list sees the same draws (common random numbers)
    crossed = points([Axis("tws", (8, 16))], d, "random", samples=5, seed=11)
    assert [p.params["x"] for p in crossed[:5]] == [p.params["x"] for p in crossed[5:]]
    assert [p.sample for p in crossed] == [0, 1, 2, 3, 4] * 2
    assert np.std([p.params["y"] for p in many]) > 1.0  # it really draws


def test_distributions_are_inverse_cdfs():
    assert Draw("a", "uniform", (2.0, 4.0)).value(0.25) == 2.5
    assert Draw("a", "normal", (10.0, 2.0)).value(0.5) == 10.0
    assert Draw("a", "normal", (10.0, 2.0)).value(0.841344746) == pytest.approx(12.0, abs=1e-6)
    ints = [Draw("a", "integers", (1, 3)).value(u) for u in (0.0, 0.34, 0.67, 0.9999)]
    assert ints == [1, 2, 3, 3]
    assert Draw("a", "choice", ("x", "y")).value(0.6) == "y"


# -------------------------------------------------------------------------- sweep file errors
@pytest.mark.parametrize("text, field, words", [
    ('task = "polr"\nbase = "@BOATS@/yd41.toml"\n[parameters]\nrig.p_m = [16]\n',
     "task = 'polr'", "allowed: 'polar'"),
    ('task = "polar"\n[parameters]\nrig.p_m = [16]\n', "base is missing", "fleet"),
    ('task = "polar"\nbase = "nope.toml"\n[parameters]\nrig.p_m = [16]\n', "base = 'nope.toml'",
     "no such file"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\ndesign = "zip"\n[parameters]\n'
     'rig.p_m = [16, 17]\nrig.e_m = [5, 5.5, 6]\n', "design = 'zip'", "one length"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\n[parameters]\n'
     'rig.p_m = { uniform = [15, 17] }\n', 'parameters."rig.p_m"', "design = 'lhs' or"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\ndesign = "random"\n[parameters]\n'
     'rig.p_m = { uniform = [15, 17] }\n', "samples is missing", "number of samples"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\n[parameters]\n'
     'rig.p_m = { from = 17, to = 15, step = 0.5 }\n', 'parameters."rig.p_m".step = 0.5',
     "leads from 17 to 15"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\n[parameters]\nrig.p_m = [16]\n'
     '[polar]\ntws_kn = [0, 12]\n', "polar.tws_kn = [0.0, 12.0]", "(0, 60] kn"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\nsaples = 3\n[parameters]\nrig.p_m = [16]\n',
     "saples = 3", "did you mean 'samples'"),
    ('task = "manoeuvres"\nbase = "@BOATS@/yd41.toml"\n[parameters]\nrig.p_m = [16]\n'
     '[manoeuvres]\nkinds = ["roll"]\n', "manoeuvres.kinds = ['roll']", "'tack', 'gybe'"),
    ('task = "polar"\nbase = "@BOATS@/yd41.toml"\n[parameters]\n"rig p" = [16]\n',
     'parameters."rig p"', "not a dotted name"),
])
def test_sweep_file_mistakes_are_one_line_exit_2(tmp_path, capsys, text, field, words):
    p = _sweep(tmp_path, text)
    assert main(["sweep", str(p), "--check"]) == 2
    (line,) = _errors(capsys)
    assert str(p) in line and field in line and words in line, line


def test_every_bad_variant_is_one_line_before_anything_runs(tmp_path, capsys):
    p = _sweep(tmp_path, '''task = "polar"
base = "@BOATS@/yd41.toml"
[parameters]
rig.p_m = [16.0, -1.0, 17.0]
"headsails[0].hlp_m" = [5.0, 30.0]
"rig.e_m" = [5.6, -2.0]
''')
    assert main(["sweep", str(p), "-o", str(tmp_path / "r.csv")]) == 2
    lines = _errors(capsys)
    # 12 variants: with p_m = 16 or 17, hlp_m = 5 and e_m = 5.6 pass, every other fails
    assert len(lines) == 10, lines
    assert "variant 1 (rig.p_m = 16.0, headsails[0].hlp_m = 5.0, rig.e_m = -2.0)" in lines[0]
    # the loader's own message, after the variant's (its wording is the loader's)
    assert "yd41.toml: rig.e_m = -2.0: must be" in lines[0]
    assert "variant 2 " in lines[1] and "yd41.toml: headsails[0].hlp_m = 30.0: " in lines[1]
    assert "variant 4 " in lines[3] and "rig.p_m = -1.0" in lines[3]
    assert "rig.p_m = -1.0: must" in lines[4] and "; " in lines[4]  # two problems, one line
    assert not (tmp_path / "r.csv").exists() and not journal_dir(tmp_path / "r.csv").exists()


def test_many_bad_variants_are_counted(tmp_path):
    p = _sweep(tmp_path, '''task = "polar"
base = "@BOATS@/yd41.toml"
[parameters]
rig.p_m = { from = -30, to = -1, step = 1 }
''')
    with pytest.raises(UserError) as exc:
        build_variants(load_sweep(p))
    assert len(exc.value.problems) == 21
    assert "10 more bad variants (30 of 30)" in exc.value.problems[-1]


def test_a_list_item_the_base_lacks_is_a_bad_variant(tmp_path):
    p = _sweep(tmp_path, 'task = "polar"\nbase = "@BOATS@/yd41.toml"\n[parameters]\n'
               '"headsails[1].hlp_m" = [5.0]\n')
    with pytest.raises(UserError, match=r"variant 0 .*the base file has 1 item\(s\) in "
                       r"headsails"):
        build_variants(load_sweep(p))


# -------------------------------------------------------------------------- variants
def test_a_variant_is_the_boat_the_loader_builds_from_the_edited_file(tmp_path):
    p = _sweep(tmp_path, '''task = "polar"
base = "@BOATS@/yd41.toml"
[parameters]
rig.p_m = [17.25]
"headsails[0].hlp_m" = [5.1]
"keel.ballast_kg" = [1200.0]
''')
    (v,) = build_variants(load_sweep(p))
    data = tomllib.loads(YD41.read_text())
    data["rig"]["p_m"] = 17.25
    data["headsails"][0]["hlp_m"] = 5.1
    data["keel"]["ballast_kg"] = 1200.0
    edited = tmp_path / "yd41.toml"
    edited.write_text(dumps_toml(data))
    f = load_boat(edited)
    assert v.boat.rig == f.rig and v.boat.headsails == f.headsails and v.boat.keel == f.keel
    assert v.boat.source_file == str(YD41)  # relative paths in the boat resolve as in the base
    assert v.params == {"rig.p_m": 17.25, "headsails[0].hlp_m": 5.1, "keel.ballast_kg": 1200.0}
    assert v.warnings == ()


def test_the_loaders_warnings_go_with_each_variant(tmp_path, capsys):
    p = _sweep(tmp_path, '''task = "polar"
base = "@BOATS@/yd41.toml"
[parameters]
"keel.ballast_kg" = [1000.0, 2800.0, 3000.0]
''')
    vs = build_variants(load_sweep(p))
    assert vs[0].warnings == ()
    assert len(vs[1].warnings) == 1 and "keel.ballast_kg = 2800" in vs[1].warnings[0]
    assert main(["sweep", str(p), "--check"]) == 0
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln]
    assert len(err) == 2 and err[0].startswith("yachtsim: warning: variant 1: ")


def test_run_variants_set_the_scenario_and_its_boat(tmp_path):
    p = _sweep(tmp_path, '''task = "run"
base = "@ROOT@/scenarios/tack.toml"
[parameters]
"wind.tws_kn" = [8.0, 16.0]
"manoeuvres[0].t_s" = [20.0]
"boat.rig.p_m" = [17.0]
''')
    vs = build_variants(load_sweep(p))
    assert [v.scenario.data["wind"]["tws_kn"] for v in vs] == [8.0, 16.0]
    assert all(v.scenario.manoeuvres[0]["t_s"] == 20.0 for v in vs)
    assert all(v.boat.rig.p_m == 17.0 for v in vs)
    bad = _sweep(tmp_path, 'task = "run"\nbase = "@ROOT@/scenarios/tack.toml"\n[parameters]\n'
                 '"manoeuvres[0].t_s" = [200.0]\n', "bad.toml")
    with pytest.raises(UserError, match=r"variant 0 .*manoeuvres\[0\]\.t_s = 200.0: after the "
                       "end of the run"):
        build_variants(load_sweep(bad))
    line = _sweep(tmp_path, 'task = "run"\nbase = "@ROOT@/scenarios/start-approach.toml"\n'
                  '[parameters]\n"start.committee_m" = [[0.0, 200.0], [0.0, -199.0]]\n', "l.toml")
    with pytest.raises(UserError) as exc:  # the start line is checked as yachtsim live does
        build_variants(load_sweep(line))
    (msg,) = exc.value.problems
    assert "variant 1 " in msg and "the line is 1.0 m long" in msg


def test_fleet_is_every_boat_file_of_the_folder():
    s = load_sweep(SWEEPS / "fleet.toml")
    names = sorted(p.name for p in BOATS.glob("*.toml"))
    assert s.parameter_names == ("boat",) and list(s.axes[0].values) == names
    vs = build_variants(s)
    assert [Path(v.boat.source_file).name for v in vs] == names


def test_shipped_sweeps_by_name(capsys):
    assert main(["sweep", "rig-height", "--check"]) == 0
    assert "rig-height: task polar, design zip, 11 variants" in capsys.readouterr().out
    assert main(["sweep", "rig-hieght", "--check"]) == 2
    (line,) = _errors(capsys)
    assert "no such sweep file or shipped sweep" in line and "rig-height" in line


def test_shipped_sweeps_are_valid():
    files = sorted(SWEEPS.glob("*.toml"))
    assert {p.stem for p in files} >= {"rig-height", "fleet", "start"}
    for p in files:
        assert build_variants(load_sweep(p))


# -------------------------------------------------------------------------- results
def _table() -> Table:
    cols = {"variant": [0, 1, 2], "rig.p_m": [16.0, 16.5, 17.0], "status": ["ok", "error", "ok"],
            "error": [None, "ValueError: x", None], "gph_s_per_nm": [540.1234567890123, None,
                                                                    530.0],
            "passed": [True, None, False], "sail": ["main+jib", None, "main+asym"]}
    return Table(cols, {"version": "9", "sweep": 'task = "polar"\n[parameters]\n'},
                 {"status": "str", "error": "str"})


def test_csv_and_parquet_round_trip_with_metadata(tmp_path):
    t = _table()
    text = csv_text(t)
    assert text.startswith("# version: 9\n# sweep: task = \"polar\"\n#   [parameters]\n")
    assert "0,16.0,ok,,540.1234567890123,true,main+jib\n" in text
    write_table(t, tmp_path / "r.csv")
    write_table(t, tmp_path / "r.parquet")
    for name in ("r.csv", "r.parquet"):
        back = read_table(tmp_path / name)
        assert back.columns == t.columns, name
    assert read_table(tmp_path / "r.parquet").meta == t.meta
    assert read_table(tmp_path / "r.csv").meta == t.meta
    # identical inputs, identical bytes (nothing depends on the time)
    first = (tmp_path / "r.parquet").read_bytes()
    write_table(t, tmp_path / "r.parquet")
    assert (tmp_path / "r.parquet").read_bytes() == first
    assert not list(tmp_path.glob(".*part"))  # written through a temporary name


def test_summary_of_random_draws():
    t = Table({"variant": list(range(6)), "tws": [8, 8, 8, 16, 16, 16],
               "status": ["ok", "ok", "error", "ok", "ok", "ok"],
               "x": [1.0, 3.0, None, 10.0, 20.0, 30.0], "over": [True, False, None, True, True,
                                                                 False]})
    s = summary(t, ["tws"], {"variant"})
    rows = {(r["tws"], r["figure"]): r for r in s.rows()}
    assert rows[(8, "x")]["n"] == 2 and rows[(8, "x")]["mean"] == 2.0
    assert rows[(16, "x")]["p50"] == 20.0 and rows[(16, "x")]["p5"] == pytest.approx(11.0)
    assert rows[(16, "x")]["sd"] == pytest.approx(10.0)
    assert rows[(16, "over")]["mean"] == pytest.approx(2 / 3) and rows[(16, "over")]["p50"] is None


def test_start_figures_by_hand():
    from yachtsim.sim.live.start import StartLine

    # line along east through north = 100, wind from the north; the boat sails north at 5 m/s
    t = np.arange(0.0, 30.1, 0.5)
    rec = {"t_s": t, "north_m": 5.0 * t, "east_m": 0.0 * t, "vn_ms": 0 * t + 5.0,
           "ve_ms": 0 * t, "speed_kn": 0 * t + 9.72, "twd_deg": 0 * t}
    f = start_figures(rec, StartLine((100.0, -50.0), (100.0, 50.0), 15.0))
    assert f["to_line_at_gun_m"] == pytest.approx(25.0)  # 100 - 5 x 15 m, behind the line
    assert f["speed_at_gun_kn"] == pytest.approx(9.72) and f["over_at_gun"] is False
    # on the line at 20 s, over it at the next sample (20.5 s): started 5.5 s late
    assert f["started_s"] == pytest.approx(20.5) and f["start_late_s"] == pytest.approx(5.5)
    f = start_figures(rec, StartLine((100.0, 50.0), (100.0, -50.0), 24.0))  # ends swapped
    assert f["to_line_at_gun_m"] == pytest.approx(-20.0) and f["over_at_gun"] is True
    assert f["started_s"] is None  # over at the gun and never back: no start


# -------------------------------------------------------------------------- journal
def test_journal_refuses_another_sweep_and_old_journals(tmp_path):
    out = tmp_path / "r.parquet"
    j = Journal.open(out, "aaa", resume=False, force=False)
    j.write([{"index": 3, "status": "ok", "error": None, "figures": {"x": 1.5}, "files": {}}])
    assert Journal.open(out, "aaa", resume=True, force=False).done()[3]["figures"] == {"x": 1.5}
    with pytest.raises(UserError, match="unfinished sweep; pass --resume"):
        Journal.open(out, "aaa", resume=False, force=False)
    with pytest.raises(UserError, match="journal is of another sweep"):
        Journal.open(out, "bbb", resume=True, force=False)
    assert Journal.open(out, "bbb", resume=False, force=True).done() == {}
    j.remove()
    with pytest.raises(UserError, match="no journal to resume"):
        Journal.open(out, "aaa", resume=True, force=False)


# -------------------------------------------------------------------------- command line
def _small(tmp_path: Path) -> Path:
    return _sweep(tmp_path, '''name = "small"
task = "polar"
base = "@BOATS@/sportboat.toml"
[parameters]
rig.p_m = [7.0, 7.4]
[polar]
tws_kn = [12]
twa_deg = [90]
''')


@pytest.mark.slow
def test_serial_sweep_writes_results_and_a_failing_variant_does_not_stop_it(tmp_path, capsys,
                                                                          monkeypatch):
    from yachtsim.sim.sweep import tasks

    real = tasks._polar_task

    def flaky(v, options, certificate):
        if v.index == 0:
            raise RuntimeError("solver blew up")
        return real(v, options, certificate)

    monkeypatch.setattr(tasks, "_polar_task", flaky)
    p = _small(tmp_path)
    out = tmp_path / "r.csv"
    assert main(["sweep", str(p), "--serial", "-o", str(out), "--json"]) == 1
    rep = json.loads(capsys.readouterr().out)
    assert rep["computed"] == 2 and rep["failed"] == 1
    assert rep["failures"] == [{"variant": 0, "error": "RuntimeError: solver blew up"}]
    t = read_table(out)
    assert t.columns["status"] == ["error", "ok"] and t.columns["rig.p_m"] == [7.0, 7.4]
    assert t.columns["beat_vmg_kn@12"][0] is None and t.columns["beat_vmg_kn@12"][1] > 3.0
    assert not journal_dir(out).exists()  # the journal goes once the results are written
    assert main(["sweep", str(p), "--serial", "-o", str(out)]) == 2  # never replaced silently
    assert "already exists" in capsys.readouterr().err


def test_plot_draws_a_png(tmp_path, capsys):
    t = Table({"variant": [0, 1, 2], "rig.i_m": [15.0, 16.0, 17.0],
               "status": ["ok", "ok", "error"], "gph_s_per_nm": [545.0, 538.0, None],
               "beat_vmg_kn@12": [5.6, 5.7, None]}, {"name": "rig"})
    write_table(t, tmp_path / "r.parquet")
    assert main(["sweep", "--plot", str(tmp_path / "r.parquet"), "x=rig.i", "y=gph,beat",
                 "-o", str(tmp_path / "c.png")]) == 0
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["sweep", "--plot", str(tmp_path / "r.parquet"), "x=rig.i_m", "y=nope"]) == 2
    (line,) = _errors(capsys)[-1:]
    assert "'nope': no such column" in line and "gph_s_per_nm" in line


def test_missing_dask_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["sweep", str(_small(tmp_path)), "-o", str(tmp_path / "r.csv")]) == 2
    (line,) = _errors(capsys)
    assert "needs dask.distributed" in line and "pip install" in line


def test_the_cli_parser_stays_light():
    code = ("import sys\nfrom yachtsim.cli.main import build_parser\nbuild_parser()\n"
            "print(','.join(m for m in ('dask', 'distributed', 'pyarrow') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ""
