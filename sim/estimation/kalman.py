"""State estimation from a recorded `Track`: Kalman filters + RTS smoothers (filterpy 2.0.0).

Two linear filters, both run forward (filterpy `KalmanFilter.predict/update`) and then
smoothed backward (`KalmanFilter.rts_smoother`), on the log's own (irregular) time stamps:

1. **Heading / heel** (`smooth_cv`): constant-rate models, state (angle, rate), white
   angular-acceleration process noise. Heading innovations are wrapped, so the heading
   state is continuous (unwrapped) and the yaw rate r (+ = bow to starboard) comes out with
   its uncertainty. When the compass is missing, or disagrees with COG by more than
   `EstimatorConfig.max_hdg_cog_median_deg` over the log (a mis-set or magnetic-only compass,
   as in the Tallinn logs), COG is used as the heading measurement and the report says so.
2. **Position / velocity / current**, state x = (n, e, vn, ve, cn, ce) in local NED metres
   (pymap3d geodetic2ned about the first fix): ground velocity v, current c (random walk).
   Measurements per sample, each only when logged: GPS position; SOG/COG as a ground
   velocity (covariance along/across the track from the SOG and COG errors); boat speed
   through the water as the body-x component of v - c along the smoothed heading; and a
   leeway pseudo-measurement, the body-y component of v - c = u tan(lambda) with the usual
   instrument leeway model lambda = K heel / u^2 (K in deg kn^2 / deg, `leeway_k`), so heel
   enters the leeway; or, for a known boat, the boat's own model (`LeewayModel`, from its
   steady states: lambda u^2 as a function of heel, see `sim.estimation.leeway`). Where no
   heel is logged the pseudo-measurement says "leeway 0 +- 5 deg".
   Missing measurements are zero rows of H (exact: their gain is zero).

Outputs: position, ground velocity, heading, yaw rate, heel, body velocity through the
water (u, v), drift angle beta = atan2(v, u) (+ = moving to starboard of the heading; the
VPP "leeway" is its magnitude), current, all with one-sigma uncertainties; and the true
wind (see `true_wind`) from the logged apparent wind, the logged boat speed (else the
estimated u) and the smoothed heading, with the Appendix A uncertainties.

Current and leeway are only separable when the boat changes heading (tacks): on a single
straight leg the filter keeps the current near its prior (0) and its sigma large.

Calibrations (`EstimatorConfig`, found by `sim.estimation.calibration` from tack pairs):
``awa_offset_deg`` is subtracted from the logged AWA (a vane that reads 2 deg to starboard on
both tacks: +2), ``stw_factor`` multiplies the logged boat speed (per tack side and heel
band with ``stw_factors``), ``upwash_deg`` (upwind, downwind) is taken off |TWA| after the
wind triangle (the masthead vane reads the flow bent by the sails: the true wind comes out
too wide on both tacks, and its direction jumps at every tack by twice that).

Honest uncertainty: with COG standing in for the heading (no usable compass) the heading's
sigma is the COG noise and what the COG does not know: the leeway (its model value, at least
``leeway_sigma_deg``; without heel ``leeway_sigma_no_heel_deg`` upwind, 40 % of it off the
wind) and the cross-current over the speed, atan(``cog_current_sigma_mps`` / SOG). Without a
logged boat speed the true wind's "boat speed" error is that current sigma, not the log's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from yachtsim.logs.imports.track import KN, Track
from yachtsim.sim.estimation.true_wind import (
    SensorErrors,
    true_from_apparent,
    true_wind_errors,
    wrap_pi,
)

_D2R = math.pi / 180.0


@dataclass(frozen=True)
class EstimatorConfig:
    errors: SensorErrors = field(default_factory=SensorErrors)
    accel_sigma_mps2: float = 0.3  # white-noise acceleration of the ground velocity
    current_walk_mps_per_sqrt_s: float = 0.003
    current_prior_mps: float = 0.5
    yaw_accel_sigma_rad_s2: float = 3.0 * _D2R
    heel_accel_sigma_rad_s2: float = 5.0 * _D2R
    leeway_k: float = 10.0  # lambda[deg] = K heel[deg] / u[kn]^2
    leeway_sigma_deg: float = 2.0
    leeway_sigma_no_heel_deg: float = 5.0
    max_leeway_deg: float = 12.0
    max_hdg_cog_median_deg: float = 25.0  # reject the compass when it disagrees more
    max_hdg_cog_sample_deg: float = 45.0  # drop single compass samples further off the COG
    min_moving_speed_mps: float = 1.0
    leeway_model: LeewayModel | None = None  # the boat's own (replaces leeway_k)
    leeway_scale: float = 1.0  # the model's leeway times this (a tack-pair calibration)
    cog_current_sigma_mps: float = 0.15  # unknown cross-current when COG is the heading
    awa_offset_deg: float = 0.0  # subtracted from the logged AWA
    upwash_deg: tuple[float, float] = (0.0, 0.0)  # taken off |TWA| (upwind, downwind)
    stw_factor: float = 1.0  # the logged boat speed times this
    #: per (side, heel band) factors ((+1 | -1, heel_lo_deg, heel_hi_deg, factor), ...);
    #: side +1 = starboard tack (wind from starboard, heel < 0); overrides stw_factor there
    stw_factors: tuple[tuple[float, float, float, float], ...] = ()


@dataclass(frozen=True)
class LeewayModel:
    """Leeway of a boat: lambda[deg] = sign(heel) g(|heel|) / u[kn]^2, ``g`` tabulated
    (deg kn^2) at ``heel_deg`` (increasing, from 0), linear between points, constant beyond
    the last. ``source`` says where it comes from."""

    heel_deg: tuple[float, ...]
    g_deg_kn2: tuple[float, ...]
    max_awa_deg: float = 180.0  # no leeway with the apparent wind further aft than this
    source: str = ""

    def leeway_rad(self, heel_rad: float, u_mps: float, awa_rad: float = 0.0) -> float:
        if math.isfinite(awa_rad) and abs(math.degrees(awa_rad)) > self.max_awa_deg:
            return 0.0
        h = abs(math.degrees(heel_rad))
        g = float(np.interp(h, self.heel_deg, self.g_deg_kn2))
        u_kn = max(u_mps / KN, 0.5)
        return math.copysign(math.radians(g / u_kn**2), heel_rad)


@dataclass(frozen=True)
class EstimatedState:
    """Smoothed state on the log's time stamps (SI, radians; NaN where not estimable)."""

    t_s: np.ndarray
    epoch_s: float
    origin_lat_deg: float
    origin_lon_deg: float
    north_m: np.ndarray
    east_m: np.ndarray
    vn_mps: np.ndarray
    ve_mps: np.ndarray
    pos_sigma_m: np.ndarray  # sqrt of the mean of the n, e variances
    vel_sigma_mps: np.ndarray
    sog_mps: np.ndarray
    cog_rad: np.ndarray
    hdg_rad: np.ndarray  # [0, 2 pi)
    hdg_unwrapped_rad: np.ndarray
    hdg_sigma_rad: np.ndarray
    yaw_rate_rps: np.ndarray
    yaw_rate_sigma_rps: np.ndarray
    heel_rad: np.ndarray
    roll_rate_rps: np.ndarray
    heel_sigma_rad: np.ndarray
    stw_mps: np.ndarray  # the logged boat speed (calibrated; NaN where not logged)
    u_mps: np.ndarray  # body x velocity through the water
    v_mps: np.ndarray  # body y velocity through the water (+ = to starboard)
    beta_rad: np.ndarray  # drift angle atan2(v, u)
    beta_sigma_rad: np.ndarray
    current_n_mps: np.ndarray
    current_e_mps: np.ndarray
    current_sigma_mps: np.ndarray
    tws_mps: np.ndarray
    twa_rad: np.ndarray
    twd_rad: np.ndarray
    tws_sigma_mps: np.ndarray
    twa_sigma_rad: np.ndarray
    twd_sigma_rad: np.ndarray
    heading_source: str  # "compass", "cog" or "none"
    wind_source: str  # "apparent", "logged true", "none"
    warnings: tuple[str, ...] = ()
    engine_rpm: np.ndarray | None = None  # as logged (NaN where not)

    def speed_mps(self) -> np.ndarray:
        """Boat speed for tables: the logged speed through the water, else the SOG."""
        return np.where(np.isfinite(self.stw_mps), self.stw_mps, self.sog_mps)

    def __len__(self) -> int:
        return int(self.t_s.size)

    def at(self, t: float) -> dict[str, float]:
        """Every array interpolated at time ``t`` (angles through their unwrapped form)."""
        out: dict[str, float] = {}
        for k, v in self.__dict__.items():
            if isinstance(v, np.ndarray) and v.shape == self.t_s.shape and k != "t_s":
                if k in ("hdg_rad", "cog_rad", "twd_rad", "twa_rad"):
                    fin = np.isfinite(v)
                    if fin.sum() == 0:
                        out[k] = math.nan
                        continue
                    uw = np.unwrap(v[fin])
                    val = float(np.interp(t, self.t_s[fin], uw))
                    out[k] = float(wrap_pi(val)) if k == "twa_rad" else val % (2 * math.pi)
                else:
                    fin = np.isfinite(v)
                    out[k] = float(np.interp(t, self.t_s[fin], v[fin])) if fin.any() else math.nan
        out["t_s"] = float(t)
        return out


