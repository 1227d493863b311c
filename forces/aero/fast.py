"""Scalar fast path of :func:`forces.aero.resolution.aero_forces_body` for a batch of one.

numpy's per-call overhead (about 1 us per operation on tiny arrays) makes the vectorised path
cost about 0.4 ms for one boat; the simulator of a single boat calls the aero model four times
per RK4 step. This module evaluates exactly the same formulas with Python floats (``math``)
for one state. ``tests/test_aero_fast.py`` checks it against the vectorised path to 1e-9 for
every sail set of every boat in ``scenarios/boats`` over random states, so the two cannot
drift apart silently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from yachtsim.forces.aero.collective import F_CDMULT_CURVE
from yachtsim.forces.constants import KNOT, RHO_AIR
from yachtsim.forces.wind import Z0_M, Z_MIN_M, ZREF_M

if TYPE_CHECKING:  # pragma: no cover
    from yachtsim.forces.aero.model import AeroModel

_LOGREF = math.log(ZREF_M / Z0_M)


@dataclass(frozen=True)
class _SlotF:
    co: list[tuple[float, ...]]  # per 1-deg interval: 4 cubic coefficients x (cl, cd0, bk_base,
    # bk_shape, cl_body) = AeroModel.tabc of this slot
    kp: float
    area: float
    zd: float
    zce: float
    x: float
    mode: int
    c: float
    jm: float
    sm: float


@dataclass(frozen=True)
class _SetF:
    slots: tuple[_SlotF, ...]
    isj: bool
    reef_min: float
    lfull: float
    lknee: float
    lmin: float
    hoist: float
    has_hs: float
    w_down: float
    heff_spi: float
    twist_frac: float
    z_ref: float
    x_ref: float
    spi: tuple[float, float, float, float]
    has_spin: bool


@dataclass(frozen=True)
class FastTables:
    sets: tuple[_SetF, ...]
    kheff: list[tuple[float, ...]]  # AeroModel.kheff_c
    windage: list[tuple[float, ...]]


def fast_tables(m: AeroModel) -> FastTables:
    """Python-level copy of the model's arrays (built once per model by build_aero)."""
    w = m.windage
    wl = [tuple(float(x) for x in row) for row in zip(
        w.x_m, w.z0, w.z_rfm, w.z_sin, w.af0, w.af_rfm, w.as0, w.as_rfm, w.as_sin,
        w.cd_front, w.cd_side, strict=True)]
    out = []
    for a in range(len(m.sail_sets)):
        slots = []
        for b in range(m.tab.shape[1]):
            if m.area_full[a, b] <= 0.0:
                continue
            co = [tuple(row) for row in m.tabc[a, b].reshape(m.tabc.shape[2], 20).tolist()]
            slots.append(_SlotF(
                co, float(m.kp[a, b]), float(m.area_full[a, b]),
                float(m.z_datum[a, b]), float(m.zce_full[a, b]), float(m.x_ce[a, b]),
                int(m.mode[a, b]), float(m.c_const[a, b]), float(m.jib_mask[a, b]),
                float(m.spin_mask[a, b])))
        out.append(_SetF(
            tuple(slots), bool(m.is_jib_set[a]), float(m.reef_min[a]), float(m.lpg_full[a]),
            float(m.lpg_knee[a]), float(m.lpg_min[a]), float(m.hoist_m[a]),
            float(m.has_headsail[a]), float(m.w_down[a]), float(m.heff_spi_m[a]),
            float(m.twist_frac[a]), float(m.z_ref_m[a]), float(m.x_ref_m[a]),
            tuple(float(x) for x in m.spi_const[a]), bool(m.spin_mask[a].any())))
    return FastTables(tuple(out), [tuple(r) for r in m.kheff_c.tolist()], wl)


def _rfm_reef(st: _SetF, reef: float) -> tuple[float, float, float]:
    reef_o = min(max(reef, st.reef_min), 1.0)
    red = 2.0 * min(max(reef, 0.0), 1.0)
    if st.isj:
        return min(max(red - 1.0, 0.0), 1.0), min(red, 1.0), reef_o
    return 1.0, reef_o, reef_o


