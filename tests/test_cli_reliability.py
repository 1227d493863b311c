"""The CLI's error paths and the pieces of issues 12 and 21 around them: shipped things by
name, help texts and misspellings, outputs that cannot be written, outputs that would replace
inputs, default names, signals and the recovery of a killed run's log."""

from __future__ import annotations

import ast
import errno
import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from yachtsim.cli.main import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"
HULL = ROOT / "scenarios" / "hulls" / "orc40.off"
POSIX = sys.platform != "win32"


def _run(argv, capsys) -> tuple[int, str, str]:
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:
        rc = exc.code if isinstance(exc.code, int) else 2
    out, err = capsys.readouterr()
    return rc, out, err


def _short_scenario(folder: Path, name: str = "scn.toml", duration: float = 6.0) -> Path:
    text = (ROOT / "scenarios" / "tack.toml").read_text()
    text = text.replace('boat = "boats/yd41.toml"', f'boat = "{YD41.as_posix()}"')
    text = text.replace("duration_s = 120.0", f"duration_s = {duration}")
    text = text.replace("t_s = 30.0", "t_s = 2.0")
    f = folder / name
    f.write_text(text)
    return f


# ------------------------------------------------------------------ shipped things by name
def test_shipped_boats_and_scenarios_are_listed(capsys):
    rc, out, _ = _run(["scenarios"], capsys)
    assert rc == 0
    assert "tack " in out and "steady on the beat, autopilot tack at t = 30 s" in out
    assert "paper/5-zigzag" in out
    rc, out, _ = _run(["boats", "--json"], capsys)
    names = {b["name"] for b in json.loads(out)["boats"]}
    assert {"yd41", "orc40", "sportboat", "orc40-offsets"} <= names


def test_a_name_stands_for_a_shipped_file_and_a_path_wins(tmp_path, capsys, monkeypatch):
    from yachtsim.cli.shipped import boat_arg, scenario_arg

    assert Path(scenario_arg("tack")) == ROOT / "scenarios" / "tack.toml"
    assert Path(scenario_arg("5-zigzag")) == ROOT / "scenarios" / "paper" / "5-zigzag.toml"
    assert Path(boat_arg("yd41")) == YD41
    monkeypatch.chdir(tmp_path)
    (tmp_path / "yd41").write_text("not a boat\n")  # a file of that name wins
    assert boat_arg("yd41") == "yd41"
    rc, out, _ = _run(["boat", "check", "orc40"], capsys)
    assert rc == 0 and "ORC-40" in out
    rc, _, err = _run(["polar", "yd42"], capsys)
    assert rc == 2 and "'yd42': no such boat file or shipped boat; did you mean 'yd41'?" in err
    rc, _, err = _run(["run", "tak"], capsys)
    assert rc == 2 and "did you mean 'tack'?" in err


def test_every_boat_and_scenario_argument_takes_a_shipped_name():
    """`yachtsim live start-yd41` as `yachtsim run tack`: every command's BOAT / SCENARIO
    argument (positional or an option named --boat) goes through the shipped-name type."""
    import argparse

    from yachtsim.cli.main import build_parser
    from yachtsim.cli.shipped import boat_arg, scenario_arg

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    wrong, seen = [], set()

    def walk(name: str, parser: argparse.ArgumentParser) -> None:
        for a in parser._actions:
            if isinstance(a, argparse._SubParsersAction):
                for n, p in a.choices.items():
                    walk(f"{name} {n}", p)
            elif a.dest in ("scenario", "boat"):
                seen.add(name)
                if a.type is not (scenario_arg if a.dest == "scenario" else boat_arg):
                    wrong.append(f"{name} {a.dest}")

    for n, p in sub.choices.items():
        walk(n, p)
    assert not wrong, wrong
    assert {"run", "live", "polar", "certificate", "replay"} <= seen


# ------------------------------------------------------------------ help and misspellings
def test_misspelled_option_shows_the_commands_usage_and_the_closest_option(capsys):
    rc, _, err = _run(["run", "tack", "--realtme", "1"], capsys)
    assert rc == 2
    assert err.startswith("usage: yachtsim run ")
    assert "yachtsim run: error: unknown option --realtme; did you mean --realtime?" in err
    rc, _, err = _run(["polr", "yd41"], capsys)
    assert rc == 2 and "unknown command 'polr'; did you mean 'polar'?" in err


