"""Instrument calibration from tack pairs: AWA offset, upwash, paddle-wheel factors.

A tack (or a gybe) puts the same boat in the same wind on the other board a minute later:
what differs between the two sides is the instruments. For every tack (gybe) with steady
sailing on both sides (`PAIR_WINDOW_S` before and after, at least `PAIR_MIN_S` each, not
reaching into another manoeuvre) the circular means of AWA and TWD on each side give:

* **AWA offset** (vane alignment): a symmetric boat sails mirror-image apparent angles,
  AWA_stbd = +a + delta, AWA_port = -a + delta, so delta = (AWA_stbd + AWA_port) / 2.
  It enters the estimator as `EstimatorConfig.awa_offset_deg` (subtracted from the AWA).
* **Upwash** (the masthead vane sits in flow bent by the sails, so |TWA| comes out too wide
  by eps on both tacks; the TWD then jumps by 2 eps at every tack, starboard higher):
  eps = (TWD_stbd - TWD_port) / 2, upwind from tacks and downwind from gybes, applied as
  `EstimatorConfig.upwash_deg` (taken off |TWA|). An AWA offset moves the TWD of both
  tacks the same way and makes no jump, so the two are separable. With the COG standing in
  for the heading (no compass) the jump also holds the leeway (2 (eps - leeway)): the
  correction then makes the TWD continuous and the TWA an angle to the course over ground;
  the report says so.
* **Paddle wheel and leeway** (needs a compass, a logged boat speed and positions): over the
  steady samples, the ground velocity is the water velocity plus a current,
  v_ground = k_j stw d(psi + b beta) + c with d the unit vector and beta the leeway model's
  drift angle. Linearised in the leeway scale b (d(psi + b beta) = d(psi + beta) + (b - 1)
  beta d_perp) it is linear; least squares with sigmas from the residual scatter (one
  independent sample per 10 s) gives first b with one speed factor for the whole log (each
  tack side gives one mean 2-D velocity, so per-side factors and b cannot both be found),
  and the factors k_j per tack side and heel band (`HEEL_BANDS_DEG`) with the model's leeway,
  and the current c (constant over the log). With only a beat's two headings a common speed
  factor, b and the current along the wind are one unknown too many: b is then reported with
  its (large) sigma and not applied (`MAX_LEEWAY_SCALE_SIGMA`); reaches or wind shifts
  separate them.
  Applied as `EstimatorConfig.stw_factors` and `EstimatorConfig.leeway_scale`.

Every figure has a one-sigma uncertainty: the scatter of the per-pair values over sqrt(n)
(wind shifts between the two sides are in that scatter); with fewer than 2 pairs the value
is reported without a sigma and not applied by ``--calibrate``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np
from yachtsim.logs.imports.track import Track
from yachtsim.sim.estimation.kalman import KN, EstimatedState, EstimatorConfig
from yachtsim.sim.estimation.manoeuvres import Manoeuvre, circ_mean
from yachtsim.sim.estimation.true_wind import wrap_pi

PAIR_WINDOW_S = 120.0
PAIR_MIN_S = 30.0
GUARD_S = 15.0
HEEL_BANDS_DEG = ((0.0, 8.0), (8.0, 16.0), (16.0, 90.0))
MIN_PAIRS = 2
MAX_LEEWAY_SCALE_SIGMA = 0.1


@dataclass(frozen=True)
class Figure:
    value: float
    sigma: float  # NaN: too few pairs
    n: int
    per_pair: tuple[float, ...] = ()

    @property
    def usable(self) -> bool:
        return self.n >= MIN_PAIRS and math.isfinite(self.value) and math.isfinite(self.sigma)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["per_pair"] = list(self.per_pair)
        return d


@dataclass(frozen=True)
class StwFactor:
    side: str  # "starboard" or "port"
    heel_lo_deg: float
    heel_hi_deg: float
    factor: float
    sigma: float
    samples: int

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Calibration:
    awa_offset_deg: Figure
    upwash_upwind_deg: Figure
    upwash_downwind_deg: Figure
    twd_jump_upwind_deg: Figure  # TWD starboard minus port, as estimated (before correction)
    twd_jump_downwind_deg: Figure
    stw_factors: tuple[StwFactor, ...] = ()
    leeway_scale: Figure = field(default_factory=lambda: Figure(math.nan, math.nan, 0))
    current_n_kn: float = math.nan  # of the paddle-wheel fit
    current_e_kn: float = math.nan
    heading_source: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict:
        return {
            "awa_offset_deg": self.awa_offset_deg.to_dict(),
            "upwash_upwind_deg": self.upwash_upwind_deg.to_dict(),
            "upwash_downwind_deg": self.upwash_downwind_deg.to_dict(),
            "twd_jump_upwind_deg": self.twd_jump_upwind_deg.to_dict(),
            "twd_jump_downwind_deg": self.twd_jump_downwind_deg.to_dict(),
            "stw_factors": [f.to_dict() for f in self.stw_factors],
            "leeway_scale": self.leeway_scale.to_dict(),
            "stw_fit_current_n_kn": self.current_n_kn,
            "stw_fit_current_e_kn": self.current_e_kn,
            "heading_source": self.heading_source,
            "notes": list(self.notes),
        }

    def applied_to(self, cfg: EstimatorConfig) -> EstimatorConfig:
        """``cfg`` with the usable figures added to what it already applies."""
        awa = cfg.awa_offset_deg + (self.awa_offset_deg.value if self.awa_offset_deg.usable
                                    else 0.0)
        up = (cfg.upwash_deg[0] + (self.upwash_upwind_deg.value
                                   if self.upwash_upwind_deg.usable else 0.0),
              cfg.upwash_deg[1] + (self.upwash_downwind_deg.value
                                   if self.upwash_downwind_deg.usable else 0.0))
        fac = tuple((1.0 if f.side == "starboard" else -1.0, f.heel_lo_deg, f.heel_hi_deg,
                     f.factor) for f in self.stw_factors if math.isfinite(f.sigma))
        lee = cfg.leeway_scale * (self.leeway_scale.value if self.leeway_scale.usable else 1.0)
        return replace(cfg, awa_offset_deg=awa, upwash_deg=up,
                       stw_factors=fac or cfg.stw_factors, leeway_scale=lee)


def _figure(vals: list[float]) -> Figure:
    n = len(vals)
    if n == 0:
        return Figure(math.nan, math.nan, 0)
    v = float(np.mean(vals))
    s = float(np.std(vals, ddof=1) / math.sqrt(n)) if n >= MIN_PAIRS else math.nan
    return Figure(v, s, n, tuple(round(x, 3) for x in vals))


def _sides(est: EstimatedState, track: Track, mans: list[Manoeuvre], kind: str):
    t = est.t_s
    others = [(m.t_start_s - GUARD_S, m.t_end_s + GUARD_S) for m in mans]
    for k, m in enumerate(mans):
        if m.kind != kind:
            continue
        lo = max([b for (a, b) in others[:k]] + [t[0]])
        hi = min([a for (a, b) in others[k + 1:]] + [t[-1]])
        b0, b1 = max(m.t_start_s - PAIR_WINDOW_S, lo), m.t_start_s - GUARD_S
        a0, a1 = m.t_end_s + GUARD_S, min(m.t_end_s + PAIR_WINDOW_S, hi)
        if b1 - b0 < PAIR_MIN_S or a1 - a0 < PAIR_MIN_S:
            continue
        yield (t >= b0) & (t <= b1), (t >= a0) & (t <= a1)


def calibrate(track: Track, est: EstimatedState, mans: list[Manoeuvre],
              cfg: EstimatorConfig | None = None) -> Calibration:
    """Calibration figures of a log from its tack and gybe pairs (see the module text);
    ``cfg`` is the configuration ``est`` was made with (its leeway model)."""
    cfg = cfg or EstimatorConfig()
    notes: list[str] = []
    awa_off: list[float] = []
    jumps = {"tack": [], "gybe": []}
    have_awa = track.has("awa_rad")
    for kind in ("tack", "gybe"):
        for bsel, asel in _sides(est, track, mans, kind):
            twa_b, twa_a = circ_mean(est.twa_rad[bsel]), circ_mean(est.twa_rad[asel])
            if not (math.isfinite(twa_b) and math.isfinite(twa_a)) or np.sign(twa_b) == np.sign(
                    twa_a):
                continue
            st, po = (bsel, asel) if twa_b > 0 else (asel, bsel)
            d_s, d_p = circ_mean(est.twd_rad[st]), circ_mean(est.twd_rad[po])
            if math.isfinite(d_s) and math.isfinite(d_p):
                jumps[kind].append(math.degrees(float(wrap_pi(d_s - d_p))))
            if kind == "tack" and have_awa:
                a_s, a_p = circ_mean(track.awa_rad[st]), circ_mean(track.awa_rad[po])
                if math.isfinite(a_s) and math.isfinite(a_p):
                    awa_off.append(math.degrees(0.5 * float(wrap_pi(a_s + a_p))))
    ju, jd = _figure(jumps["tack"]), _figure(jumps["gybe"])
    half = lambda f: Figure(0.5 * f.value, 0.5 * f.sigma, f.n,  # noqa: E731
                            tuple(0.5 * x for x in f.per_pair))
    if est.heading_source != "compass":
        notes.append("heading from the COG: the TWD jump at a tack is 2 (upwash - leeway); "
                     "the 'upwash' correction holds both and makes TWA an angle to the course "
                     "over ground")
    if not have_awa:
        notes.append("no apparent wind logged: no AWA offset")
    if ju.n < MIN_PAIRS:
        notes.append(f"{ju.n} usable tack pairs (need {MIN_PAIRS}): upwind figures not applied")
    fac, cur, lee, fnotes = stw_factors(track, est, mans, cfg)
    notes.extend(fnotes)
    return Calibration(
        awa_offset_deg=_figure(awa_off), upwash_upwind_deg=half(ju), upwash_downwind_deg=half(jd),
        twd_jump_upwind_deg=ju, twd_jump_downwind_deg=jd, stw_factors=fac, leeway_scale=lee,
        current_n_kn=cur[0], current_e_kn=cur[1], heading_source=est.heading_source,
        notes=tuple(notes))


def stw_factors(track: Track, est: EstimatedState, mans: list[Manoeuvre],
                cfg: EstimatorConfig | None = None
                ) -> tuple[tuple[StwFactor, ...], tuple[float, float], Figure, list[str]]:
    """Paddle-wheel factors per tack side and heel band, the current of the fit and the
    leeway scale (see the module text). The drift angle beta is the leeway model's (not the
    filter's, which a wrong boat speed biases)."""
    from yachtsim.sim.estimation.kalman import _leeway

    cfg = cfg or EstimatorConfig()
    nan2 = (math.nan, math.nan)
    nof = Figure(math.nan, math.nan, 0)
    if est.heading_source != "compass":
        return (), nan2, nof, ["no usable compass: no paddle-wheel or leeway calibration (the "
                               "water track's direction is unknown)"]
    if not track.has("stw_mps"):
        return (), nan2, nof, ["no boat speed logged: no paddle-wheel or leeway calibration"]
    t = est.t_s
    steady = np.ones(t.size, dtype=bool)
    for m in mans:
        steady &= ~((t >= m.t_start_s - 20.0) & (t <= m.t_end_s + 20.0))
    stw = track.stw_mps
    heel = np.nan_to_num(est.heel_rad)
    side = np.sign(np.nan_to_num(est.twa_rad))
    ok = steady & np.isfinite(stw) & (stw > 1.0) & np.isfinite(est.vn_mps) & (side != 0)
    groups = []
    for sd, name in ((1.0, "starboard"), (-1.0, "port")):
        for lo, hi in HEEL_BANDS_DEG:
            hd = np.degrees(np.abs(heel))
            m = ok & (side == sd) & (hd >= lo) & (hd < hi)
            if m.sum() >= 30:
                groups.append((name, lo, hi, m))
    if len(groups) < 2 or len({g[0] for g in groups}) < 2:
        return (), nan2, nof, ["paddle-wheel and leeway calibration need steady sailing on "
                               "both tacks"]
    rows = np.flatnonzero(np.any([g[3] for g in groups], axis=0))
    gidx = np.array([next(i for i, g in enumerate(groups) if g[3][k]) for k in rows])
    max_lee = math.radians(cfg.max_leeway_deg)
    n_eff = max(1.0, (t[rows[-1]] - t[rows[0]]) / 10.0)  # one independent sample per 10 s
    infl = max(1.0, rows.size / n_eff)

    def fit(cols: np.ndarray, scale: float, kf: np.ndarray, with_lee: bool):
        """Least squares of v_ground on the per-column speed factors (+ leeway scale) and
        the current; ``kf`` the speed factors per sample for the leeway model's speed."""
        beta = np.clip([_leeway(cfg, heel[k], v, track.awa_rad[k]) for k, v in zip(
            rows, stw[rows] * kf, strict=True)], -max_lee, max_lee) * scale
        d = est.hdg_rad[rows] + beta
        nc = int(cols.max()) + 1
        A = np.zeros((2 * rows.size, nc + 2 + int(with_lee)))
        A[2 * np.arange(rows.size), cols] = stw[rows] * np.cos(d)
        A[2 * np.arange(rows.size) + 1, cols] = stw[rows] * np.sin(d)
        A[0::2, nc] = 1.0
        A[1::2, nc + 1] = 1.0
        if with_lee:  # b times the leeway turns the water track by (b - 1) beta (linearised)
            A[0::2, nc + 2] = -stw[rows] * beta * np.sin(d)
            A[1::2, nc + 2] = stw[rows] * beta * np.cos(d)
        z = np.empty(2 * rows.size)
        z[0::2], z[1::2] = est.vn_mps[rows], est.ve_mps[rows]
        x, *_ = np.linalg.lstsq(A, z, rcond=None)
        res = z - A @ x
        s2 = float(res @ res) / max(z.size - x.size, 1)
        try:
            sig = np.sqrt(np.diag(np.linalg.inv(A.T @ A) * s2 * infl))
        except np.linalg.LinAlgError:
            sig = np.full(x.size, np.nan)
        return x, sig, nc

    # the per-side, per-heel-band speed factors with the leeway model as it is; then the
    # leeway scale with one speed factor. The second is only determined when the log has
    # more than two headings (reaches, wind shifts): with a beat's two boards a common speed
    # factor, a leeway scale and the current along the wind are one unknown too many.
    kf = np.ones(rows.size)
    for _ in range(3):
        x, sig, nc = fit(gidx, 1.0, kf, False)
        kf = x[:nc][gidx]
    out = tuple(StwFactor(g[0], g[1], g[2], float(x[i]), float(sig[i]), int(g[3].sum()))
                for i, g in enumerate(groups))
    cur = (float(x[nc]) / KN, float(x[nc + 1]) / KN)
    one = np.zeros(rows.size, dtype=int)
    scale, lee_sig = 1.0, math.nan
    kf1 = np.ones(rows.size)
    for _ in range(3):
        x1, s1, _ = fit(one, scale, kf1, True)
        scale *= 1.0 + float(x1[3])
        lee_sig = float(s1[3]) * scale
        kf1 = np.full(rows.size, float(x1[0]))
    notes: list[str] = []
    if not (math.isfinite(lee_sig) and lee_sig < MAX_LEEWAY_SCALE_SIGMA):
        notes.append(f"leeway scale {scale:.2f} +- {lee_sig:.2f}: not separable from the "
                     "current with these headings (a beat's two boards; a reach or wind "
                     "shifts separate them): not applied")
        lee = Figure(scale, lee_sig, 1)
    else:
        lee = Figure(scale, lee_sig, len(groups))
    return out, cur, lee, notes