def coefficients_scalar(m: AeroModel, st: _SetF, beta_deg: float, aws: float, flat: float,
                        reef: float, body: bool, more: bool = False) -> tuple[Any, ...]:
    """(cl, cd, area, zce, xce, ftj, rfm, reef) of one set, as
    :func:`collective.sail_set_coefficients`; ``more`` appends (clmax, cd0max, heff, kheff,
    shape, power)."""
    b = min(max(beta_deg, 0.0), 180.0)
    i0 = min(int(b), 179)
    fr = b - i0
    ftj, rfm, reef_o = _rfm_reef(st, reef)
    lpg = st.lmin + ftj * (st.lfull - st.lmin)
    s_f = lpg / st.lfull
    s_l = min(1.0, lpg / st.lknee)
    afac = (1.0, rfm * rfm, reef_o * reef_o, s_f * s_l)
    hfac = (1.0, rfm, reef_o, s_l)
    areas = [s.area * afac[s.mode] for s in st.slots]
    a_jib = sum(a * s.jm for a, s in zip(areas, st.slots, strict=True))
    f_j = (a_jib - min(a_jib, m.a_fore_m2)) / max(a_jib, 1e-12)
    mult = shape = power = 1.0
    if st.has_spin:
        area_s, ref_lo, ref_hi, pk = st.spi
        t = min(max((b - 80.0) * 0.1, 0.0), 1.0)
        ref = ref_lo + t * (ref_hi - ref_lo)
        rr = ref / max(area_s, ref)
        sf = min(max(1.0 - 3.0 * (rr - 1.0) ** 2, 0.8), 1.0)
        mw = min(max(6.0 - aws / KNOT, 0.0), 1.0)
        shape = 1.0 + mw * (sf - 1.0)
        awafact = 0.5196 * max(b, 1e-9) ** 0.1274 if b > 28.0 else 0.794
        fsp = min(1.0 - pk * awafact - 0.17, 0.0)
        power = min(1.0 + abs(fsp) ** 1.5, 1.28)
        mult = shape * power
    a_ref = sum(areas)
    clmax = cd0max = kpcl2 = swf = zsum = xsum = jibcd = 0.0
    kc = 16 if body else 0
    for s, a in zip(st.slots, areas, strict=True):
        c = s.co[i0]  # the C1 tables' cubics (forces.interp.horner, written out)
        cl = c[kc] + fr * (c[kc + 1] + fr * (c[kc + 2] + fr * c[kc + 3]))
        cd = c[4] + fr * (c[5] + fr * (c[6] + fr * c[7]))
        bkb = c[8] + fr * (c[9] + fr * (c[10] + fr * c[11]))
        bks = c[12] + fr * (c[13] + fr * (c[14] + fr * c[15]))
        bk = max(bkb - (s.c + s.jm * f_j) * bks, 0.0)
        w = bk * a * (mult if s.sm else 1.0) / a_ref
        clmax += cl * w
        cd0max += cd * w
        kpcl2 += s.kp * cl * cl * w
        wf = math.sqrt(cl * cl + cd * cd) * w
        swf += wf
        zsum += (s.zd + s.zce * hfac[s.mode]) * wf
        xsum += s.x * wf
        jibcd += s.jm * cd * w
    zc = zsum / swf
    xc = xsum / swf
    mainhead = m.p_m * rfm + m.bas_m
    hoist = st.hoist * s_l
    frac = hoist / mainhead
    overlap = lpg / m.j_m * st.has_hs
    kt = m.fast.kheff[i0]
    kh = kt[0] + fr * (kt[1] + fr * (kt[2] + fr * kt[3]))
    top = 0.5 * (hoist + mainhead) if hoist > mainhead else mainhead
    esc = 1.1 + 0.08 * (m.roach - 0.2) + 0.5 * (0.68 + 0.31 * frac + 0.075 * overlap - 1.1)
    heff_up = esc * kh * (top + m.hbi_m)
    heff = heff_up + st.w_down * (st.heff_spi * reef_o - heff_up)
    fl = min(max(flat, 0.0), 1.0)
    fcdm = F_CDMULT_CURVE.scalar(fl)
    cd = (cd0max - jibcd + jibcd * fl * fcdm
          + (kpcl2 + clmax * clmax * a_ref / (math.pi * heff * heff)) * fl * fl * fcdm)
    d = 1.0 - fl
    twist = 1.0 - 0.406 * d - 0.902 * d * (1.0 - st.twist_frac)
    zc = (zc - (0.05 * (1.0 - ftj) * m.ig_m if st.isj else 0.0)) * twist
    if more:
        return (fl * clmax, cd, a_ref, zc, xc, ftj, rfm, reef_o,
                (clmax, cd0max, heff, kh, shape, power))
    return fl * clmax, cd, a_ref, zc, xc, ftj, rfm, reef_o