def test_help_texts():
    p = build_parser()
    sub = next(a for a in p._actions if a.dest == "command").choices
    helps = {c: {o: a.help or "" for a in sub[c]._actions for o in a.option_strings}
             for c in ("polar", "certificate", "hydrostatics")}
    assert "comma-separated" in helps["polar"]["--tws-kn"]
    assert "comma-separated" in helps["polar"]["--twa-deg"]
    assert "comma-separated" in helps["polar"]["--vmc"]
    assert "balanced" in helps["certificate"]["--mode"]
    assert "stations per ORC station spacing" in helps["hydrostatics"]["--station-density"]
    assert "deprecated" in helps["hydrostatics"]["--density"]


def test_density_is_a_deprecated_alias(tmp_path, capsys):
    rc, out, err = _run(["hydrostatics", "--generate", YD41, "-o", tmp_path / "a.off",
                         "--density", "2"], capsys)
    assert rc == 0 and "--density is deprecated" in err and "use --station-density" in err
    rc, out, err = _run(["hydrostatics", "--generate", YD41, "-o", tmp_path / "b.off",
                         "--station-density", "2"], capsys)
    assert rc == 0 and "warning" not in err
    assert (tmp_path / "a.off").read_bytes() == (tmp_path / "b.off").read_bytes()
    rc, _, err = _run(["hydrostatics", "--generate", YD41, "-o", tmp_path / "c.off",
                       "--station-density", "9"], capsys)
    assert rc == 2 and "--station-density = 9: must be 1..8" in err


def test_an_angle_that_looks_like_radians_warns(capsys):
    rc, _, err = _run(["forces", YD41, "--tws-kn", "12", "--twa-deg", "0.78", "--speed-kn",
                       "6", "--heel-deg", "20"], capsys)
    assert rc == 0
    assert "yachtsim: warning: --twa-deg = 0.78: every angle is below 3.2, which looks like " \
        "radians" in err
    rc, _, err = _run(["forces", YD41, "--tws-kn", "12", "--twa-deg", "45", "--speed-kn",
                       "6", "--heel-deg", "20"], capsys)
    assert "radians" not in err


def test_list_options_refuse_non_finite_and_empty_items(capsys):
    for bad in ("nan", "inf", "8,,12", "1e400"):
        rc, _, err = _run(["polar", YD41, "--tws-kn", bad], capsys)
        assert rc == 2 and "argument --tws-kn" in err, bad


# ------------------------------------------------------------------ outputs that cannot be written
def test_outputs_into_a_file_or_a_missing_folder(tmp_path, capsys):
    (tmp_path / "afile").write_text("x")
    for argv in (["certificate", YD41, "-o", tmp_path / "afile" / "c.txt"],
                 ["hydrostatics", "--generate", YD41, "-o", tmp_path / "afile" / "h.off"],
                 ["polar", YD41, "-o", tmp_path / "nope" / "p.json"]):
        rc, _, err = _run(argv, capsys)
        assert rc == 2, argv
        line = err.strip()
        assert "\n" not in line and ("is a file, not a folder" in line
                                     or "does not exist" in line), line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_a_full_disk_is_one_line_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage(1 << 30, 1 << 30, 1000))
    from yachtsim.logs.mcap_writer import write_run

    t = np.arange(0.0, 5.0, 0.5)
    src = tmp_path / "in.mcap"
    monkeypatch.undo()
    write_run(src, {"boat": {"t_s": t, "north_m": t, "east_m": 0 * t, "heading_deg": 0 * t}})
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage(1 << 30, 1 << 30, 1000))
    for argv in (["view", src, "--rerun", tmp_path / "v.rrd"],
                 ["replay", ROOT / "tests" / "data" / "tallinn-2024-05-15-excerpt.csv", "-o",
                  tmp_path / "r.mcap"]):
        rc, _, err = _run(argv, capsys)
        assert rc == 2, err
        assert "not written: no space left on the device" in err.strip() and \
            "\n" not in err.strip(), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.mcap"]


@pytest.mark.slow
def test_run_on_a_full_disk_keeps_no_partial_log(tmp_path, capsys, monkeypatch):
    import shutil
    from collections import namedtuple

    usage = namedtuple("usage", "total used free")
    real = shutil.disk_usage
    calls = {"n": 0}

    def filling(path):  # room when the log is opened, full at its first flush
        calls["n"] += 1
        return real(path) if calls["n"] < 2 else usage(1 << 30, 1 << 30, 1000)

    scn = _short_scenario(tmp_path, duration=3.0)
    monkeypatch.setattr(shutil, "disk_usage", filling)
    rc, _, err = _run(["run", scn, "-o", tmp_path / "out.mcap"], capsys)
    assert rc == 2
    assert err.strip() == f"yachtsim: error: {tmp_path / 'out.mcap'}: not written: no space " \
        f"left on the device of {tmp_path}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scn.toml"]


