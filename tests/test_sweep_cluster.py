"""Sweeps on Dask (loopback only, 2 workers at most): a LocalCluster sweep equals the same
variants run in this process bit for bit, so does a sweep on a `dask scheduler` and
`dask worker` started here, a failing variant is recorded while the rest finish, and an
interrupted or killed sweep resumes without recomputing what its journal holds."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from yachtsim.sim.sweep import build_variants, load_sweep  # noqa: E402
from yachtsim.sim.sweep.engine import open_engine, run_sweep  # noqa: E402
from yachtsim.sim.sweep.journal import journal_dir  # noqa: E402
from yachtsim.sim.sweep.tasks import polar_figures  # noqa: E402

from yachtsim.cli.main import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BOATS = ROOT / "scenarios" / "boats"
pytestmark = pytest.mark.slow

# 12 polar variants of the sportboat: one TWS, one TWA (plus the beat and run): ~0.5 s each
SWEEP = f'''name = "twelve"
task = "polar"
base = "{BOATS / 'sportboat.toml'}"
[parameters]
rig.p_m = [6.8, 7.0, 7.2, 7.4]
"rig.e_m" = [2.4, 2.6, 2.8]
[polar]
tws_kn = [12]
twa_deg = [90]
'''


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("sweep") / "twelve.toml"
    p.write_text(SWEEP)
    return p


@pytest.fixture(scope="module")
def serial_csv(sweep_file) -> bytes:
    """The reference: the 12 variants run in this process, without Dask."""
    out = sweep_file.parent / "serial.csv"
    assert main(["sweep", str(sweep_file), "--serial", "-o", str(out)]) == 0
    return out.read_bytes()


@pytest.fixture(scope="module")
def cluster():
    """One 2-worker LocalCluster for the library-level tests."""
    with open_engine(workers=2) as eng:
        yield eng


def test_local_cluster_equals_serial_bit_for_bit(sweep_file, serial_csv, cluster, tmp_path):
    from yachtsim.sim.sweep.results import read_table
    from yachtsim.sim.sweep.runner import execute
    from yachtsim.vpp.grids import solve_polar

    spec = load_sweep(sweep_file)
    variants = build_variants(spec)
    out = tmp_path / "cluster.csv"
    r = execute(spec, variants, out, cluster, chunk=2)
    assert cluster.kind == "local" and cluster.workers == 2 and cluster.dashboard
    assert r.computed == 12 and not r.failed
    assert out.read_bytes() == serial_csv  # every float, every byte
    # and the rows are the polars themselves: variant 5 solved here directly
    direct = polar_figures(solve_polar(variants[5].boat, [12.0], [90.0]))
    row = read_table(out).rows()[5]
    assert row["rig.p_m"] == 7.0 and row["rig.e_m"] == 2.8
    for k in ("beat_vmg_kn@12", "run_vmg_kn@12", "speed_kn@12/90", "beat_angle_deg@12"):
        assert row[k] == direct[k]


def test_a_failing_variant_is_recorded_and_the_rest_finish(sweep_file, cluster):
    import dataclasses

    variants = build_variants(load_sweep(sweep_file))[:4]
    broken = dataclasses.replace(variants[1], boat=dataclasses.replace(variants[1].boat,
                                                                       rig=None))
    variants[1] = broken  # goes to a worker, fails in the force model
    out = run_sweep(cluster, "polar", {"tws_kn": [12.0], "twa_deg": [90.0], "mode": "orc"},
                    variants, {}, chunk=2)
    assert [out[i]["status"] for i in range(4)] == ["ok", "error", "ok", "ok"]
    assert "rig" in out[1]["error"] and out[1]["figures"] == {}
    assert out[0]["figures"]["beat_vmg_kn@12"] > 3.0 and out[3]["figures"]["run_vmg_kn@12"] > 3


def test_external_scheduler_and_worker_give_the_same_table(tmp_path, capsys):
    dask = shutil.which("dask") or str(Path(sys.executable).with_name("dask"))
    if not Path(dask).exists():
        pytest.skip("no dask command")
    info = tmp_path / "scheduler.json"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(info)], env=_env(), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True))
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert info.exists(), "the scheduler did not start"
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(subprocess.Popen(
            [dask, "worker", address, "--nworkers", "1", "--nthreads", "2", "--host",
             "127.0.0.1", "--no-dashboard"], env=_env(), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True))
        four = tmp_path / "four.toml"  # 4 of the 12 variants, to keep it short
        four.write_text(SWEEP.replace("[6.8, 7.0, 7.2, 7.4]", "[6.8, 7.4]").replace(
            "[2.4, 2.6, 2.8]", "[2.4, 2.8]"))
        assert main(["sweep", str(four), "--serial", "-o", str(tmp_path / "serial.csv")]) == 0
        capsys.readouterr()
        out = tmp_path / "remote.csv"
        assert main(["sweep", str(four), "--scheduler", address, "-o", str(out),
                     "--json"]) == 0
        rep = json.loads(capsys.readouterr().out)
        assert rep["engine"]["kind"] == "scheduler" and rep["engine"]["workers"] == 2
        assert out.read_bytes() == (tmp_path / "serial.csv").read_bytes()
    finally:
        for p in reversed(procs):
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)


def test_unreachable_scheduler_is_one_line(sweep_file, tmp_path, capsys, monkeypatch):
    import socket

    from yachtsim.sim.sweep import engine

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT_S", 1.0)
    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rc = main(["sweep", str(sweep_file), "--scheduler", f"tcp://127.0.0.1:{port}", "-o",
               str(tmp_path / "r.csv")])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert rc == 2 and len(err) == 1 and "cannot connect" in err[0] and "Traceback" not in err[0]


def _chunks(folder: Path) -> dict[str, set[int]]:
    out = {}
    for p in folder.glob("v*.json"):
        out[p.name] = {o["index"] for o in json.loads(p.read_text())["outcomes"]}
    return out


def _start_and_stop(argv: list[str], journal: Path, at_least: int, sig: int) -> int:
    """Run the CLI in its own process group; send ``sig`` to the group once the journal holds
    ``at_least`` chunks. Returns the exit status."""
    proc = subprocess.Popen([sys.executable, "-m", "yachtsim", *argv], env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if journal.is_dir() and len(list(journal.glob("v*.json"))) >= at_least:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.communicate()
        os.killpg(proc.pid, sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    if sig == signal.SIGTERM:
        assert "--resume" in err and "Traceback" not in err, err
    return proc.returncode


def test_resume_after_a_kill_recomputes_nothing_done(sweep_file, serial_csv, tmp_path, capsys):
    out = tmp_path / "r.csv"
    journal = journal_dir(out)
    base = ["sweep", str(sweep_file), "-o", str(out), "--chunk", "1"]
    # 1. SIGTERM: a clean stop, the journal kept, exit 128 + 15
    assert _start_and_stop(base + ["--serial"], journal, 2, signal.SIGTERM) == 143
    first = _chunks(journal)
    assert len(first) >= 2 and not out.exists()
    # 2. resumed, then killed outright (the process group, cluster included)
    _start_and_stop(base + ["--workers", "2", "--resume"], journal, len(first) + 2,
                    signal.SIGKILL)
    second = _chunks(journal)
    assert all(second[name] == idx for name, idx in first.items())  # kept as they were
    new = set().union(*(idx for name, idx in second.items() if name not in first))
    assert len(second) >= len(first) + 2 and not new & set().union(*first.values())
    done = set().union(*second.values())
    assert len(done) < 12 and not out.exists()
    # 3. resumed to the end: only what the journal lacks is computed
    assert main([*base, "--serial", "--resume", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["from_journal"] == len(done) and rep["computed"] == 12 - len(done)
    assert out.read_bytes() == serial_csv
    assert not journal.exists()
