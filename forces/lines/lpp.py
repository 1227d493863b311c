"""The lines-processing program: from an offsets file to every hull parameter (ORC chapter 4).

Flotations (ORC 4.1-4.2):

* **measurement trim**: the measured freeboards at the freeboard stations (the ORC way), or
  derived from a sailing trim by removing the ORC crew, gear and sail weights;
* **sailing trim**: measurement trim plus the default crew weight CW = 25.8 LSM0^1.4262 (at
  most half the light displacement, eq. 4.1) at ``LCB + 0.1 LSM0`` and ``0.05 LSM0 + 0.36``
  above the water (eqs. 4.2-4.3), gear 0.16 CW (at most 5 % of the measurement displacement,
  eq. 4.5; placed at the LCB on the waterplane: the doc gives no position), and, when the rig
  and sails are known, the sail weights of eq. 4.6 at eqs. 4.7-4.10. The boat floats free to
  trim with the new LCG. Or the sailing trim is given directly (a displacement, or a waterline
  height in the file's z axis).

Everything (lengths in the file axes: x from the stem, z up) is returned in :class:`LppResult`;
``to_dict()`` gives the JSON of ``yachtsim hydrostatics``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from yachtsim.forces.constants import RHO_WATER
from yachtsim.forces.lines.draft import Mhsd, mhsd
from yachtsim.forces.lines.hydrostatics import (
    Plane,
    Upright,
    plane_at_volume,
    plane_from_freeboards,
    upright,
)
from yachtsim.forces.lines.lengths import BeamDepth, Transom, beam_depth, lsm, sunk_plane, transom
from yachtsim.forces.lines.offsets import OffsetsFile
from yachtsim.forces.lines.stability import GZCurve, gz_curve
from yachtsim.forces.lines.stripping import StrippedHull, strip
from yachtsim.forces.lines.strips import Strip, appendage_strips


@dataclass(frozen=True)
class Flotation:
    """How the boat floats: exactly one of the fields (None everywhere: z = 0 level)."""

    freeboard_fwd_m: float | None = None
    freeboard_aft_m: float | None = None
    displacement_kg: float | None = None
    lcg_m: float | None = None  # file x of G with displacement_kg (None: level in the file)
    waterline_z_m: float | None = None


@dataclass(frozen=True)
class SailsInput:
    """Sail data for the sail weights of ORC eq. 4.6 (areas of the largest sails)."""

    a_main_m2: float
    a_jib_m2: float
    a_spin_m2: float
    a_hsf_m2: float = 0.0
    n_hsf: int = 0
    p_m: float = 0.0
    bas_m: float = 0.0
    hbi_m: float = 0.0
    a_miz_m2: float = 0.0


@dataclass(frozen=True)
class Weight:
    name: str
    kg: float
    x_m: float  # file x
    z_m: float  # above the measurement waterline at x


def default_crew_kg(lsm0: float, light_kg: float) -> float:
    """ORC eq. 4.1."""
    return min(25.8 * lsm0**1.4262, 0.5 * light_kg)


def sail_weights(s: SailsInput, lsm0: float, lcb: float, rm25_Nm: float | None, dhk: float
                 ) -> list[Weight]:
    """ORC eqs. 4.6-4.10 (k1 = 1 when RM25 is unknown)."""
    arm = s.p_m + s.bas_m + s.hbi_m + dhk
    sa = s.a_main_m2 + s.a_jib_m2 + s.a_miz_m2
    k1 = rm25_Nm / (0.43 * arm * sa) / 9.80665 if rm25_Nm and arm > 0 and sa > 0 else 1.0
    mw = k1 * 0.00065 * s.a_main_m2**2 + 0.12 * s.a_main_m2 + 1.5
    jibw = k1 * 0.00091 * s.a_jib_m2**2 + 0.12 * s.a_jib_m2 + 1.5
    spinw = max(k1 * 0.0013 / 30.0 * s.a_spin_m2**2, 0.08 * s.a_spin_m2)
    hsfw = max(k1 * 0.0013 / 30.0 * s.a_hsf_m2**2, 0.08 * s.a_hsf_m2) if s.a_hsf_m2 else 0.0
    rnjibs = float(np.clip(3.16 + 0.2345 * lsm0, 5.0, 8.0)) - s.n_hsf
    rnspins = float(np.clip(1.16 + 0.2345 * lsm0, 3.0, 6.0))
    osw = jibw * max(rnjibs * 0.5, 1.0) + spinw * max(rnspins * 0.6, 1.0) + hsfw
    return [Weight("mainsail", mw, lcb + 0.03 * lsm0, 0.33 * s.p_m + s.bas_m + s.hbi_m),
            Weight("other sails", osw, lcb - 0.095 * lsm0, 0.012 * lsm0 - 0.32)]


@dataclass(frozen=True)
class TrimState:
    plane: Plane
    hydro: Upright
    displacement_kg: float
    lcg_m: float
    vcg_m: float | None  # file z


@dataclass(frozen=True)
class LppResult:
    source: str
    loa_m: float
    bmax_m: float
    measurement: TrimState
    sailing: TrimState
    weights: tuple[Weight, ...]
    lsm0_m: float
    lsm1_m: float
    lsm4_m: float
    lsm6_m: float
    lvr: float
    ratios: dict[str, float]
    beam_depth: BeamDepth
    mhsd: Mhsd
    transom: Transom
    strips: dict[str, tuple[Strip, ...]]
    stripped: StrippedHull
    gz: GZCurve | None
    freeboard_fwd_m: float  # sheer height above the sailing water at the stem
    freeboard_aft_m: float  # at the transom
    notes: tuple[str, ...] = field(default=())

    @property
    def x_fp(self) -> float:
        return self.sailing.hydro.x_fwd_m

    def to_dict(self) -> dict[str, object]:
        """The JSON report (lengths in m, x from the stem; ``*_fp`` from the sailing FP)."""
        su, me = self.sailing.hydro, self.measurement.hydro
        bd = self.beam_depth

        def trim(t: TrimState) -> dict[str, object]:
            h = t.hydro
            return {
                "displacement_kg": t.displacement_kg,
                "volume_total_m3": h.volume_total_m3, "volume_canoe_m3": h.volume_canoe_m3,
                "volume_appendages_m3": h.volume_parts_m3,
                "lcb_m": h.lcb_m, "lcb_canoe_m": h.lcb_canoe_m, "vcb_m": h.vcb_m,
                "lcf_m": h.lcf_m, "awp_m2": h.awp_m2, "lwl_m": h.lwl_m,
                "x_fwd_m": h.x_fwd_m, "x_aft_m": h.x_aft_m, "bwl_m": h.bwl_m,
                "tc_m": h.tc_m, "tmax_m": h.tmax_m, "ams1_m2": h.ams1_m2, "cp": h.cp,
                "cm": h.cm, "cwp": h.cwp, "wetted_area_canoe_m2": h.wetted_canoe_m2,
                "wetted_area_appendages_m2": h.wetted_parts_m2,
                "waterline_z_at_stem_m": float(t.plane.c(0.0)), "trim_slope": t.plane.tau,
                "lcg_m": t.lcg_m, "vcg_z_m": t.vcg_m,
            }

        out: dict[str, object] = {
            "source": self.source, "loa_m": self.loa_m, "bmax_m": self.bmax_m,
            "displacement_kg": self.sailing.displacement_kg,
            "lcb_m": su.lcb_m, "lsm0_m": self.lsm0_m, "lsm1_m": self.lsm1_m,
            "lsm4_m": self.lsm4_m, "lsm6_m": self.lsm6_m, "lsm5_m": self.transom.lsm5_m,
            "lvr": self.lvr, "b_eff_m": bd.b_eff_m, "t_eff_m": bd.t_eff_m, "btr": bd.btr,
            "ams1_m2": bd.ams1_m2, "ams2_m2": bd.ams2_m2, "mhsd_m": self.mhsd.mhsd_m,
            "mhsd_no_bulb_correction_m": self.mhsd.mhsd_nodelta_m,
            "lsm_ratios": self.ratios,
            "measurement_trim": trim(self.measurement), "sailing_trim": trim(self.sailing),
            "weights": [asdict(w) for w in self.weights],
            "transom": {k: v for k, v in asdict(self.transom).items()},
            "strips": {k: [asdict(s) for s in v] for k, v in self.strips.items()},
            "bulb": asdict(self.mhsd.bulb) if self.mhsd.bulb is not None else None,
            "freeboard_fwd_m": self.freeboard_fwd_m, "freeboard_aft_m": self.freeboard_aft_m,
            "appendages": [{"name": c.name, "x_from_m": float(self.stripped.x[c.idx[0]]),
                            "x_to_m": float(self.stripped.x[c.idx[-1]])}
                           for c in self.stripped.components],
            "notes": list(self.notes),
        }
        del me
        if self.gz is not None:
            out["gz_m"] = [[float(a), float(b)] for a, b in
                           zip(self.gz.heel_deg, self.gz.gz_m, strict=True)]
            out["lps_deg"] = self.gz.lps_deg
            out["gz_converged"] = bool(np.all(self.gz.converged))
        return out


def _lsm0_fixed_point(sh: StrippedHull, plane: Plane, start: float) -> float:
    v = start
    for _ in range(6):
        new = lsm(sh, plane, 0.25, v)
        if abs(new - v) < 1e-7 * v:
            return new
        v = new
    return v


def _trim(sh: StrippedHull, plane: Plane, vcg: float | None, wetted: bool = True
          ) -> TrimState:
    h = upright(sh, plane, wetted)
    return TrimState(plane=plane, hydro=h, displacement_kg=RHO_WATER * h.volume_total_m3,
                     lcg_m=h.lcb_m, vcg_m=vcg)


def _check_flotation(off: OffsetsFile, sh: StrippedHull, fl: Flotation,
                     vcg_m: float | None) -> None:
    """User mistakes in the flotation inputs: one line each (file, field, value, allowed)."""
    from yachtsim.forces.errors import UserError

    src = off.source
    probs: list[str] = []
    for name in ("freeboard_fwd_m", "freeboard_aft_m", "displacement_kg", "lcg_m",
                 "waterline_z_m"):
        v = getattr(fl, name)
        if v is not None and not math.isfinite(v):
            probs.append(f"{src}: {name} = {v}: must be a finite number")
    if vcg_m is not None and not math.isfinite(vcg_m):
        probs.append(f"{src}: vcg_m = {vcg_m}: must be a finite number")
    if probs:
        raise UserError(*probs)
    for name in ("freeboard_fwd_m", "freeboard_aft_m"):
        v = getattr(fl, name)
        if v is not None and v < 0:
            probs.append(f"{src}: {name} = {v:g}: must be at least 0 m (the water below the "
                         "sheer)")
    if fl.displacement_kg is not None and fl.displacement_kg <= 0:
        probs.append(f"{src}: displacement_kg = {fl.displacement_kg:g}: must be greater than 0")
    x0, x1 = float(sh.x.min()), float(sh.x.max())
    if fl.lcg_m is not None and not x0 <= fl.lcg_m <= x1:
        probs.append(f"{src}: lcg_m = {fl.lcg_m:g}: must lie on the hull, {x0:.3f} .. "
                     f"{x1:.3f} m from the stem")
    if probs:
        raise UserError(*probs)


def _check_plane(off: OffsetsFile, sh: StrippedHull, plane: Plane, what: str,
                 value: float, unit: str) -> None:
    """The solved waterline must float the hull below its sheer."""
    from yachtsim.forces.errors import UserError

    ok = np.isfinite([plane.c0, plane.tau]).all()
    zmin = np.where(np.isfinite(sh.full.zmin), sh.full.zmin, np.inf)
    if ok:
        c = plane.c(sh.x)
        if np.all(c <= zmin + 1e-6):
            allowed = "the hull does not reach the water"
        elif np.any(c > sh.sheer_z + 1e-6):
            allowed = "the water would be above the sheer"
        else:
            return
    else:
        allowed = "no waterline found"
    lvl = Plane(c0=float(np.min(sh.sheer_z)))
    try:
        vmax = RHO_WATER * upright(sh, lvl, wetted=False).volume_total_m3
        allowed += f" (level to the lowest sheer point the hull displaces about {vmax:.0f} kg)"
    except Exception:  # the figure is a hint only
        pass
    raise UserError(f"{off.source}: {what} = {value:g}{unit}: {allowed}")


def process(off: OffsetsFile, flotation: Flotation | None = None, *,
            vcg_m: float | None = None, vcg_in: str = "sailing",
            sails: SailsInput | None = None, centreboard: tuple[float, float] | None = None,
            with_gz: bool = True, heel_deg: np.ndarray | None = None) -> LppResult:
    """Run the lines processing on ``off``.

    ``vcg_m``: height of G above the water of the trim named by ``vcg_in`` ("measurement":
    an inclining test in measurement trim; "sailing": G of the sailing trim). ``centreboard``:
    (file x, depth of the board tip below the water) for ORC eqs. 4.21-4.26.
    """
    fl = flotation or Flotation()
    notes: list[str] = []
    sh = strip(off)
    _check_flotation(off, sh, fl, vcg_m)
    notes += list(sh.notes)
    weights: list[Weight] = []
    if fl.freeboard_fwd_m is not None or fl.freeboard_aft_m is not None:
        if fl.freeboard_fwd_m is None or fl.freeboard_aft_m is None:
            from yachtsim.forces.errors import UserError

            raise UserError("flotation: give both the forward and the aft freeboard")
        xf, xa, cf, ca = off.freeboard_stations()
        if xf is None:
            xf = float(sh.x[1])
            notes.append("no forward freeboard station (SCD 1) in the file: the second "
                         "station is used")
        if xa is None:
            xa = float(sh.x[-1])
            notes.append("no aft freeboard station (SCD 2) in the file: the last station is "
                         "used")
        meas_plane = plane_from_freeboards(sh, xf, xa, fl.freeboard_fwd_m, fl.freeboard_aft_m,
                                           cf, ca)
        _check_plane(off, sh, meas_plane, "freeboard_fwd_m", fl.freeboard_fwd_m, " m")
        meas = _trim(sh, meas_plane, None)
        lsm0 = _lsm0_fixed_point(sh, meas_plane, meas.hydro.lwl_m)
        lcb = meas.hydro.lcb_m
        dmeas = meas.displacement_kg
        cw = default_crew_kg(lsm0, dmeas)
        c_at = float(meas_plane.c(lcb))
        weights = [Weight("crew", cw, lcb + 0.1 * lsm0, 0.05 * lsm0 + 0.36),
                   Weight("gear", min(0.16 * cw, 0.05 * dmeas), lcb, 0.0)]
        if sails is not None:
            weights += sail_weights(sails, lsm0, lcb, None, meas.hydro.tmax_m)
        zg_meas = None if vcg_m is None or vcg_in != "measurement" else c_at + vcg_m
        dsail = dmeas + sum(w.kg for w in weights)
        xg = (dmeas * lcb + sum(w.kg * w.x_m for w in weights)) / dsail
        zg = None
        if zg_meas is not None:
            zg = (dmeas * zg_meas + sum(w.kg * (float(meas_plane.c(w.x_m)) + w.z_m)
                                        for w in weights)) / dsail
        sail_plane = plane_at_volume(sh, dsail / RHO_WATER, xg, zg)
        if vcg_m is not None and vcg_in == "sailing":
            zg = float(sail_plane.c(xg)) + vcg_m
        sail = TrimState(plane=sail_plane, hydro=upright(sh, sail_plane),
                         displacement_kg=dsail, lcg_m=xg, vcg_m=zg)
        meas = TrimState(plane=meas_plane, hydro=meas.hydro, displacement_kg=dmeas,
                         lcg_m=lcb, vcg_m=zg_meas)
    else:
        if fl.displacement_kg is not None:
            with np.errstate(all="ignore"):
                sail_plane = plane_at_volume(sh, fl.displacement_kg / RHO_WATER, fl.lcg_m, None)
            _check_plane(off, sh, sail_plane, "displacement_kg", fl.displacement_kg, " kg")
        else:
            z = fl.waterline_z_m if fl.waterline_z_m is not None else 0.0
            sail_plane = Plane(c0=z)
            _check_plane(off, sh, sail_plane, "waterline_z_m", z, " m")
        sail0 = _trim(sh, sail_plane, None)
        dsail = sail0.displacement_kg
        xg = sail0.hydro.lcb_m if fl.lcg_m is None else fl.lcg_m
        zg = None
        if vcg_m is not None and vcg_in == "sailing":
            zg = float(sail_plane.c(xg)) + vcg_m
        sail = TrimState(plane=sail_plane, hydro=sail0.hydro, displacement_kg=dsail,
                         lcg_m=xg, vcg_m=zg)
        # measurement trim: remove the ORC weights (they depend on LSM0: fixed point)
        lsm0 = _lsm0_fixed_point(sh, sail_plane, sail0.hydro.lwl_m)
        meas_plane = sail_plane
        for _ in range(4):
            lcb = xg
            cw = default_crew_kg(lsm0, dsail - 1.16 * 25.8 * lsm0**1.4262)
            dm_guess = dsail - 1.16 * cw
            weights = [Weight("crew", cw, lcb + 0.1 * lsm0, 0.05 * lsm0 + 0.36),
                       Weight("gear", min(0.16 * cw, 0.05 * dm_guess), lcb, 0.0)]
            if sails is not None:
                weights += sail_weights(sails, lsm0, lcb, None, sail0.hydro.tmax_m)
            dmeas = dsail - sum(w.kg for w in weights)
            if not dmeas > 0.05 * dsail:
                from yachtsim.forces.errors import UserError

                raise UserError(f"{off.source}: displacement_kg = {dsail:g}: less than the ORC "
                                "measurement-trim weights it must carry ("
                                + ", ".join(f"{w.name} {w.kg:.4g} kg" for w in weights)
                                + "; ORC 4.2.2)")
            xgm = (dsail * xg - sum(w.kg * w.x_m for w in weights)) / dmeas
            with np.errstate(all="ignore"):
                meas_plane = plane_at_volume(sh, dmeas / RHO_WATER, xgm, None)
            _check_plane(off, sh, meas_plane, "displacement_kg", dsail, " kg")
            new = _lsm0_fixed_point(sh, meas_plane, lsm0)
            if abs(new - lsm0) < 1e-6 * lsm0:
                lsm0 = new
                break
            lsm0 = new
        zgm = None
        if zg is not None:
            zgm = (dsail * zg - sum(w.kg * (float(meas_plane.c(w.x_m)) + w.z_m)
                                    for w in weights)) / dmeas
        meas = TrimState(plane=meas_plane, hydro=upright(sh, meas_plane),
                         displacement_kg=dmeas, lcg_m=xgm, vcg_m=zgm)
    su = sail.hydro
    lsm1 = lsm(sh, sail.plane, 0.3, lsm0)
    lvr = lsm1 / su.volume_canoe_m3 ** (1.0 / 3.0)
    p4 = sunk_plane(sail.plane, lsm1, lvr, "lsm4", su.x_fwd_m, su.x_aft_m)
    p6 = sunk_plane(sail.plane, lsm1, lvr, "lsm6", su.x_fwd_m, su.x_aft_m)
    lsm4 = lsm(sh, p4, 0.4, lsm0)
    lsm6 = lsm(sh, p6, 0.45, lsm0)
    ratios = {
        "lsm1_ratio_xya": lsm(sh, sail.plane, 0.3, lsm0, a=0.0) / lsm1,
        "lsm4_ratio_xya": lsm(sh, p4, 0.4, lsm0, a=0.0) / lsm4,
        "lsm1_ratio_xyb": lsm(sh, sail.plane, 0.3, lsm0, a=0.0, l_exp=2.5)
        / lsm(sh, sail.plane, 0.3, lsm0, l_exp=2.5),
        "lsm4_ratio_xyb": lsm(sh, p4, 0.4, lsm0, a=0.0, l_exp=2.5)
        / lsm(sh, p4, 0.4, lsm0, l_exp=2.5),
    }
    bd = beam_depth(sh, sail.plane, lsm0)
    md = mhsd(sh, sail.plane, bd.btr, centreboard)
    tr = transom(sh, sail.plane, lsm0, lsm1, su.x_aft_m, su.lwl_m)
    strips = {name: appendage_strips(sh, sail.plane, name) for name in ("keel", "rudder")
              if sh.component(name) is not None}
    gz = None
    if with_gz and sail.vcg_m is not None:
        gz = gz_curve(sh.full, dsail / RHO_WATER, sail.lcg_m, sail.vcg_m, heel_deg=heel_deg)
        if not np.all(gz.converged):
            bad = [f"{h:g}" for h, ok in zip(gz.heel_deg, gz.converged, strict=True) if not ok]
            notes.append("GZ flotation did not converge at heel " + ", ".join(bad) + " deg")
    i_s = int(np.flatnonzero(np.isfinite(sh.full.zmin))[0])
    fb_f = float(sh.sheer_z[i_s] - sail.plane.c(sh.x[i_s]))
    fb_a = float(sh.sheer_z[-1] - sail.plane.c(sh.x[-1]))
    if not math.isfinite(lsm1):
        notes.append("LSM1 is not finite: is the hull immersed?")
    return LppResult(source=off.source, loa_m=sh.loa_m, bmax_m=sh.bmax_m, measurement=meas,
                     sailing=sail, weights=tuple(weights), lsm0_m=lsm0, lsm1_m=lsm1,
                     lsm4_m=lsm4, lsm6_m=lsm6, lvr=lvr, ratios=ratios, beam_depth=bd,
                     mhsd=md, transom=tr, strips=strips, stripped=sh, gz=gz,
                     freeboard_fwd_m=fb_f, freeboard_aft_m=fb_a, notes=tuple(notes))


def heeled_freeboard(res: LppResult, heel_deg: float) -> dict[str, np.ndarray | float]:
    """Sheer height above the water at every station with the boat heeled ``heel_deg``
    (sailing displacement, free to trim and sink; G as in sailing trim, or on the LCB):
    ``x_m`` (file x), ``lee_m``, ``windward_m`` and the projected lateral area of the hull
    above the water ``profile_area_m2`` (for windage)."""
    from yachtsim.forces.lines.stability import float_free
    from yachtsim.forces.lines.stability import heeled_freeboard as _hf

    sh = res.stripped
    fl = float_free(sh.full, res.sailing.displacement_kg / RHO_WATER, res.sailing.lcg_m,
                    res.sailing.vcg_m, np.radians([heel_deg]))
    return _hf(sh.full, sh.sheer_y, sh.sheer_z, fl, 0)


def _rotated(sec, phi: float):
    """Sections with the heel taken out: z' = cos(phi) z - sin(phi) y is the height above
    the heeled water plane's parallel, y' = cos(phi) y + sin(phi) z."""
    from yachtsim.forces.lines.sections import Sections

    c, s = math.cos(phi), math.sin(phi)
    e = sec.edges
    y1, z1, y2, z2 = e[..., 0], e[..., 1], e[..., 2], e[..., 3]
    rot = np.stack([c * y1 + s * z1, c * z1 - s * y1, c * y2 + s * z2, c * z2 - s * y2], -1)
    real = np.hypot(y2 - y1, z2 - z1) > 0
    zz = np.where(real, np.minimum(rot[..., 1], rot[..., 3]), np.inf)
    zt = np.where(real, np.maximum(rot[..., 1], rot[..., 3]), -np.inf)
    yy = np.where(real, np.maximum(np.abs(rot[..., 0]), np.abs(rot[..., 2])), 0.0)
    return Sections(sec.x, rot, sec.surf, sec.pieces, zz.min(-1), zt.max(-1), yy.max(-1))


def heeled_parameters(res: LppResult, heel_deg) -> dict[str, np.ndarray]:
    """The hull parameters of the resistance model recomputed heeled (ORC 6.4), sailing
    displacement, free to trim and sink: canoe volume, waterline length, waterplane area,
    wetted area, LSM1, LVR, B, T, BTR, AMS2 per heel angle (degrees in, arrays out).

    Heeled, the sections are rotated so the water line is horizontal; B uses the second
    moment of each attenuated section about its own centroid (about the centreline when
    upright); the wetted area is the immersed girth integrated along x scaled by the upright
    ratio of the triangulated area to that girth integral (the longitudinal slope).
    """
    from dataclasses import replace

    from yachtsim.forces.lines.hydrostatics import waterline_ends, with_ends
    from yachtsim.forces.lines.lengths import _simpson
    from yachtsim.forces.lines.sections import (
        attenuated,
        breadth,
        clip_moments,
        dense,
        smooth_integral,
    )
    from yachtsim.forces.lines.stability import float_free

    sh = res.stripped
    heels = np.atleast_1d(np.asarray(heel_deg, float))
    fl = float_free(sh.full, res.sailing.displacement_kg / RHO_WATER, res.sailing.lcg_m,
                    res.sailing.vcg_m, np.radians(heels))
    up = res.sailing
    g_up = float(trapz_girth(sh, up.plane))
    ratio = up.hydro.wetted_canoe_m2 / g_up if g_up > 0 else 1.0
    keys = ("volume_canoe_m3", "lwl_m", "awp_m2", "wetted_area_m2", "lsm1_m", "lvr", "b_eff_m",
            "t_eff_m", "btr", "ams2_m2")
    out: dict[str, np.ndarray] = {k: np.zeros(heels.size) for k in keys}
    out["heel_deg"] = heels
    out["converged"] = fl.converged
    kappa = 10.0 / res.lsm0_m
    for j, ph in enumerate(np.radians(heels)):
        nrm = math.sqrt(1.0 + fl.tau[j] ** 2)
        plane = Plane(c0=float(fl.c0[j]), tau=float(fl.tau[j]), x_ref=fl.x_ref)
        rsh = replace(sh, canoe=_rotated(sh.canoe, ph), full=_rotated(sh.full, ph))
        c = plane.c(sh.x)
        a = clip_moments(rsh.canoe, 1.0, 0.0, c)[0]
        b = breadth(rsh.canoe, 1.0, 0.0, c)
        xf, xa, wet = waterline_ends(rsh.canoe, rsh.full, plane)
        xs, (ae, be) = with_ends(sh.x, [a, b], xf, xa, wet)
        vol = float(smooth_integral(ae, xs))
        i0 = attenuated(rsh.canoe, c, kappa, 0)
        i1 = attenuated(rsh.canoe, c, kappa, 1)
        i2 = attenuated(rsh.canoe, c, kappa, 2)
        i2c = np.where(i0 > 1e-12, i2 - i1 * i1 / np.where(i0 > 1e-12, i0, 1.0), 0.0)
        _, (v0, v2) = with_ends(sh.x, [i0, i2c], xf, xa, wet)
        xd, d0 = dense(v0, xs, 16)
        _, d2 = dense(v2, xs, 16)
        bb = 3.45 * math.sqrt(max(2.0 * _simpson(d2, xd) / _simpson(d0, xd), 0.0))
        ams2 = float(max(d0.max(), i0.max()))
        tt = 2.07 * ams2 / bb if bb > 0 else float("nan")
        l1 = lsm(rsh, plane, 0.3, res.lsm0_m)
        wet_g = float(trapz_girth(rsh, plane))
        vals = (vol, xa - xf, float(smooth_integral(be, xs)) * nrm, wet_g * ratio, l1,
                l1 / vol ** (1 / 3), bb, tt, bb / tt, ams2)
        for k, v in zip(keys, vals, strict=True):
            out[k][j] = v
    return out


def trapz_girth(sh: StrippedHull, plane: Plane) -> float:
    """Immersed girth of the canoe body integrated along x (no longitudinal slope)."""
    from yachtsim.forces.lines.hydrostatics import waterline_ends, with_ends
    from yachtsim.forces.lines.sections import girth, smooth_integral

    c = plane.c(sh.x)
    g = girth(sh.canoe, c)
    xf, xa, wet = waterline_ends(sh.canoe, sh.full, plane)
    xs, (ge,) = with_ends(sh.x, [g], xf, xa, wet)
    return float(smooth_integral(ge, xs))