def body_scalar(m: AeroModel, st: _SetF, flat: float, reef: float, tws: float, twd: float,
                phi: float, theta: float, psi: float, nu: tuple[float, ...], ox: float,
                oz: float) -> tuple[list[float], list[float], dict[str, float]]:
    """One state of :func:`aero_forces_body` (same formulas, Python floats)."""
    cf, sf_ = math.cos(phi), math.sin(phi)
    ct, stt = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    # Fossen's R(Theta) (forces.wind.rotation_body_to_ned); the points have y = 0 and the
    # air has no vertical velocity, so only these six entries are needed
    r00, r01 = cp * ct, -sp * cf + cp * stt * sf_
    r10, r11 = sp * ct, cp * cf + sf_ * stt * sp
    r20, r22 = -stt, ct * cf
    u, v, w, p, q, r = nu
    cw, sw = math.cos(twd), math.sin(twd)
    ftj, rfm, reef_o = _rfm_reef(st, reef)
    sh = abs(sf_)
    wl = m.fast.windage

    def rel(px: float, pz: float) -> tuple[float, float]:
        h = oz - (r20 * px + r22 * pz)
        vt = tws * math.log(max(h, Z_MIN_M) / Z0_M) / _LOGREF
        an, ae = -vt * cw, -vt * sw
        bx = r00 * an + r10 * ae
        by = r01 * an + r11 * ae
        # omega x r with r = (px, 0, pz): (q pz, r px - p pz, -q px)
        return bx - (u + q * pz), by - (v + r * px - p * pz)

    # sails
    px, pz = ox - st.x_ref, oz - st.z_ref
    fx, fy = rel(px, pz)
    vv = math.hypot(fx, fy)
    awa = math.atan2(-fy, -fx)
    cl, cd, a_ref, zc, xc, _f, _r, _ro = coefficients_scalar(
        m, st, abs(awa) * (180.0 / math.pi), vv, flat, reef, True)
    half = 0.5 * RHO_AIR * a_ref * vv
    sgn = (awa > 0.0) - (awa < 0.0)
    cdv = half * cd
    clv = half * cl * sgn
    Fx = cdv * fx - clv * fy
    Fy = cdv * fy + clv * fx
    rx, rz = ox - xc, oz - (m.hbi_m + zc)
    # r x F with F = (Fx, Fy, 0), r = (rx, 0, rz)
    Mx, My, Mz = -rz * Fy, rz * Fx, rx * Fy
    sFx, sFy, sMx, sMy, sMz = Fx, Fy, Mx, My, Mz
    wFx = wFy = wMx = wMy = wMz = 0.0
    for xe, z0, zr, zs, af0, afr, as0, asr, ass, cdf, cds in wl:
        ze = z0 + zr * rfm + zs * sh
        af = af0 + afr * rfm
        asd = as0 + asr * rfm + ass * sh
        px, pz = ox - xe, oz - ze
        ex, ey = rel(px, pz)
        ve = math.hypot(ex, ey)
        vs = max(ve, 1e-9)
        cda = cdf * af * abs(ex / vs) + cds * asd * abs(ey) / vs
        dv = 0.5 * RHO_AIR * cda * ve
        gx, gy = dv * ex, dv * ey
        wFx += gx
        wFy += gy
        wMx += -pz * gy
        wMy += pz * gx
        wMz += px * gy
    F = [sFx + wFx, sFy + wFy, 0.0]
    M = [sMx + wMx, sMy + wMy, sMz + wMz]
    parts = {"sails_F": (sFx, sFy, 0.0), "sails_M": (sMx, sMy, sMz),
             "windage_F": (wFx, wFy, 0.0), "windage_M": (wMx, wMy, wMz), "aws_ms": vv,
             "awa_rad": awa, "cl": cl, "cd": cd, "area_m2": a_ref, "ce_body_m": (rx, 0.0, rz),
             "zce_m": zc, "ftj": ftj, "rfm": rfm, "reef": reef_o}
    return F, M, parts


