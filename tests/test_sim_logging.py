"""The run log of `yachtsim run`: the real hull mesh and trimmed sails in the MCAP scene and
the rerun recording, the state channels read back, the rudder and sails moving as parts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_run_log_has_boat_meshes_and_moving_parts(tmp_path, capsys):
    scn = tmp_path / "short.toml"
    text = (ROOT / "scenarios" / "tack.toml").read_text()
    scn.write_text(text.replace('"boats/', f'"{ROOT}/scenarios/boats/'))
    out = tmp_path / "run.mcap"
    rrd = tmp_path / "run.rrd"
    rc = main(["run", str(scn), "-o", str(out), "--rerun", str(rrd), "--json"])
    capsys.readouterr()
    assert rc in (0, 1) and out.exists() and rrd.exists()
    from yachtsim.logs.mcap_reader import read_run

    d = read_run(out)
    meshes = {m.name: m for m in d.meshes["boat"]}
    assert {"hull", "keel", "rudder", "main", "jib"} <= set(meshes)
    hull = meshes["hull"].vertices
    # YD-41: LOA 12.5 m; body axes, z down: the keel hangs below the hull, the sails above
    assert hull[:, 0].max() - hull[:, 0].min() == pytest.approx(12.5, abs=0.6)
    assert meshes["keel"].vertices[:, 2].max() > hull[:, 2].max()
    assert meshes["main"].vertices[:, 2].min() < -15.0
    assert meshes["rudder"].pivot is not None and meshes["main"].pivot is not None
    tr = d.tracks["boat"]
    heading = tr["heading_deg"] if "heading_deg" in tr else tr["state.heading_deg"]
    # the tack at 30 s turns the boat through about twice the beat angle
    turn = np.ptp(np.unwrap(np.radians(np.asarray(heading, float))))
    assert np.degrees(turn) > 60.0
