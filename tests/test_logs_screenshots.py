"""Headless screenshots of a run recording (rerun --headless, Mesa's software Vulkan): the
boat stays in the 3-D view from the start to the end of a run that carries it 240 m away.
Skipped where no Vulkan driver is installed (CI's fresh machine); see benchmarks/screenshots.py."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rerun")
PIL = pytest.importorskip("PIL.Image")

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("yachtsim_benchmark_screenshots",
                                               ROOT / "benchmarks" / "screenshots.py")
shots = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = shots  # dataclasses look their module up there
_spec.loader.exec_module(shots)

needs_vulkan = pytest.mark.skipif(
    shots.viewer_env() is None or shots.rerun_exe() is None,
    reason="no Vulkan driver (apt-get install mesa-vulkan-drivers) or no rerun binary")


def test_without_a_vulkan_driver_the_script_says_so(monkeypatch, capsys, tmp_path) -> None:
    monkeypatch.delenv("VK_ICD_FILENAMES", raising=False)
    monkeypatch.setattr(shots, "LAVAPIPE_ICD", tmp_path / "none.json")
    assert shots.viewer_env() is None
    assert shots.main(["--out", str(tmp_path / "img")]) == 2
    assert "no Vulkan driver" in capsys.readouterr().err
    assert not (tmp_path / "img").exists()


def _boat_share(path: Path) -> float:
    """Share of light grey pixels (hull, sails; the sea and sky are blue or dark) in the middle
    of the image (the central half of its height, third of its width)."""
    img = np.asarray(PIL.open(path).convert("RGB"), float)
    h, w, _ = img.shape
    mid = img[h // 4: 3 * h // 4, w // 3: 2 * w // 3]
    grey = (mid.max(axis=2) - mid.min(axis=2) < 45.0) & (mid.mean(axis=2) > 110.0)
    return float(np.mean(grey))


@pytest.mark.slow
@needs_vulkan
def test_the_boat_stays_in_the_3d_view(tmp_path: Path) -> None:
    from yachtsim.logs.meshes import demo_boat_meshes
    from yachtsim.logs.rerun_view import save_run_rrd

    t = 0.1 * np.arange(601)
    heading = np.where(t < 30.0, 320.0, 40.0)
    track = {"t_s": t, "speed_kn": 7.8 + 0 * t, "heading_deg": heading,
             "heel_deg": np.where(t < 30.0, -20.0, 20.0), "twa_deg": np.where(t < 30, 40., -40.),
             "awa_deg": np.where(t < 30, 25., -25.), "tws_kn": 12 + 0 * t, "aws_kn": 18 + 0 * t,
             "north_m": np.cumsum(4.0 * np.cos(np.radians(heading))) * 0.1,
             "east_m": np.cumsum(4.0 * np.sin(np.radians(heading))) * 0.1,
             "parts.main": np.where(t < 30, 0.1, -0.1)}
    rrd = save_run_rrd(tmp_path / "run.rrd", {"boat": track}, meshes={"boat": demo_boat_meshes()})
    plan = [shots.Shot("start.png", 0.0, "3-D"), shots.Shot("end.png", 60.0, "3-D"),
            shots.Shot("layout.png", 30.0)]
    with shots.headless_viewer("1200x800") as client:
        files = shots.shoot(client, rrd, plan, tmp_path, settle_s=0.5)
    start, end = _boat_share(files[0]), _boat_share(files[1])
    # the 12 m boat with its sails fills a good part of the middle of the view at both ends
    # of the run, 240 m apart (seen 2026-12 at 8.6 % and 12.2 %); a camera fixed in the world
    # would see an empty sea at 60 s
    assert start > 0.03 and end > 0.03, (start, end)
    assert 1 / 3 < start / end < 3, (start, end)
    assert PIL.open(files[2]).size == (1200, 800)