def orc_scalar(m: AeroModel, st: _SetF, tws: float, twa: float, vs: float, heel: float,
               flat: float, reef: float) -> dict[str, float]:
    """One state of :func:`aero_orc` (same formulas, Python floats); keys as AeroResult
    fields, plus the parts under their names."""
    heel, twa = abs(heel), abs(twa)
    ftj, rfm, reef_o = _rfm_reef(st, reef)
    ch, sh = math.cos(heel), math.sin(heel)
    ct, stw = math.cos(twa), math.sin(twa)

    def aw(z: float) -> tuple[float, float]:
        vt = tws * math.log(max(z, Z_MIN_M) / Z0_M) / _LOGREF
        x = vt * ct + vs
        y = vt * stw * ch
        return math.hypot(x, y), abs(math.atan2(y, x))

    aws, b = aw(st.z_ref)
    cl, cd, a_ref, zc, xc, ftj, rfm, reef_o, extra = coefficients_scalar(
        m, st, b * (180.0 / math.pi), aws, flat, reef, False, True)
    qa = 0.5 * RHO_AIR * aws * aws * a_ref
    cb, sb = math.cos(b), math.sin(b)
    fra_s = (cl * sb - cd * cb) * qa
    fha_s = (cl * cb + cd * sb) * qa
    ceh = m.hbi_m + zc
    hma_s = fha_s * ceh
    out = {"lift_N": cl * qa, "drag_N": cd * qa, "ceh_m": ceh, "aws_ms": aws, "awa_rad": b,
           "cl": cl, "cd": cd, "area_m2": a_ref, "heff_m": extra[2],
           "sails_drive_N": fra_s, "sails_heeling_force_N": fha_s,
           "sails_heeling_moment_Nm": hma_s, "clmax": extra[0], "cd0max": extra[1],
           "ftj": ftj, "rfm": rfm, "reef": reef_o, "kheff": extra[3], "shape": extra[4],
           "power": extra[5], "x_ce_m": xc}
    wfra = wfha = whma = 0.0
    for name, (_xe, z0, zr, zs, af0, afr, as0, asr, ass, cdf, cds) in zip(
            ("hull", "mast_sail", "mast_bare", "rigging", "crew"), m.fast.windage, strict=True):
        ze = z0 + zr * rfm + zs * sh
        af = af0 + afr * rfm
        asd = as0 + asr * rfm + ass * sh
        ae, be = aw(ze)
        cbe, sbe = math.cos(be), math.sin(be)
        d = 0.5 * RHO_AIR * ae * ae * (cdf * af * abs(cbe) + cds * asd * sbe)
        fr_, fh_ = -d * cbe, d * sbe
        out[f"{name}_drive_N"] = fr_
        out[f"{name}_heeling_force_N"] = fh_
        out[f"{name}_heeling_moment_Nm"] = fh_ * ze
        out[f"{name}_z_m"] = ze
        out[f"{name}_aws_ms"] = ae
        wfra += fr_
        wfha += fh_
        whma += fh_ * ze
    out.update(drive_N=fra_s + wfra, heeling_force_N=fha_s + wfha,
               heeling_moment_Nm=hma_s + whma, windage_drive_N=wfra,
               windage_heeling_force_N=wfha, windage_heeling_moment_Nm=whma)
    return out
