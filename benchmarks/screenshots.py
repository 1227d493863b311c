"""Render the documentation screenshots of the rerun views headlessly (no window, no GPU).

    python benchmarks/screenshots.py [--out docs/img] [--size 1600x1000] [--keep DIR]

Runs the shipped tack (``yachtsim run tack --rerun``) and the YD-41 polar
(``yachtsim polar --rerun``), starts rerun's own viewer with ``--headless`` bound to
127.0.0.1 on a free port, opens each recording with ``rerun.experimental.ViewerClient``,
moves the time cursor (``set_time``) and saves screenshots of the whole layout and of single
views (``save_screenshot``). Prints each file with the time it shows.

Needs a Vulkan driver. Without a GPU, Mesa's software one (Debian: ``apt-get install
mesa-vulkan-drivers``); the script then sets ``WGPU_BACKEND=vulkan`` and
``VK_ICD_FILENAMES`` to lavapipe's ICD. Exits 2 with a one-line message when there is none.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
LAVAPIPE_ICD = Path("/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")



@dataclass(frozen=True)
class Shot:
    file: str
    t_s: float | None = None  # time cursor (sim_time); None: leave it
    view: str | None = None  # a view's name (prefix); None: the whole layout
    tab: str | None = None  # bring this tab (container name) to the front first
    maximize: bool = False  # the view fills the viewer (a larger picture of it)


TACK_SHOTS: tuple[Shot, ...] = (
    Shot("tack-0s.png", 0.0),
    Shot("tack-34s-mid-tack.png", 34.0),
    Shot("tack-60s-after.png", 60.0),
    Shot("boat-3d-0s.png", 0.0, "3-D", maximize=True),
    Shot("boat-3d-34s.png", 34.0, "3-D", maximize=True),
    Shot("boat-3d-60s.png", 60.0, "3-D", maximize=True),
    Shot("tactical-120s.png", 120.0, "Tactical", maximize=True),
    Shot("forces-40s.png", 40.0, tab="Forces"),
)
POLAR_SHOTS: tuple[Shot, ...] = (Shot("polar.png"),)


def viewer_env() -> dict[str, str] | None:
    """The environment for a headless viewer, or None when no Vulkan driver is found."""
    env = dict(os.environ)
    if "VK_ICD_FILENAMES" in env and Path(env["VK_ICD_FILENAMES"]).is_file():
        return env
    if LAVAPIPE_ICD.is_file():
        env.update(WGPU_BACKEND="vulkan", VK_ICD_FILENAMES=str(LAVAPIPE_ICD))
        return env
    return None


def rerun_exe() -> str | None:
    exe = Path(sys.executable).with_name("rerun")
    if exe.exists():
        return str(exe)
    from shutil import which

    return which("rerun")


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


@contextlib.contextmanager
def headless_viewer(size: str = "1600x1000", timeout_s: float = 30.0) -> Iterator[Any]:
    """A ``rerun --headless --bind 127.0.0.1`` viewer on a free port and a client for it;
    the viewer is stopped (by its pid) on exit."""
    from rerun.experimental import ViewerClient

    env = viewer_env()
    exe = rerun_exe()
    if env is None or exe is None:
        raise RuntimeError("no Vulkan driver (install mesa-vulkan-drivers) or no rerun binary")
    port = _free_port()
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen([exe, "--headless", "--bind", "127.0.0.1", "--port", str(port),
                             "--window-size", size, "--hide-welcome-screen"],
                            env=env, stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)  # the pip `rerun` is a wrapper: stop its group
    try:
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    log.seek(0)
                    tail = log.read().decode(errors="replace")[-400:]
                    raise RuntimeError(f"the headless viewer did not start: {tail}") from None
                time.sleep(0.2)
        yield ViewerClient(f"rerun+http://127.0.0.1:{port}/proxy")
    finally:
        stop_process_group(proc)
        log.close()


def stop_process_group(proc: subprocess.Popen[Any]) -> None:
    """Stop a process started with ``start_new_session=True`` and everything it started (the
    viewer binary under pip's ``rerun`` wrapper would otherwise outlive it)."""
    import signal

    for sig, wait_s in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        try:
            proc.wait(wait_s)
            break
        except subprocess.TimeoutExpired:
            continue


def show_tab(client: Any, name: str) -> None:
    """Bring the tab (a container named ``name``) to the front of its tab container."""
    bp = client.get_blueprint().blueprint
    target = next((k.lstrip("/") for k, v in bp.items()
                   if v.get("ContainerBlueprint", {}).get("display_name") == name), None)
    if target is None:
        raise RuntimeError(f"no tab named {name!r}")
    for v in bp.values():
        cb = v.get("ContainerBlueprint", {})
        if cb.get("container_kind") == "Tabs" and target in cb.get("contents", []):
            cb["active_tab"] = target
    client.set_blueprint(bp, of="recording")


def maximize(client: Any, view_id: Any) -> None:
    """Let one view fill the viewer (None: back to the layout)."""
    bp = client.get_blueprint().blueprint
    vp = bp.setdefault("/viewport", {}).setdefault("ViewportBlueprint", {})
    if view_id is None:
        vp.pop("maximized", None)
    else:
        vp["maximized"] = str(view_id)
    client.set_blueprint(bp, of="recording")


def shoot(client: Any, rrd: Path, shots: Sequence[Shot], out: Path,
          settle_s: float = 1.0) -> list[Path]:
    """Open ``rrd`` and save each shot (time cursor, view or whole layout) under ``out``."""
    client.open(str(rrd))
    time.sleep(3.0)  # the viewer's start-up notice fades, tiles and meshes upload
    written = []
    for shot in shots:
        if shot.tab is not None:
            show_tab(client, shot.tab)
        if shot.t_s is not None:
            client.set_time("sim_time", duration=float(shot.t_s), play_state="paused")
        time.sleep(settle_s)
        vid = None
        if shot.view is not None:
            views = {v.name: v.view_id for v in client.get_state().views}
            vid = next((i for n, i in views.items() if n.startswith(shot.view)), None)
            if vid is None:
                raise RuntimeError(f"{rrd}: no view named {shot.view}...; views: "
                                   f"{sorted(views)}")
            if shot.maximize:
                maximize(client, vid)
                time.sleep(settle_s)
        path = (out / shot.file).resolve()
        client.save_screenshot(str(path), vid)
        if shot.maximize:
            maximize(client, None)
        written.append(path)
    client.close("all")
    return written


def make_recordings(work: Path) -> tuple[Path, Path]:
    """The shipped tack and the YD-41 polar as .rrd files in ``work``."""
    from yachtsim.cli.main import main

    tack, polar = work / "tack.rrd", work / "polar.rrd"
    for argv in (["run", str(ROOT / "scenarios" / "tack.toml"), "--no-log", "--rerun", str(tack),
                  "--force"],
                 ["polar", str(ROOT / "scenarios" / "boats" / "yd41.toml"), "--rerun",
                  str(polar), "--force", "--json"]):
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
            if main(argv) not in (0, 1):
                raise RuntimeError(f"yachtsim {' '.join(argv)} failed")
    return tack, polar


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--size", default="1600x1000", help="viewer size in points, WxH")
    ap.add_argument("--keep", metavar="DIR", help="keep the .rrd files in DIR")
    args = ap.parse_args(argv)
    if viewer_env() is None or rerun_exe() is None:
        print("screenshots: no Vulkan driver (apt-get install mesa-vulkan-drivers) or no rerun "
              "binary; nothing rendered", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(args.keep) if args.keep else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        tack, polar = make_recordings(work)
        print(f"recordings in {time.perf_counter() - t0:.1f} s")
        with headless_viewer(args.size) as client:
            for rrd, shots in ((tack, TACK_SHOTS), (polar, POLAR_SHOTS)):
                t1 = time.perf_counter()
                for shot, path in zip(shots, shoot(client, rrd, shots, out), strict=True):
                    what = shot.view or (f"layout, {shot.tab} tab" if shot.tab else "layout")
                    when = f"t = {shot.t_s:g} s" if shot.t_s is not None else ""
                    print(f"{path}  {what} {when}".rstrip())
                print(f"  {rrd.name}: {time.perf_counter() - t1:.1f} s")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    raise SystemExit(main())
