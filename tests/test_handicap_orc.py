"""Chapter-8 handicap arithmetic against the numbers of ORC Tables 8.1-8.3.

The fixture tests/data/orc_table_8_2.json holds Table 8.2's time allowances (s/NM) and Table
8.1's beat / gybe angles; speeds are 3600 / TA so the arithmetic can be checked exactly.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from yachtsim.vpp.handicap import (
    all_purpose,
    cdl_m,
    compute_handicaps,
    da_credit,
    nmp_factor_pct,
    weighted,
    wind_average,
    windward_leeward,
)
from yachtsim.vpp.polar import Polar

DATA = Path(__file__).parent / "data" / "orc_table_8_2.json"
TWS = [6, 8, 10, 12, 14, 16, 20]


@pytest.fixture(scope="module")
def table():
    return json.loads(DATA.read_text())


def polar_dict(d):
    ta = np.array(d["ta_grid_per_twa"]).T
    return {"boat": "ORC example", "tws_kn": d["tws_kn"], "twa_deg": d["twa_deg"],
            "speed_kn": (3600 / ta).tolist(), "beat_angle_deg": d["beat_angle_deg"],
            "beat_vmg_kn": (3600 / np.array(d["ta_beat"])).tolist(),
            "run_angle_deg": d["run_angle_deg"],
            "run_vmg_kn": (3600 / np.array(d["ta_run"])).tolist()}


def test_windward_leeward_row(table):
    """W/L = (TA_beat + TA_run) / 2: 6 kn (886.1 + 857.7) / 2 = 871.9 (Table 8.2)."""
    wl = windward_leeward(3600 / np.array(table["ta_beat"]), 3600 / np.array(table["ta_run"]))
    assert wl == pytest.approx(table["windward_leeward"], abs=0.051)


def test_time_on_distance_and_time_on_time(table):
    """Table 8.3 from Table 8.2's course rows with weights 5/10/20/30/20/10/5 %:
    W/L 0.05*871.9 + 0.1*714.4 + 0.2*627.3 + 0.3*578.6 + 0.2*549.7 + 0.1*527.0 + 0.05*501.1
    = 601.77 -> 601.8, ToT 600/601.77 = 0.9971; AP = 486.34 -> 486.3, ToT 600/486.34 =
    1.23372 (the doc prints 1.2338 = 600/486.3, from its rounded ToD: 1e-4 tolerance)."""
    w = (0.05, 0.10, 0.20, 0.30, 0.20, 0.10, 0.05)
    tod_wl = weighted(TWS, table["windward_leeward"], w)
    tod_ap = weighted(TWS, table["all_purpose"], w)
    assert tod_wl == pytest.approx(601.8, abs=0.05)
    assert tod_ap == pytest.approx(486.3, abs=0.05)
    assert 600 / tod_wl == pytest.approx(0.9971, abs=5e-5)
    assert 600 / tod_ap == pytest.approx(1.2338, abs=1e-4)


def test_all_purpose_course_reproduces_table_8_2(table):
    """Circular random course from the splined polar (see vpp/handicap.py): within 0.15 s/NM
    of Table 8.2 at 6-14 kn, within 1.5 s/NM at 16-20 kn (where the certificate VPP had its
    165 / 180 deg points that Table 8.1 does not print)."""
    d = polar_dict(table)
    ap = all_purpose(d["twa_deg"], d["speed_kn"], d["beat_angle_deg"], d["beat_vmg_kn"],
                     d["run_angle_deg"], d["run_vmg_kn"])
    ref = np.array(table["all_purpose"])
    assert np.abs(ap[:5] - ref[:5]).max() < 0.15
    assert np.abs(ap[5:] - ref[5:]).max() < 1.5


def test_compute_handicaps_end_to_end(table):
    h = compute_handicaps(Polar.from_json_dict(polar_dict(table)))
    assert h["windward_leeward_s_per_nm"] == pytest.approx(table["windward_leeward"], abs=0.051)
    assert h["tod_s_per_nm"]["windward_leeward"] == pytest.approx(601.8, abs=0.05)
    assert h["tot"]["windward_leeward"] == pytest.approx(0.9971, abs=1e-4)
    assert h["tod_s_per_nm"]["all_purpose"] == pytest.approx(486.3, abs=0.3)
    assert h["up12_s_per_nm"] == pytest.approx(638.7)
    # triple numbers, Table 8.4 on the W/L row: low = 600 / (0.5*871.9 + 0.5*714.4)
    assert h["triple_number"]["inshore"]["low"] == pytest.approx(600 / 793.15, rel=1e-4)
    med = (714.4 / 12 + 627.3 / 3 + 578.6 / 3 + 549.7 / 4)
    assert h["triple_number"]["inshore"]["medium"] == pytest.approx(600 / med, rel=2e-4)
    high = 0.25 * 549.7 + 0.375 * 527.0 + 0.375 * 501.1
    assert h["triple_number"]["inshore"]["high"] == pytest.approx(600 / high, rel=2e-4)
    # GPH: mean of the wind-averaged all-purpose TA at 8 and 12 kn
    ap = np.array(h["all_purpose_s_per_nm"])
    gph = float(np.mean(wind_average(TWS, ap, [8.0, 12.0])))
    assert h["gph_s_per_nm"] == pytest.approx(gph)
    assert 500 < gph < 600


def test_wind_average_weights():
    """Weights 23.58 / 19.8 / 11.73 / 4.89 / 1.79 % sum to 100 %; a course speed linear in
    TWS is unchanged by the symmetric average (12 kn, range 4..20 kn inside the table)."""
    tws = np.array([0.0, 4, 8, 12, 16, 20, 24])
    v = 0.5 * tws + 2.0
    v[0] = 0.0  # (TWS 0 is added by the operator anyway)
    got = wind_average(tws[1:], 3600 / v[1:], [12.0])
    assert got[0] == pytest.approx(3600 / (0.5 * 12 + 2.0), rel=1e-12)


def test_cdl_eq_8_5():
    """UP12 = 638.7 s/NM: VMG = 3600/638.7*0.5144 = 5.636449*0.5144 = 2.899389 m/s;
    RL = 2.899389^2 / (0.28^2 * 9.81) = 8.406457 / 0.769104 = 10.93017 m;
    CDL = (11.0 + 10.93017) / 2 = 10.96509 m."""
    r = cdl_m(638.7, 11.0)
    assert r["vmg_up12_ms"] == pytest.approx(2.899389, abs=1e-6)
    assert r["rated_length_m"] == pytest.approx(10.93017, abs=1e-4)
    assert r["cdl_m"] == pytest.approx(10.96509, abs=1e-4)


def test_dynamic_allowance_credit_eq_3_13():
    """btgsa/vol at L = 10 m: racer line 0.62*10 + 19 = 25.2, cruiser 0.392*10 + 15.238 =
    19.158; a ratio of 22.179 (half way) gets half the 0.75 % cap = 0.375 %."""
    assert da_credit("btgsa_vol", 22.179, 10.0) == pytest.approx(0.00375, rel=1e-3)
    assert da_credit("btgsa_vol", 30.0, 10.0) == 0.0  # racier than the racer line
    assert da_credit("btgsa_vol", 10.0, 10.0) == pytest.approx(0.0075)  # capped


def test_non_manual_power_eq_3_16():
    """f = 0.5 pw min(cw/cw_def, 1)^2: performance, sheets (pw 0.5), 80 % crew ->
    0.5*0.5*0.64 = 0.16 %; cruiser/racer, all (pw 1.0), full crew -> 0.5 %."""
    assert nmp_factor_pct({"non_manual_power": "sheets", "division": "performance",
                           "crew_weight_kg": 640, "default_crew_weight_kg": 800}) == \
        pytest.approx(0.16)
    assert nmp_factor_pct({"non_manual_power": "all", "division": "cruiser_racer",
                           "crew_weight_kg": 900, "default_crew_weight_kg": 800}) == \
        pytest.approx(0.5)


def test_corrections_applied_when_declared(table):
    d = polar_dict(table)
    base = compute_handicaps(Polar.from_json_dict(d))
    d["handicap_inputs"] = {"imsl_m": 11.0, "volume_m3": 6.0, "wetted_area_m2": 28.0,
                            "upwind_sail_area_m2": 60.0, "downwind_sail_area_m2": 120.0,
                            "dynamic_allowance": True, "non_manual_power": "all",
                            "division": "performance", "crew_weight_kg": 800,
                            "default_crew_weight_kg": 800}
    h = compute_handicaps(Polar.from_json_dict(d))
    # dynamic allowance slows the rated speeds (larger allowances), NMP (0.5 %) speeds them up
    assert h["dynamic_allowance_pct"] is not None and h["dynamic_allowance_pct"] > 0
    assert h["non_manual_power_pct"] == pytest.approx(0.5)
    assert h["cdl_m"] is not None
    assert h["gph_s_per_nm"] != base["gph_s_per_nm"]


def test_handicap_cli_json(tmp_path, capsys, table):
    from yachtsim.cli.main import main

    f = tmp_path / "p.json"
    d = polar_dict(table)
    d["speed_kn"][6][0] = None  # a non-converged point stays a hole, never a number
    f.write_text(json.dumps(d))
    assert main(["handicap", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("windward_leeward_s_per_nm", "all_purpose_s_per_nm", "tod_s_per_nm", "tot",
              "gph_s_per_nm"):
        assert k in out
    assert set(out["tod_s_per_nm"]) == {"windward_leeward", "all_purpose"}
    assert set(out["tot"]) == {"windward_leeward", "all_purpose"}
    assert len(out["all_purpose_s_per_nm"]) == 7
    assert out["time_allowance_s_per_nm"][6][0] is None
    assert out["windward_leeward_s_per_nm"][0] == pytest.approx(871.9, abs=0.05)
    assert main(["handicap", str(f)]) == 0
    assert "W/L" in capsys.readouterr().out


def test_handicap_cli_bad_file(tmp_path, capsys):
    from yachtsim.cli.main import main

    f = tmp_path / "bad.json"
    f.write_text(json.dumps({"tws_kn": [6]}))
    assert main(["handicap", str(f)]) == 2
    err = capsys.readouterr().err
    assert "speed_kn: missing" in err and "beat_vmg_kn: missing" in err
    assert main(["handicap", str(tmp_path / "nope.json")]) == 2
    assert math.isfinite(1.0)


def test_dynamic_allowance_distribution_eq_3_14_3_15():
    """Beating credit full at the beat VMG, zero from TWA 70; running credit full at the run
    VMG, zero up to TWA 90; L/vol credit everywhere. Beating credit at 6 kn is the wetted-area
    credit alone ((20 - 6) / 14 = 1, 6/20 of the volume credit), at 20 kn the volume credit."""
    from yachtsim.vpp.handicap import da_matrix

    hin = {"imsl_m": 10.0, "volume_m3": 8.0, "wetted_area_m2": 30.0,
           "upwind_sail_area_m2": 70.0, "downwind_sail_area_m2": 150.0}
    tws = np.array([6.0, 12.0, 20.0])
    twa = np.array([52.0, 70.0, 90.0, 120.0, 150.0])
    g, b, r, cr = da_matrix(hin, tws, twa, np.array([42.0, 40.0, 38.0]),
                            np.array([150.0, 160.0, 180.0]))
    lv = cr["l_vol"]
    assert np.allclose(g[:, 1:3], lv)  # 70 and 90 deg: only the L/vol credit
    assert b[0] == pytest.approx(cr["btgsa_ws"] + 0.3 * cr["bsa_vol"] + lv)
    assert b[2] == pytest.approx(cr["bsa_vol"] + lv)
    # 52 deg at 6 kn: (70 - 52) / (70 - 42) of the beating credit
    assert g[0, 0] - lv == pytest.approx((b[0] - lv) * 18 / 28)
    # 150 deg at 6 kn is the run angle: the full running credit
    assert g[0, 4] == pytest.approx(r[0])
    assert all(0 <= v <= 0.0075 for v in cr.values())
