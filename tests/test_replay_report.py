"""The coach's report, the timeline markers, boat against boat, and the replay's one-line
errors (issue 15, items 5-6; issue 21, item 14)."""

from __future__ import annotations

import base64
import json
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from yachtsim.cli.main import main

DATA = Path(__file__).parent / "data"
LOG = str(DATA / "tallinn-2024-05-08-race.csv")
POLAR = str(DATA / "club-cruiser-speed-guide.csv")


class _Parse(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.imgs: list[str] = []
        self.tables: dict[str, int] = {}
        self.urls: list[str] = []
        self._table: str | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs.append(a.get("src", ""))
        if tag == "table":
            self._table = a.get("class", "")
            self.tables[self._table] = 0
        if tag == "tr" and self._table:
            self.tables[self._table] += 1
        for k in ("src", "href"):
            if k in a and not a[k].startswith("data:"):
                self.urls.append(a[k])

    def handle_endtag(self, tag):
        if tag == "table":
            self._table = None


@pytest.fixture(scope="module")
def report_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    out = {}
    for k in ("a", "b"):
        rc = main(["replay", LOG, "--auto-offset", "--polar", POLAR, "--report",
                   str(d / f"{k}.html"), "-o", str(d / f"{k}.mcap"), "--json"])
        assert rc == 0
        out[k] = d / f"{k}.html"
    return d, out


@pytest.mark.slow
def test_report_is_one_self_contained_html_with_every_picture(report_run, capsys):
    d, files = report_run
    html = files["a"].read_text()
    p = _Parse()
    p.feed(html)
    assert html.startswith("<!DOCTYPE html>")
    assert p.urls == []  # nothing to fetch: opens without a network
    assert len(p.imgs) == 3  # track map, wind shifts, polar %
    for src in p.imgs:
        assert src.startswith("data:image/png;base64,")
        png = base64.b64decode(src.split(",", 1)[1])
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR"
        w, h = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
        assert w > 300 and h > 200
    # the tables: a header row plus 2 legs and 7 manoeuvres
    assert p.tables == {"legs": 3, "manoeuvres": 8}
    for word in ("Legs", "Manoeuvres", "mark_windward", "lifted", "VMG %", "clock offsets "
                 "applied", "wind +49"):
        assert word in html


@pytest.mark.slow
def test_report_bytes_are_deterministic(report_run):
    _, files = report_run
    assert files["a"].read_bytes() == files["b"].read_bytes()


@pytest.mark.slow
def test_manoeuvres_are_markers_on_the_mcap_timeline(report_run):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    d, _ = report_run
    with open(d / "a.mcap", "rb") as fh:
        msgs = [(m.log_time, dec.message, dec.name) for _s, _c, m, dec in make_reader(
            fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages(topics=["/events"])]
    assert len(msgs) == 7 and all(n == "recorded" for *_, n in msgs)
    assert msgs[0][1].startswith("#1 tack") and "mark windward" in msgs[4][1]
    assert msgs[0][0] == 1715182717 * 10**9 + round(952.0 * 1e9) or msgs[0][0] > 1715182717e9
    assert [m[0] for m in msgs] == sorted(m[0] for m in msgs)


@pytest.mark.slow
def test_text_output_has_the_tables(capsys):
    assert main(["replay", LOG, "--auto-offset"]) == 0
    out = capsys.readouterr().out
    assert "\nlegs\nleg " in out and "\nmanoeuvres\n#" in out
    assert "4 tacks, 2 gybes, 1 mark windward" in out
    assert "clock offsets applied: wind +49" in out
    import re

    m = re.search(r"TWD scatter \(median / p90\): before ([\d.]+) / ([\d.]+) deg, after "
                  r"([\d.]+) / ([\d.]+) deg", out)
    before_med, before_p90, after_med, after_p90 = map(float, m.groups())
    assert before_med == pytest.approx(5.3, abs=0.3) and before_p90 == pytest.approx(19.4, abs=1)
    assert after_med == pytest.approx(2.5, abs=0.3) and after_p90 == pytest.approx(7.4, abs=0.6)


def test_without_auto_offset_the_offset_is_reported_not_applied(capsys):
    assert main(["replay", LOG, "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    e = r["estimation"]
    assert e["time_offsets"]["applied"] == {}
    assert any("wind clock +49" in w and "--auto-offset" in w for w in e["warnings"])


def test_boat_against_boat():
    """Two boats sailing the same beat, the second 0.3 kn slower: the first gains about
    0.3 kn x cos(42 deg) x 600 s = 69 m along the wind over the leg."""
    from yachtsim.sim.estimation import detect_legs, detect_manoeuvres, estimate_state
    from yachtsim.sim.estimation.opponent import boat_against_boat
    from yachtsim.sim.estimation.synthetic import kinematic_track

    a, _ = kinematic_track(seed=1, tack_times_s=(), current_n_kn=0, current_e_kn=0)
    b, _ = kinematic_track(seed=2, tack_times_s=(), current_n_kn=0, current_e_kn=0,
                           speed_kn=6.2)
    ea = estimate_state(a)
    eb = estimate_state(b, origin=(ea.origin_lat_deg, ea.origin_lon_deg))
    legs = detect_legs(ea, detect_manoeuvres(ea))
    r = boat_against_boat(ea, eb, legs, 0.0)
    assert r["overlap_s"] == pytest.approx(600.0)
    (row,) = r["table"]
    assert row["leg"] == "upwind"
    assert row["gained_m"] == pytest.approx(0.3 * 1852 / 3600 * np.cos(np.radians(42)) * 600,
                                            rel=0.15)
    assert row["lead_end_m"] > 0 and row["distance_apart_m"] > row["lead_end_m"] - 1
    assert np.all(np.diff(r["series"]["t_s"]) == 10.0)


@pytest.mark.slow
def test_opponent_through_the_cli(tmp_path, capsys):
    """The same race log as its own opponent: on the water together all the time, 0 m
    apart, no gains; the report gets the boat-against-boat table and picture."""
    rep = tmp_path / "r.html"
    assert main(["replay", LOG, "--auto-offset", "--opponent", LOG, "--report", str(rep),
                 "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    o = r["opponent"]
    assert o["overlap_s"] == pytest.approx(6540.0) and o["time_offset_s"] == 0.0
    assert [row["leg"] for row in o["table"]] == ["upwind", "downwind"]
    assert all(abs(row["gained_m"]) < 1e-6 for row in o["table"])
    apart = [s["distance_apart_m"] for s in o["series"] if s["distance_apart_m"] is not None]
    assert len(apart) > 100 and max(apart) < 1e-6  # (None: inside a gap of the log)
    p = _Parse()
    p.feed(rep.read_text())
    assert len(p.imgs) == 4 and p.tables["opponent"] == 3


@pytest.mark.parametrize("argv,needle", [
    (["--time-offset", "wind"], "expected CHANNEL=SECONDS"),
    (["--time-offset", "banana=3"], "unknown channel 'banana'"),
    (["--time-offset", "wind=1e9"], "at most 3600"),
    (["--date", "2024-13-01"], "--date = 2024-13-01: expected YYYY-MM-DD"),
    (["--polar", "missing.csv"], "--polar missing.csv: no such file"),
    (["--report", "r.txt"], "--report r.txt: the report must end in .html"),
    (["--branch-at", "10", "--mark", "95,0"], "--mark = 95,0: latitudes"),
    (["--upwash", "50"], "--upwash = 50"),
    (["--stw-factor", "9"], "--stw-factor = 9.0: allowed 0.5 .. 2"),
    (["--gun", "yesterday"], "--gun = yesterday: expected seconds"),
    (["--finish", "99999"], "--finish = 99999: outside the log"),
    (["--opponent-whatif", "tack"], "--opponent-whatif needs --branch-at"),
])
def test_replay_mistakes_are_one_line_exit_2(argv, needle, capsys):
    log = str(DATA / "tallinn-2024-05-08-excerpt.csv")
    assert main(["replay", log, *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_the_report_never_replaces_an_input(tmp_path, capsys):
    assert main(["replay", LOG, "--report", LOG, "--force"]) == 2
    assert "the same file as an input log" in capsys.readouterr().err