def test_a_folder_of_outputs_on_a_read_only_file_system_is_one_line(tmp_path, capsys,
                                                                     monkeypatch):
    """runs/ of `run` and `sweep`, a sweep's journal folder: the folder cannot be made (root
    ignores file modes, so a read-only file system is what a test can stand for)."""
    scn = _short_scenario(tmp_path)
    monkeypatch.chdir(tmp_path)

    def read_only(self, *args, **kw):
        raise OSError(errno.EROFS, "Read-only file system", str(self))

    monkeypatch.setattr(Path, "mkdir", read_only)
    rc, _, err = _run(["run", scn], capsys)
    assert rc == 2 and err.strip() == "yachtsim: error: runs: not written: . is on a " \
        "read-only file system"
    rc, _, err = _run(["sweep", "rig-height"], capsys)
    assert rc == 2 and err.strip() == "yachtsim: error: runs: not written: . is on a " \
        "read-only file system"
    rc, _, err = _run(["sweep", "rig-height", "-o", "s.csv", "--serial"], capsys)
    assert rc == 2 and err.strip() == "yachtsim: error: s.csv.journal: not written: . is on " \
        "a read-only file system"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scn.toml"]


# ------------------------------------------------------------------ outputs replacing inputs
def test_generate_never_replaces_the_boat_it_reads(tmp_path, capsys):
    boat = tmp_path / "boat.off"  # a boat file (TOML) with an offsets file's suffix
    boat.write_text(YD41.read_text())
    before = boat.read_bytes()
    rc, _, err = _run(["hydrostatics", "--generate", boat, "-o", boat, "--force"], capsys)
    assert rc == 2 and "is an input of this command" in err
    assert boat.read_bytes() == before


@pytest.mark.slow
def test_run_never_replaces_its_prescribed_log(tmp_path, capsys):
    from yachtsim.forces.boat.load import dumps_toml
    from yachtsim.logs.mcap_writer import write_run

    t = np.arange(0.0, 10.0, 0.5)
    log = write_run(tmp_path / "rudder.mcap", {"boat": {"t_s": t, "rudder_deg": 0 * t + 1,
                                                        "north_m": t, "east_m": 0 * t}})
    before = log.read_bytes()
    scn = _short_scenario(tmp_path)
    d = tomllib.loads(scn.read_text())
    d["controller"] = "prescribed"
    d["prescribed"] = {"log": "rudder.mcap"}
    scn.write_text(dumps_toml(d))
    rc, _, err = _run(["run", scn, "-o", log, "--force"], capsys)
    assert rc == 2 and "would overwrite the input file" in err
    assert log.read_bytes() == before


# ------------------------------------------------------------------ names, views, spawn
@pytest.mark.slow
def test_default_names_never_collide(tmp_path, capsys, monkeypatch):
    from yachtsim.cli import run as run_cmd

    monkeypatch.chdir(tmp_path)
    scn = _short_scenario(tmp_path, duration=3.0)
    monkeypatch.setattr(run_cmd, "_default_log_path",
                        lambda name: (Path("runs").mkdir(exist_ok=True), Path("runs/x.mcap"))[1])
    for _ in range(2):  # the second finds the name taken when it finishes
        assert _run(["run", scn], capsys)[0] in (0, 1)
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == ["x-1.mcap", "x.mcap"]


@pytest.mark.slow
def test_spawn_without_a_display_says_it_was_skipped(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    scn = _short_scenario(tmp_path, duration=3.0)
    rc, _, err = _run(["run", scn, "--no-log", "--spawn"], capsys)
    assert rc in (0, 1)
    assert "--spawn: no display" in err and "the live viewer was skipped" in err


def test_view_after_run_rerun_says_where_the_recording_is(tmp_path, capsys, monkeypatch):
    from yachtsim.logs.mcap_writer import write_run

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    t = np.arange(0.0, 5.0, 0.5)
    mc = write_run(tmp_path / "run.mcap", {"boat": {"t_s": t, "north_m": t, "east_m": 0 * t,
                                                    "heading_deg": 0 * t}})
    (tmp_path / "run.rrd").write_bytes(b"RRF2 from yachtsim run --rerun")
    rc, out, err = _run(["view", mc], capsys)
    assert rc == 0 and not err
    assert out.strip() == f"{mc}: a rerun recording is already there: {tmp_path / 'run.rrd'} " \
        f"(open it with `rerun {tmp_path / 'run.rrd'}`; --force writes it again, --rerun " \
        "OUT.rrd elsewhere)"


# ------------------------------------------------------------------ signals and recovery
def _start_run(folder: Path, duration: float = 600.0) -> tuple[subprocess.Popen, Path]:
    scn = _short_scenario(folder, duration=duration)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-c", "import sys; from yachtsim.cli.main import main; "
           "sys.exit(main())", "run", str(scn), "-o", str(folder / "out.mcap")]
    proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    return proc, folder / "out.mcap"


