"""Recovery error of the state estimator on the synthetic track, and its speed.

    python benchmarks/replay_estimation.py [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

# the project root first: benchmarks/sim.py would otherwise shadow the `sim` package
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from yachtsim.sim.estimation import detect_manoeuvres, estimate_state  # noqa: E402
from yachtsim.sim.estimation.synthetic import kinematic_track  # noqa: E402

KN = 1852 / 3600


def rms(x) -> float:
    return float(np.sqrt(np.nanmean(np.asarray(x) ** 2)))


def ang(a):
    return np.angle(np.exp(1j * np.asarray(a)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--seeds", type=int, default=5)
    a = ap.parse_args()
    rows = []
    t_est = 0.0
    n = 0
    for seed in range(a.seeds):
        track, tr = kinematic_track(seed=seed)
        t0 = time.perf_counter()
        est = estimate_state(track, origin=(59.47, 24.80))
        t_est += time.perf_counter() - t0
        n += len(track)
        mans = detect_manoeuvres(est)
        rows.append({
            "pos_rms_m": rms(np.hypot(est.north_m - tr.north_m, est.east_m - tr.east_m)),
            "hdg_rms_deg": math.degrees(rms(ang(est.hdg_rad - tr.hdg_rad))),
            "yaw_rate_rms_deg_s": math.degrees(rms(est.yaw_rate_rps - tr.yaw_rate_rps)),
            "stw_rms_kn": rms(est.u_mps - tr.u_mps) / KN,
            "leeway_rms_deg": math.degrees(rms(est.beta_rad - tr.beta_rad)),
            "current_err_kn": float(math.hypot(np.median(est.current_n_mps) - tr.current_n_mps,
                                               np.median(est.current_e_mps) - tr.current_e_mps)
                                    / KN),
            "tws_rms_kn": rms(est.tws_mps - tr.tws_mps) / KN,
            "twa_rms_deg": math.degrees(rms(ang(est.twa_rad - tr.twa_rad))),
            "tws_sigma_median_kn": float(np.median(est.tws_sigma_mps) / KN),
            "twa_sigma_median_deg": float(np.degrees(np.median(est.twa_sigma_rad))),
            "tacks_found": len(mans),
            "tack_time_err_max_s": max(abs(m.t_s - t) for m, t in zip(mans, tr.tack_times_s,
                                                                      strict=False)),
        })
    out = {k: float(np.mean([r[k] for r in rows])) for k in rows[0]}
    out["raw_gps_sigma_m"] = 3.0
    out["estimate_us_per_sample"] = 1e6 * t_est / n
    if a.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:28s} {v:10.3f}")


if __name__ == "__main__":
    main()
