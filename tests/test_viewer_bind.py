"""A spawned rerun viewer listens on 127.0.0.1 only (issue 21 item 15), unless asked."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from yachtsim.logs import rerun_view as rv


def test_viewer_command_binds_to_localhost(monkeypatch):
    monkeypatch.delenv(rv.VIEWER_BIND_ENV, raising=False)
    cmd = rv.viewer_command("rerun", 9876)
    assert cmd[cmd.index("--bind") + 1] == "127.0.0.1"
    assert cmd[cmd.index("--port") + 1] == "9876"
    monkeypatch.setenv(rv.VIEWER_BIND_ENV, "0.0.0.0")  # asked for: the whole network
    cmd = rv.viewer_command("rerun", 9876)
    assert cmd[cmd.index("--bind") + 1] == "0.0.0.0"


def test_spawn_starts_that_command_without_a_shell(monkeypatch):
    calls = []

    class FakePopen:
        def __init__(self, argv, **kw):
            calls.append((argv, kw))

    ports = iter([False, True])
    monkeypatch.setattr(rv, "_port_open", lambda port: next(ports))
    monkeypatch.setattr(subprocess, "Popen", FakePopen)
    monkeypatch.delenv(rv.VIEWER_BIND_ENV, raising=False)
    assert rv._start_viewer(None, wait_s=1.0)
    (argv, kw), = calls
    assert isinstance(argv, list) and "--bind" in argv and "127.0.0.1" in argv
    assert not kw.get("shell")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(port: int) -> set[str]:
    """Local addresses listening on ``port`` (Linux /proc/net/tcp, hex little-endian IPv4)."""
    out = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        addr, p = local.split(":")
        if int(p, 16) == port and state == "0A":
            out.add(".".join(str(int(addr[i:i + 2], 16)) for i in (6, 4, 2, 0)))
    return out


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc/net/tcp")
def test_real_viewer_listens_on_localhost_only(monkeypatch):
    exe = Path(sys.executable).with_name("rerun")
    path = str(exe) if exe.exists() else shutil.which("rerun")
    if path is None:
        pytest.skip("no rerun viewer binary")
    monkeypatch.delenv(rv.VIEWER_BIND_ENV, raising=False)
    port = _free_port()
    proc = subprocess.Popen(rv.viewer_command(path, port) + ["--headless"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env={**os.environ, "RERUN_APP_ONLY": "true"},
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and not _listening(port):
            if proc.poll() is not None:
                pytest.skip("the viewer cannot run here (headless)")
            time.sleep(0.2)
        assert _listening(port) == {"127.0.0.1"}
    finally:
        import signal

        for sig in (signal.SIGTERM, signal.SIGKILL):  # the whole group: pip's `rerun` is a wrapper
            try:
                os.killpg(proc.pid, sig)
                proc.wait(timeout=10)
                break
            except ProcessLookupError:
                break
            except subprocess.TimeoutExpired:
                continue