def calibrated_config(track: Track, cfg: EstimatorConfig, manoeuvres_of
                      ) -> tuple[EstimatorConfig, Calibration]:
    """Two passes: the paddle-wheel factors and the AWA offset first (a wrong boat speed
    also makes the TWD jump at tacks), then the upwash from the TWD jumps left after them.
    ``manoeuvres_of(est)`` detects the manoeuvres of an estimate. Returns the configuration
    with the usable figures applied and the figures (the AWA offset and boat-speed factors of
    pass 1, the upwash of pass 2, the jumps as first measured)."""
    from yachtsim.sim.estimation.kalman import estimate_state

    est0 = estimate_state(track, cfg)
    cal0 = calibrate(track, est0, manoeuvres_of(est0), cfg)
    fac = tuple((1.0 if f.side == "starboard" else -1.0, f.heel_lo_deg, f.heel_hi_deg,
                 f.factor) for f in cal0.stw_factors if math.isfinite(f.sigma))
    cfg1 = replace(cfg, awa_offset_deg=cfg.awa_offset_deg + (
        cal0.awa_offset_deg.value if cal0.awa_offset_deg.usable else 0.0),
        stw_factors=fac or cfg.stw_factors,
        leeway_scale=cfg.leeway_scale * (cal0.leeway_scale.value if cal0.leeway_scale.usable
                                         else 1.0))
    est1 = estimate_state(track, cfg1)
    cal1 = calibrate(track, est1, manoeuvres_of(est1), cfg1)
    up = (cfg.upwash_deg[0] + (cal1.upwash_upwind_deg.value if cal1.upwash_upwind_deg.usable
                               else 0.0),
          cfg.upwash_deg[1] + (cal1.upwash_downwind_deg.value
                               if cal1.upwash_downwind_deg.usable else 0.0))
    cfg2 = replace(cfg1, upwash_deg=up)
    merged = replace(cal0, upwash_upwind_deg=cal1.upwash_upwind_deg,
                     upwash_downwind_deg=cal1.upwash_downwind_deg,
                     notes=tuple(dict.fromkeys(cal0.notes + cal1.notes)))
    return cfg2, merged