def _wait_for_part(folder: Path, proc: subprocess.Popen, size: int) -> Path:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        parts = [p for p in folder.iterdir() if p.name.endswith(".part")]
        if parts and parts[0].stat().st_size >= size:
            return parts[0]
        if proc.poll() is not None:
            pytest.fail(f"the run ended early: {proc.communicate()}")
        time.sleep(0.2)
    proc.kill()
    pytest.fail("no partial log appeared")


@pytest.mark.slow
@pytest.mark.skipif(not POSIX, reason="POSIX signals")
@pytest.mark.parametrize("sig", ["SIGTERM"])
def test_sigterm_is_handled_like_ctrl_c(tmp_path, sig):
    from yachtsim.logs.mcap_reader import read_run
    from yachtsim.logs.outputs import mcap_complete

    proc, out = _start_run(tmp_path)
    _wait_for_part(tmp_path, proc, 1)
    time.sleep(3.0)  # into the simulation (a signal before it removes the empty log)
    proc.send_signal(getattr(signal, sig))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + getattr(signal, sig)
    assert "Traceback" not in err
    assert f"yachtsim: log {out} holds the run up to t = " in err
    assert mcap_complete(out)
    run = read_run(out)
    assert run.complete and "interrupted" in run.metadata
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")]


@pytest.mark.slow
@pytest.mark.skipif(not POSIX, reason="POSIX signals")
def test_sigkill_leaves_a_part_that_recover_turns_into_a_log(tmp_path, capsys):
    from mcap.reader import make_reader
    from yachtsim.logs.outputs import mcap_complete

    proc, out = _start_run(tmp_path)
    part = _wait_for_part(tmp_path, proc, 250_000)  # the meshes' chunks and state chunks
    proc.kill()
    proc.communicate(timeout=60)
    assert not out.exists()
    before = part.read_bytes()
    with pytest.raises(Exception), open(part, "rb") as fh:  # noqa: B017 - any error
        list(make_reader(fh).iter_messages())  # the mcap library's indexed reader fails
    rc, text, err = _run(["recover", part], capsys)
    assert rc == 0 and text.startswith(f"wrote {out}: ")
    assert mcap_complete(out) and part.read_bytes() == before
    with open(out, "rb") as fh:
        assert sum(1 for _ in make_reader(fh).iter_messages()) > 100
    # the next run in that folder says where the partial data is
    scn = _short_scenario(tmp_path, "next.toml", duration=2.0)
    scn.write_text(scn.read_text().replace("t_s = 2.0", "t_s = 1.0"))
    rc, _, err = _run(["run", scn, "-o", tmp_path / "next.mcap"], capsys)
    assert f"yachtsim: note: {part}: a partial log left by a run that was killed" in err
    assert "yachtsim recover" in err


def test_recover_refuses_what_is_not_an_mcap(tmp_path, capsys):
    bad = tmp_path / ".x.mcap.1.ab.part"
    bad.write_bytes(b"\x89MCAP0\r\n")
    rc, _, err = _run(["recover", bad], capsys)
    assert rc == 2 and "no complete message to recover" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == [bad.name]


# ------------------------------------------------------------------ platforms
def test_readme_states_the_python_versions_of_pyproject():
    req = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["requires-python"]
    readme = (ROOT / "README.md").read_text()
    assert f'`requires-python = "{req}"`' in readme
    assert "## Platforms" in readme


@pytest.mark.slow
def test_no_shell_outs():
    """Paths through pathlib, no shell: no os.system / os.popen / shell=True in the package."""
    bad = []
    for base in ("forces", "vpp", "sim", "logs", "scenarios", "yachtsim"):
        for f in (ROOT / base).rglob("*.py"):
            tree = ast.parse(f.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                if isinstance(node, ast.Attribute) and node.attr in ("system", "popen") and \
                        getattr(node.value, "id", "") == "os":
                    bad.append(f"{f.name}:{node.lineno}")
                if isinstance(node, ast.keyword) and node.arg == "shell" and \
                        getattr(node.value, "value", False) is True:
                    bad.append(f"{f.name}:{node.lineno}")
    assert not bad, bad


def test_errno_messages_of_the_writer():
    from yachtsim.files import _why_not_written

    p = Path("/x/out.json")
    assert "read-only file system" in _why_not_written(p, OSError(errno.EROFS, "ro"))
    assert "no permission" in _why_not_written(p, OSError(errno.EACCES, "denied"))
    assert "no space left" in _why_not_written(p, OSError(errno.EDQUOT, "quota"))
