"""The same run gives the same bytes (issue 21 item 13).

Every output of two identical runs is byte-identical (polar JSON/CSV, certificate text and
JSON, MCAP run logs, generated offsets), timings only behind ``--timings``; rerun recordings
(whose chunk and row ids rerun draws from the clock) have the same content when read back:
the same entities, static flags, timelines, components and values.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from yachtsim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
YD41 = ROOT / "scenarios" / "boats" / "yd41.toml"
GRID = ["--tws-kn", "8,14", "--twa-deg", "60,150"]


def _twice(tmp_path: Path, capsys, argv: list[str], out: str | None) -> tuple[bytes, bytes]:
    """The output file (or stdout) of two runs of ``argv`` ({d}: a fresh folder each)."""
    got = []
    for i in (1, 2):
        d = tmp_path / f"r{i}"
        d.mkdir()
        args = [a.replace("{d}", str(d)) for a in argv]
        assert main(args) in (0, 1)
        text = capsys.readouterr().out
        got.append((d / out).read_bytes() if out else text.encode())
    return got[0], got[1]


@pytest.mark.slow
@pytest.mark.parametrize("argv,out", [
    (["polar", str(YD41), *GRID, "-o", "{d}/p.csv", "--json"], "p.csv"),
    (["certificate", str(YD41), "-o", "{d}/c.txt", "--json"], "c.txt"),
], ids=["polar", "certificate"])
def test_vpp_outputs_are_byte_identical(tmp_path, capsys, argv, out):
    """The file written and the JSON printed (the polar with every point, the handicaps)."""
    texts = []
    for i in (1, 2):
        d = tmp_path / f"r{i}"
        d.mkdir()
        assert main([a.replace("{d}", str(d)) for a in argv]) == 0
        texts.append((capsys.readouterr().out, (d / out).read_bytes()))
    assert texts[0] == texts[1]
    assert "compute_s" not in texts[0][0] and b"compute " not in texts[0][1]


def test_timings_only_on_request(tmp_path, capsys):
    assert main(["polar", str(YD41), "--tws-kn", "10", "--twa-deg", "60", "--json",
                 "--timings"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["compute_s"] > 0
    assert err.startswith("yachtsim: compute ")


def test_generated_offsets_are_byte_identical(tmp_path, capsys):
    a, b = _twice(tmp_path, capsys, ["hydrostatics", "--generate", str(YD41), "-o",
                                     "{d}/h.off"], "h.off")
    assert a == b


def _scenario(tmp_path: Path) -> Path:
    text = (ROOT / "scenarios" / "tack.toml").read_text()
    text = text.replace('boat = "boats/yd41.toml"', f'boat = "{YD41.as_posix()}"')
    text = text.replace("duration_s = 120.0", "duration_s = 8.0").replace("t_s = 30.0",
                                                                           "t_s = 2.0")
    f = tmp_path / "scn.toml"
    f.write_text(text)
    return f


def rrd_content(path: Path) -> list[tuple]:
    """Every row of every chunk of a rerun recording as (entity, static, {column: value}),
    without rerun's row ids (drawn from the clock), in a canonical order."""
    import pyarrow as pa
    import rerun as rr

    def values(col):  # durations and timestamps as integer nanoseconds
        if pa.types.is_duration(col.type) or pa.types.is_timestamp(col.type):
            col = col.cast(pa.int64())
        return col.to_pylist()

    rows = []
    store = rr.chunk.RrdReader(str(path)).stream().collect()
    for ch in store.stream():
        rb = ch.to_record_batch()
        names = [n for n in rb.schema.names if n != "rerun.controls.RowId"]
        cols = {n: values(rb.column(rb.schema.names.index(n))) for n in names}
        for i in range(rb.num_rows):
            rows.append((ch.entity_path, ch.is_static,
                         json.dumps({n: cols[n][i] for n in names}, sort_keys=True,
                                    default=str)))
    return sorted(rows)


@pytest.mark.slow
def test_run_log_and_recording_are_identical(tmp_path, capsys):
    scn = _scenario(tmp_path)
    logs, recs, texts = [], [], []
    for i in (1, 2):
        mc, rrd = tmp_path / f"run{i}.mcap", tmp_path / f"run{i}.rrd"
        assert main(["run", str(scn), "-o", str(mc), "--rerun", str(rrd), "--json"]) in (0, 1)
        out = json.loads(capsys.readouterr().out)
        out.pop("log"), out.pop("rerun")
        texts.append(out)
        logs.append(mc.read_bytes())
        recs.append(rrd_content(rrd))
    assert logs[0] == logs[1]  # MCAP: the same bytes
    assert texts[0] == texts[1]  # the summary, gates and their values
    assert recs[0] == recs[1]  # rerun: the same entities, components and values
    entities = {r[0] for r in recs[0]}
    assert "/world/boat" in entities and any(e.startswith("/plots/") for e in entities)
    assert len(recs[0]) > 100
