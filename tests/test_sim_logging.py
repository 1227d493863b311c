"""The run log of `yachtsim run`: the real hull mesh, rig and trimmed sails in the MCAP scene
and the rerun recording, the state channels read back, the rudder and sails moving as parts,
and the shipped Foxglove layout's topics and fields against it."""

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
    text = text.replace("duration_s = 120.0", "duration_s = 50.0")  # the tack is at 30 s
    scn.write_text(text.replace('"boats/', f'"{ROOT}/scenarios/boats/'))
    out = tmp_path / "run.mcap"
    rrd = tmp_path / "run.rrd"
    rc = main(["run", str(scn), "-o", str(out), "--rerun", str(rrd), "--json"])
    capsys.readouterr()
    assert rc in (0, 1) and out.exists() and rrd.exists()
    from yachtsim.logs.mcap_reader import read_run

    d = read_run(out)
    meshes = {m.name: m for m in d.meshes["boat"]}
    assert {"hull", "bottom", "deck", "keel", "rudder", "mast", "boom", "main", "jib"} \
        <= set(meshes)
    assert "asym" not in meshes  # main+jib: the spinnaker is not in Foxglove's scene
    assert d.metadata["run"]["sail_sets"].split(",")[:2] == ["main+jib", "main+asym"]
    assert meshes["main"].extra["kind"] == "sail" and meshes["boom"].pivot == \
        meshes["main"].pivot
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
    # the boom and the main turn together, to leeward: port (+) on starboard tack first
    assert tr["parts.boom"][0] == tr["parts.main"][0] > 0.0
    assert tr["parts.main"][-1] < 0.0
    # every topic and field the shipped Foxglove layout plots is in this log
    from mcap.reader import make_reader
    from yachtsim.logs.foxglove_layout import foxglove_layout

    with open(out, "rb") as f:
        topics = {c.topic for c in make_reader(f).get_summary().channels.values()}
    cfg = foxglove_layout()["configById"]
    assert {"/boat/scene", "/boat/fix", "/tf"} <= topics
    for c in cfg.values():
        for p in c.get("paths", []):
            topic, field = p["value"].split(".", 1)
            assert topic in topics, p["value"]
            key = field if topic == "/boat/state" else f"{topic.rsplit('/', 1)[1]}.{field}"
            assert key in tr and np.isfinite(tr[key]).all(), p["value"]
    # the rerun recording trims the sails: jib up all along (main+jib), reef = REEF
    from rrd_read import chunks, column

    ents = chunks(rrd)
    scale = {e: np.array([v[0] for v in column(ents[e], "Transform3D:scale")])
             for e in ("/world/boat/jib/mesh", "/world/boat/main/mesh")}
    assert np.all(scale["/world/boat/jib/mesh"][:, 2] == 1.0)
    reef = tr["controls.reef"]
    assert scale["/world/boat/main/mesh"][:, 2] == pytest.approx(reef, abs=1e-6)