def to_local_ned(
    lat_deg: np.ndarray, lon_deg: np.ndarray, origin: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """(north, east) metres about ``origin`` (default: the first finite fix), WGS-84."""
    import pymap3d

    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    if origin is None:
        fin = np.flatnonzero(np.isfinite(lat) & np.isfinite(lon))
        origin = (float(lat[fin[0]]), float(lon[fin[0]])) if fin.size else (0.0, 0.0)
    n, e, _ = pymap3d.geodetic2ned(lat, lon, np.zeros_like(lat), origin[0], origin[1], 0.0)
    return np.asarray(n, dtype=float), np.asarray(e, dtype=float), origin


def smooth_cv(
    t: np.ndarray, z: np.ndarray, sigma_z: np.ndarray | float, accel_sigma: float,
    angle: bool = False, x0_rate: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Constant-rate KF + RTS smoother of one (optionally angular) signal.

    Returns (value, rate, sigma_value, sigma_rate); for ``angle`` the value is unwrapped:
    the measurements are unwrapped among themselves first (each within 180 deg of the one
    before), so that a fast turn across a gap in the log cannot spin the state a full
    circle. NaN measurements are skipped.
    """
    from filterpy.kalman import KalmanFilter

    n = t.size
    if angle:
        z = np.asarray(z, dtype=float).copy()
        f = np.isfinite(z)
        z[f] = np.unwrap(z[f])
        angle = False
    sz = np.broadcast_to(np.asarray(sigma_z, dtype=float), (n,))
    fin = np.flatnonzero(np.isfinite(z))
    if fin.size == 0:
        nan = np.full(n, np.nan)
        return nan, nan.copy(), nan.copy(), nan.copy()
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.x = np.array([[float(z[fin[0]])], [x0_rate]])
    kf.P = np.diag([float(sz[fin[0]]) ** 2 * 4.0 + 1e-6, (0.5 if angle else 1.0) ** 2])
    H = np.array([[1.0, 0.0]])
    q = accel_sigma**2
    Xs = np.zeros((n, 2, 1))
    Ps = np.zeros((n, 2, 2))
    Fs = np.zeros((n, 2, 2))
    Qs = np.zeros((n, 2, 2))
    for k in range(n):
        dt = 0.0 if k == 0 else max(float(t[k] - t[k - 1]), 0.0)
        F = np.array([[1.0, dt], [0.0, 1.0]])
        Q = q * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
        if k > 0:
            kf.predict(F=F, Q=Q)
        Fs[k], Qs[k] = F, Q
        if math.isfinite(z[k]):
            zk = float(z[k])
            if angle:
                zk = float(kf.x[0, 0]) + float(wrap_pi(zk - kf.x[0, 0]))
            kf.update(np.array([[zk]]), R=np.array([[float(sz[k]) ** 2]]), H=H)
        Xs[k], Ps[k] = kf.x, kf.P
    xs, Pss, _, _ = kf.rts_smoother(Xs, Ps, Fs, Qs)
    return (xs[:, 0, 0], xs[:, 1, 0], np.sqrt(Pss[:, 0, 0]), np.sqrt(Pss[:, 1, 1]))


def _heading_measurement(track: Track, cfg: EstimatorConfig, warnings: list[str]):
    """Pick the heading measurement: compass if plausible, else COG. Returns (z, sigma, src)."""
    hdg, cog, sog = track.hdg_rad, track.cog_rad, track.sog_mps
    moving = np.isfinite(sog) & (sog > cfg.min_moving_speed_mps)
    # a GPS receiver's COG: its stated noise plus the velocity noise across the track
    sig_cog = np.where(
        np.isfinite(sog) & (sog > 0.3),
        np.hypot(cfg.errors.cog_rad, cfg.errors.sog_mps / np.maximum(sog, 0.3)), 0.5
    )
    if np.isfinite(hdg).sum() >= 2:
        both = moving & np.isfinite(hdg) & np.isfinite(cog)
        if both.sum() >= 10:
            med = float(np.degrees(np.median(np.abs(wrap_pi(hdg[both] - cog[both])))))
            if med > cfg.max_hdg_cog_median_deg:
                warnings.append(
                    f"logged heading disagrees with COG by {med:.0f} deg (median, moving): "
                    "compass ignored, COG used as heading, leeway/current not estimated"
                )
                return cog, sig_cog, "cog"
        z = hdg.copy()
        # single compass outliers (more than max_hdg_cog_sample_deg off the COG when moving
        # fast enough for the COG to mean something) are dropped
        fast = np.isfinite(sog) & (sog > 2.0 * cfg.min_moving_speed_mps) & np.isfinite(cog)
        out = fast & np.isfinite(z) & (np.abs(wrap_pi(z - cog)) > np.radians(
            cfg.max_hdg_cog_sample_deg))
        if out.any():
            z[out] = np.nan
            warnings.append(f"{int(out.sum())} compass samples more than "
                            f"{cfg.max_hdg_cog_sample_deg:.0f} deg off the COG dropped")
        # fill compass gaps with COG (with its own, larger sigma)
        sig = np.full(z.shape, cfg.errors.heading_rad)
        gap = ~np.isfinite(z) & np.isfinite(cog) & moving
        z[gap] = cog[gap]
        sig[gap] = np.maximum(sig_cog[gap], 10 * _D2R)
        return z, sig, "compass"
    if np.isfinite(cog).any():
        warnings.append("no heading logged: COG used as heading")
        return cog, sig_cog, "cog"
    if np.isfinite(track.lat_deg).sum() >= 3:
        warnings.append("no heading or COG logged: heading from the GPS track")
        return None, None, "track"
    return None, None, "none"


def estimate_state(
    track: Track, config: EstimatorConfig | None = None,
    origin: tuple[float, float] | None = None,
) -> EstimatedState:
    """Smooth a recorded track into an `EstimatedState` (see the module docstring).

    ``origin`` (lat, lon in degrees) of the local NED frame; default the first fix.
    """
    from filterpy.kalman import KalmanFilter

    cfg = config or EstimatorConfig()
    er = cfg.errors
    warnings: list[str] = []
    t = np.asarray(track.t_s, dtype=float)
    n = t.size
    nan = np.full(n, np.nan)
    if n == 0:
        raise ValueError("empty track")

    track = _calibrated(track, cfg)
    north, east, origin = to_local_ned(track.lat_deg, track.lon_deg, origin)
    have_pos = np.isfinite(north) & np.isfinite(east)

    # ---- heel filter -----------------------------------------------------------------
    if track.has("heel_rad"):
        heel, p, s_heel, _ = smooth_cv(t, track.heel_rad, er.heel_rad, cfg.heel_accel_sigma_rad_s2)
    else:
        heel, p, s_heel = nan.copy(), nan.copy(), nan.copy()

    # ---- heading filter --------------------------------------------------------------
    zh, sh, hsrc = _heading_measurement(track, cfg, warnings)
    if zh is None and hsrc == "track":
        # derive a course from the positions (central differences), noisy: big sigma
        fin = np.flatnonzero(have_pos)
        cn = np.interp(t, t[fin], north[fin])
        ce = np.interp(t, t[fin], east[fin])
        gn, ge = np.gradient(cn, t), np.gradient(ce, t)
        spd = np.hypot(gn, ge)
        zh = np.where(spd > cfg.min_moving_speed_mps, np.arctan2(ge, gn), np.nan)
        sh = np.where(spd > 0.3, np.radians(3.0) + er.gps_m / np.maximum(spd * 5.0, 1.0), 1.0)
        hsrc = "cog"
    cog_leeway = None
    if zh is not None and hsrc == "cog" and track.has("heel_rad"):
        # the course over ground is the heading plus the drift angle: take the leeway model
        # off it (heading = COG - lambda(heel, speed)); what is left is the model's error
        spd = np.where(np.isfinite(track.stw_mps), track.stw_mps, track.sog_mps)
        cog_leeway = np.array([_leeway(cfg, heel[k], spd[k], track.awa_rad[k])
                               if math.isfinite(heel[k])
                               and math.isfinite(spd[k]) and spd[k] > 0.5 else 0.0
                               for k in range(n)])
        cog_leeway = np.clip(cog_leeway, -np.radians(cfg.max_leeway_deg),
                             np.radians(cfg.max_leeway_deg))
        zh = zh - cog_leeway
    if zh is not None:
        psi_u, r, s_psi, s_r = smooth_cv(t, zh, sh, cfg.yaw_accel_sigma_rad_s2, angle=True)
    else:
        psi_u, r, s_psi, s_r = nan.copy(), nan.copy(), nan.copy(), nan.copy()
        warnings.append("no heading, COG or track: heading not estimated")
    psi = np.mod(psi_u, 2 * np.pi)

    # ---- position / velocity / current filter ----------------------------------------
    use_water = hsrc == "compass" and track.has("stw_mps")
    kf = KalmanFilter(dim_x=6, dim_z=6)
    i0 = int(np.flatnonzero(have_pos)[0]) if have_pos.any() else 0
    v0n = v0e = 0.0
    if math.isfinite(track.sog_mps[i0]) and math.isfinite(track.cog_rad[i0]):
        v0n = track.sog_mps[i0] * math.cos(track.cog_rad[i0])
        v0e = track.sog_mps[i0] * math.sin(track.cog_rad[i0])
    kf.x = np.array([[north[i0] if have_pos.any() else 0.0], [east[i0] if have_pos.any() else 0.0],
                     [v0n], [v0e], [0.0], [0.0]])
    cp = cfg.current_prior_mps
    kf.P = np.diag([er.gps_m**2 * 4, er.gps_m**2 * 4, 4.0, 4.0, cp**2, cp**2])
    qa = cfg.accel_sigma_mps2**2
    qc = cfg.current_walk_mps_per_sqrt_s**2
    Xs = np.zeros((n, 6, 1))
    Ps = np.zeros((n, 6, 6))
    Fs = np.zeros((n, 6, 6))
    Qs = np.zeros((n, 6, 6))
    lee_sig = np.radians(cfg.leeway_sigma_deg)
    lee_sig_nh = np.radians(cfg.leeway_sigma_no_heel_deg)
    max_lee = np.radians(cfg.max_leeway_deg)
    for k in range(n):
        dt = 0.0 if k == 0 else max(float(t[k] - t[k - 1]), 0.0)
        F = np.eye(6)
        F[0, 2] = F[1, 3] = dt
        Q = np.zeros((6, 6))
        for a, b in ((0, 2), (1, 3)):
            Q[a, a] = qa * dt**3 / 3.0
            Q[a, b] = Q[b, a] = qa * dt**2 / 2.0
            Q[b, b] = qa * dt
        Q[4, 4] = Q[5, 5] = qc * dt
        if k > 0:
            kf.predict(F=F, Q=Q)
        Fs[k], Qs[k] = F, Q
        H = np.zeros((6, 6))
        z = np.zeros((6, 1))
        R = np.eye(6)
        if have_pos[k]:
            H[0, 0] = H[1, 1] = 1.0
            z[0, 0], z[1, 0] = north[k], east[k]
            R[0, 0] = R[1, 1] = er.gps_m**2
        sog, cog = track.sog_mps[k], track.cog_rad[k]
        if math.isfinite(sog) and math.isfinite(cog):
            c, s = math.cos(cog), math.sin(cog)
            H[2, 2] = H[3, 3] = 1.0
            z[2, 0], z[3, 0] = sog * c, sog * s
            s_al = er.sog_mps
            s_cr = max(sog * er.cog_rad, 0.05)
            Rot = np.array([[c, -s], [s, c]])
            R[2:4, 2:4] = Rot @ np.diag([s_al**2, s_cr**2]) @ Rot.T
        elif math.isfinite(sog) and sog < 0.2:  # stopped: velocity ~ 0
            H[2, 2] = H[3, 3] = 1.0
            R[2, 2] = R[3, 3] = 0.2**2
        stw = track.stw_mps[k]
        if use_water and math.isfinite(stw) and math.isfinite(psi[k]):
            c, s = math.cos(psi[k]), math.sin(psi[k])
            H[4, 2], H[4, 3], H[4, 4], H[4, 5] = c, s, -c, -s
            z[4, 0] = stw
            R[4, 4] = er.stw_mps**2 + (0.02 * stw) ** 2
            H[5, 2], H[5, 3], H[5, 4], H[5, 5] = -s, c, s, -c
            if math.isfinite(heel[k]) and stw > 0.5:
                lam = np.clip(_leeway(cfg, heel[k], stw, track.awa_rad[k]), -max_lee, max_lee)
                z[5, 0] = stw * math.tan(lam)
                R[5, 5] = (max(stw, 0.5) * lee_sig) ** 2
            else:
                z[5, 0] = 0.0
                R[5, 5] = (max(stw, 0.5) * lee_sig_nh) ** 2
        if H.any():
            kf.update(z, R=R, H=H)
        Xs[k], Ps[k] = kf.x, kf.P
    xs, Pss, _, _ = kf.rts_smoother(Xs, Ps, Fs, Qs)
    x = xs[:, :, 0]
    pn, pe, vn, ve, cn, ce = (x[:, i] for i in range(6))
    pos_sig = np.sqrt(0.5 * (Pss[:, 0, 0] + Pss[:, 1, 1]))
    vel_sig = np.sqrt(0.5 * (Pss[:, 2, 2] + Pss[:, 3, 3]))

    # ---- body velocity through the water, drift angle ---------------------------------
    if use_water:
        wn, we = vn - cn, ve - ce
        cur_sig = np.sqrt(0.5 * (Pss[:, 4, 4] + Pss[:, 5, 5]))
        # covariance of w = v - c
        A = np.array([[0, 0, 1, 0, -1, 0], [0, 0, 0, 1, 0, -1]], dtype=float)
        Pw = np.einsum("ij,njk,lk->nil", A, Pss, A)
    else:
        wn, we = vn, ve
        cn, ce = np.zeros(n), np.zeros(n)
        cur_sig = nan.copy()
        Pw = Pss[:, 2:4, 2:4]
        if hsrc == "compass":
            warnings.append("no boat speed logged: current not estimated (taken as 0)")
    c, s = np.cos(psi), np.sin(psi)
    u = c * wn + s * we
    v = -s * wn + c * we
    beta = np.arctan2(v, np.where(np.abs(u) > 1e-9, u, 1e-9))
    w2 = np.maximum(wn**2 + we**2, 0.25)
    # lateral variance of w divided by |w|^2, plus the heading variance
    lat_var = (s**2 * Pw[:, 0, 0] - 2 * s * c * Pw[:, 0, 1] + c**2 * Pw[:, 1, 1])
    beta_sig = np.sqrt(lat_var / w2 + s_psi**2)
    if hsrc != "compass":
        if cog_leeway is not None:  # the model's leeway (what was taken off the COG)
            beta = cog_leeway.copy()
            beta_sig = np.full(n, np.radians(cfg.leeway_sigma_deg))
        else:
            beta = nan.copy()
            beta_sig = nan.copy()

    # ---- true wind ------------------------------------------------------------------
    tws, twa, twd = nan.copy(), nan.copy(), nan.copy()
    e_tws, e_twa, e_twd = nan.copy(), nan.copy(), nan.copy()
    wsrc = "none"
    if track.has("awa_rad") and track.has("aws_mps"):
        vb = np.where(np.isfinite(track.stw_mps), track.stw_mps, u)
        lat_v = v if use_water else None
        heel_meas = track.heel_rad if track.has("heel_rad") else None
        tws, twa, twd = true_from_apparent(track.aws_mps, track.awa_rad, vb, psi, lat_v,
                                           heel_meas)
        # the boat speed's error: the log's, or (SOG standing in) the unknown current's
        er_w = er if track.has("stw_mps") else replace(
            er, stw_kn=max(er.stw_kn, cfg.cog_current_sigma_mps / KN))
        e_tws, e_twa, _ = true_wind_errors(track.aws_mps, track.awa_rad, vb, er_w)
        if not track.has("stw_mps"):
            warnings.append("no boat speed logged: true wind uses the estimated speed "
                            "(SOG-based when no current is known)")
        wsrc = "apparent"
    elif track.has("twd_rad") or track.has("twa_rad"):
        twd = track.twd_rad.copy()
        tws = track.tws_mps.copy()
        twa = wrap_pi(twd - psi) if track.has("twd_rad") else track.twa_rad.copy()
        if not track.has("twd_rad"):
            twd = np.mod(psi + twa, 2 * np.pi)
        wsrc = "logged true"

    twa = np.asarray(twa, dtype=float)
    if any(cfg.upwash_deg) and np.isfinite(twa).any():
        up = np.where(np.abs(twa) < np.pi / 2, cfg.upwash_deg[0], cfg.upwash_deg[1]) * _D2R
        twa = wrap_pi(twa - np.sign(twa) * np.minimum(up, np.abs(twa)))
        twd = np.mod(psi + twa, 2 * np.pi)
    # heading sigma for the wind direction: the compass's, or what the COG does not know
    h_sig = s_psi.copy()
    if hsrc != "compass":
        if cog_leeway is not None:
            lee_unc = np.full(n, lee_sig)
        else:
            lee_unc = np.where(np.abs(np.nan_to_num(twa)) < 100 * _D2R, lee_sig_nh,
                               0.4 * lee_sig_nh)
        sogv = np.hypot(vn, ve)
        cur_unc = np.arctan2(cfg.cog_current_sigma_mps, np.maximum(sogv, 0.5))
        h_sig = np.sqrt(s_psi**2 + lee_unc**2 + cur_unc**2)
        if wsrc == "apparent":
            # the triangle did not know the sideways speed: u sin(leeway) unknown across it
            spd_b = np.where(np.isfinite(track.stw_mps), track.stw_mps, sogv)
            e_twa = np.hypot(e_twa, np.arctan2(spd_b * np.sin(lee_unc), np.maximum(tws, 0.5)))
    e_twd = np.sqrt(np.asarray(e_twa, dtype=float) ** 2 + h_sig**2 + er.heading_rad**2)
    if wsrc == "logged true":
        e_twd = np.full(n, np.nan)

    return EstimatedState(
        t_s=t, epoch_s=float(track.epoch_s), origin_lat_deg=origin[0], origin_lon_deg=origin[1],
        north_m=pn, east_m=pe, vn_mps=vn, ve_mps=ve, pos_sigma_m=pos_sig, vel_sigma_mps=vel_sig,
        sog_mps=np.hypot(vn, ve), cog_rad=np.mod(np.arctan2(ve, vn), 2 * np.pi),
        hdg_rad=psi, hdg_unwrapped_rad=psi_u, hdg_sigma_rad=s_psi,
        yaw_rate_rps=r, yaw_rate_sigma_rps=s_r,
        heel_rad=heel, roll_rate_rps=p, heel_sigma_rad=s_heel,
        stw_mps=np.asarray(track.stw_mps, dtype=float).copy(),
        u_mps=u, v_mps=v, beta_rad=beta, beta_sigma_rad=beta_sig,
        current_n_mps=cn, current_e_mps=ce, current_sigma_mps=cur_sig,
        tws_mps=np.asarray(tws, dtype=float), twa_rad=np.asarray(twa, dtype=float),
        twd_rad=np.asarray(twd, dtype=float), tws_sigma_mps=np.asarray(e_tws, dtype=float),
        twa_sigma_rad=np.asarray(e_twa, dtype=float), twd_sigma_rad=np.asarray(e_twd, dtype=float),
        heading_source=hsrc, wind_source=wsrc, warnings=tuple(warnings),
        engine_rpm=np.asarray(track.engine_rpm, dtype=float).copy(),
    )


def _leeway(cfg: EstimatorConfig, heel_rad: float, u_mps: float,
            awa_rad: float = math.nan) -> float:
    """The leeway model of the configuration (rad, signed like the heel), times its
    ``leeway_scale``."""
    if cfg.leeway_model is not None:
        return cfg.leeway_scale * cfg.leeway_model.leeway_rad(heel_rad, u_mps, awa_rad)
    u_kn = max(u_mps / KN, 0.5)
    return cfg.leeway_scale * math.radians(cfg.leeway_k * math.degrees(heel_rad) / u_kn**2)


def stw_factor_at(cfg: EstimatorConfig, side: np.ndarray, heel_rad: np.ndarray) -> np.ndarray:
    """The boat-speed calibration factor per sample (``side`` +1 starboard / -1 port)."""
    f = np.full(np.shape(heel_rad), float(cfg.stw_factor))
    h = np.degrees(np.abs(np.asarray(heel_rad, dtype=float)))
    for sd, lo, hi, k in cfg.stw_factors:
        m = (np.asarray(side) == sd) & (h >= lo) & (h < hi)
        f[m] = k
    return f


def _calibrated(track: Track, cfg: EstimatorConfig) -> Track:
    """The track with the configured AWA offset and boat-speed factors applied."""
    if cfg.awa_offset_deg == 0.0 and cfg.stw_factor == 1.0 and not cfg.stw_factors:
        return track
    awa = wrap_pi(track.awa_rad - cfg.awa_offset_deg * _D2R)
    side = np.where(np.isfinite(awa), np.sign(awa), np.nan)
    side = np.where(np.isfinite(side), side, -np.sign(np.nan_to_num(track.heel_rad)))
    stw = track.stw_mps * stw_factor_at(cfg, side, np.nan_to_num(track.heel_rad))
    return replace(track, awa_rad=awa, stw_mps=stw)


def with_constant_wind(est: EstimatedState, tws_mps: float, twd_rad: float) -> EstimatedState:
    """The estimate with a constant true wind given by the user (a GPX track, a log without
    wind instruments, or to override them): TWA = TWD - heading; no uncertainty (NaN)."""
    from dataclasses import replace

    n = est.t_s.size
    twd = np.full(n, float(twd_rad) % (2 * np.pi))
    return replace(
        est, tws_mps=np.full(n, float(tws_mps)), twd_rad=twd, twa_rad=wrap_pi(twd - est.hdg_rad),
        tws_sigma_mps=np.full(n, np.nan), twa_sigma_rad=np.full(n, np.nan),
        twd_sigma_rad=np.full(n, np.nan), wind_source="given",
    )
