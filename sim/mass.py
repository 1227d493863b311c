"""Rigid-body mass matrix and added-mass estimates from the boat's geometry.

Body origin = centre of gravity, so ``M_RB = diag(m, m, m, Ixx, Iyy, Izz)`` (products of inertia
neglected; a yacht is port/starboard symmetric and Ixz is small). Added mass ``M_A`` (Fossen's
``-X_udot`` ... as a positive 6x6 matrix about the CG) is the sum of element contributions
``a g g^T``, ``g`` being the element's kinematic vector (velocity of the element per unit of
each nu component), which gives the sway-roll-yaw couplings of a deep keel for free:

* **Surge** (whole hull): Soding (1982) ``A11 = 2.7 rho V^(5/3) / L^2`` (MSS addedMassSurge).
* **Hull sway and heave**: strip theory with Lewis-form sections (Lewis 1929; coefficients as in
  Journee & Massie, *Offshore Hydromechanics* 2001, section 4.2): for each section with beam
  ``b``, draft ``t`` and area coefficient ``sigma``, the Lewis parameters ``a1, a3`` follow from
  ``H = b/(2 t)`` and ``sigma``; the infinite-frequency (double-body) 2-D added masses are
  ``a33 = rho pi b^2 / 8 C33``, ``C33 = ((1 + a1)^2 + 3 a3^2) / (1 + a1 + a3)^2`` and
  ``a22 = rho pi t^2 / 2 C22``, ``C22 = ((1 - a1)^2 + 3 a3^2) / (1 - a1 + a3)^2`` (the same
  mapping turned by 90 deg). The section's sway force acts 0.42 t below the waterline (centroid
  depth of an elliptic half section), which gives the hull's roll added inertia and sway-roll
  coupling. Strip sums are multiplied by a 3-D end correction: Lamb's lateral coefficient
  ``k2`` of a prolate spheroid of length/diameter ``LWL/(2 Tc)`` (sway: the double body) and
  ``LWL/BWL`` (heave, pitch).
* **Keel, rudder, boards**: flat-plate added mass (DNV-RP-H103 (2011) Table A-2, rectangular
  plate ``A = CA rho pi/4 a^2 b``) for the fin mirrored in the hull (``b/a = 2 span/chord``),
  halved, i.e. per strip ``CA rho pi c^2 / 4 ds``; roll and yaw follow from the strip levers.
* **Bulb**: prolate spheroid, Lamb's ``k1`` (axial) and ``k2`` (lateral) times ``rho V``.
* **Aerodynamic added mass**: none (as Binns et al. 2008).

Every diagonal term can be overridden by the boat file (``[dynamics]``: ``x_udot_kg``,
``y_vdot_kg``, ``z_wdot_kg``, ``k_pdot_kgm2``, ``m_qdot_kgm2``, ``n_rdot_kgm2``); the estimated
coupling terms are kept.

Mass properties (``[mass]`` table, defaults documented in :class:`forces.boat.MassProperties`):
mass = ``mass_kg`` or the hull displacement; LCG = LCB; VCG from the GM of the stability input
and the metacentre height ``KM = z_B + BM`` of the hull sections; radii of gyration: roll
0.38 BMAX, pitch and yaw 0.25 LOA (typical of yachts, e.g. Larsson & Eliasson ch. 12).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from yachtsim.forces.boat import Boat, HullParameters
from yachtsim.forces.constants import RHO_WATER
from yachtsim.forces.errors import UserError
from yachtsim.forces.hydro.added_mass import (
    lamb_k,
    lewis_c22_c33,
    lewis_coefficients,
    surge_added_mass_kg,
    sway_strips_kg,
)
from yachtsim.sim.geometry import Bulb, FinStrips, HullSections, fins, hull_sections, to_body

__all__ = ["MassModel", "build_mass", "lamb_k", "lewis_coefficients", "metacentre", "plate_ca"]

# DNV-RP-H103 (2011) App. A Table A-2: rectangular flat plate, b/a -> CA
_DNV_BA = np.array([1.00, 1.25, 1.50, 1.59, 2.00, 2.50, 3.00, 3.17, 4.00, 5.00, 6.25, 8.00,
                    10.0, 1e6])
_DNV_CA = np.array([0.579, 0.642, 0.690, 0.704, 0.757, 0.801, 0.830, 0.840, 0.872, 0.897,
                    0.917, 0.934, 0.947, 1.000])


def plate_ca(b_over_a: float) -> float:
    """DNV-RP-H103 Table A-2 added-mass coefficient of a rectangular plate (b/a >= 1)."""
    r = max(b_over_a, 1.0 / b_over_a)
    return float(np.interp(np.log(r), np.log(_DNV_BA), _DNV_CA))


@dataclass(frozen=True)
class MassModel:
    mass_kg: float
    x_cg_m: float  # boat-file axes: aft of FP
    z_cg_m: float  # above the waterline
    inertia_kgm2: tuple[float, float, float]
    m_rb: NDArray
    m_a: NDArray
    m_total: NDArray
    m_inv: NDArray
    gm_m: float
    km_m: float
    parts: dict = field(default_factory=dict)  # name -> 6x6 contribution (for docs/tests)
    notes: tuple[str, ...] = ()

    @property
    def added(self) -> dict[str, float]:
        """Diagonal added masses by name (kg, kg m^2)."""
        names = ("x_udot_kg", "y_vdot_kg", "z_wdot_kg", "k_pdot_kgm2", "m_qdot_kgm2",
                 "n_rdot_kgm2")
        return {n: float(self.m_a[i, i]) for i, n in enumerate(names)}


def _contrib(a: NDArray | float, g: NDArray) -> NDArray:
    """sum_i a_i g_i g_i^T; g shape (n, 6)."""
    a = np.broadcast_to(np.asarray(a, dtype=float), g.shape[:1])
    return np.einsum("i,ij,ik->jk", a, g, g)


def metacentre(hp: HullParameters, sec: HullSections) -> tuple[float, float]:
    """(z_B, BM) of the canoe body from the sections: centroid 0.42 t below the waterline."""
    zb = float(-np.sum(sec.area_m2 * 0.424 * sec.draft_m) / max(np.sum(sec.area_m2), 1e-12))
    it = float(np.sum(sec.beam_m**3) / 12.0 * sec.dx_m)
    return zb, it / hp.volume_m3


def build_mass(boat: Boat, hp: HullParameters, gm_m: float) -> MassModel:
    """Mass, CG, inertia and added-mass matrices about the CG (see the module docstring)."""
    notes: list[str] = []
    mp = boat.mass
    m = mp.mass_kg if mp.mass_kg is not None else hp.displacement_kg
    x_cg = mp.lcg_m if mp.lcg_m is not None else hp.lcb_m
    sec = hull_sections(hp)
    zb, bm = metacentre(hp, sec)
    km = zb + bm
    if mp.vcg_m is not None:
        z_cg = mp.vcg_m
    elif boat.stability.vcg_m is not None:
        z_cg = boat.stability.vcg_m
    else:
        z_cg = km - gm_m
        notes.append(f"VCG {z_cg:+.2f} m = KM {km:.2f} m - GM {gm_m:.2f} m (from the GZ input)")
    r_roll = mp.r_roll_m if mp.r_roll_m is not None else 0.38 * hp.beam_max_m
    r_pitch = mp.r_pitch_m if mp.r_pitch_m is not None else 0.25 * hp.loa_m
    r_yaw = mp.r_yaw_m if mp.r_yaw_m is not None else r_pitch
    ixx, iyy, izz = m * r_roll**2, m * r_pitch**2, m * r_yaw**2
    m_rb = np.diag([m, m, m, ixx, iyy, izz])

    rho = RHO_WATER
    parts: dict[str, NDArray] = {}
    # --- surge (Soding 1982) ---
    a11 = surge_added_mass_kg(hp, rho)
    xh_b, zh_b = to_body(hp.lcb_m, -0.424 * hp.tc_m, x_cg, z_cg)
    parts["hull_surge"] = _contrib(a11, np.array([[1.0, 0, 0, 0, float(zh_b), 0]]))
    # --- hull sway / heave, Lewis strips (forces.hydro.added_mass) ---
    _, c33 = lewis_c22_c33(sec)
    j_heave = lamb_k(hp.lwl_m, hp.bwl_m)[1]
    a22 = sway_strips_kg(hp, sec, rho)
    a33 = rho * np.pi * sec.beam_m**2 / 8.0 * c33 * sec.dx_m * j_heave
    xb, zs_b = to_body(sec.x_m, -0.424 * sec.draft_m, x_cg, z_cg)
    n = xb.size
    g2 = np.zeros((n, 6))
    g2[:, 1] = 1.0
    g2[:, 3] = -zs_b
    g2[:, 5] = xb
    parts["hull_sway"] = _contrib(a22, g2)
    g3 = np.zeros((n, 6))
    g3[:, 2] = 1.0
    g3[:, 4] = -xb
    parts["hull_heave"] = _contrib(a33, g3)
    # --- fins ---
    fin_list, bulb = fins(boat, hp)
    for f in fin_list:
        parts[f.name] = _fin_added_mass(f, x_cg, z_cg)
    if bulb is not None:
        parts["bulb"] = _bulb_added_mass(bulb, x_cg, z_cg)
    m_a = sum(parts.values())
    m_a = 0.5 * (m_a + m_a.T)
    d = boat.dynamics
    for i, val in enumerate((d.x_udot_kg, d.y_vdot_kg, d.z_wdot_kg, d.k_pdot_kgm2,
                             d.m_qdot_kgm2, d.n_rdot_kgm2)):
        if val is not None:
            m_a[i, i] = val
            notes.append(f"added-mass diagonal {i} overridden by the boat file")
    m_tot = m_rb + m_a
    try:
        np.linalg.cholesky(m_tot)
    except np.linalg.LinAlgError:
        raise UserError(f"{boat.source_file}: dynamics: the added-mass overrides make the mass "
                        "matrix indefinite: raise the diagonal values") from None
    return MassModel(mass_kg=m, x_cg_m=x_cg, z_cg_m=z_cg, inertia_kgm2=(ixx, iyy, izz),
                     m_rb=m_rb, m_a=m_a, m_total=m_tot, m_inv=np.linalg.inv(m_tot), gm_m=gm_m,
                     km_m=km, parts=parts, notes=tuple(notes))


def _fin_added_mass(f: FinStrips, x_cg: float, z_cg: float) -> NDArray:
    mean_chord = f.area_m2 / f.span_m
    ca = plate_ca(2.0 * f.span_m / mean_chord)
    a = ca * RHO_WATER * np.pi * f.chord_m**2 / 4.0 * f.ds_m * f.count
    xb, zb = to_body(f.x_qc_m + 0.25 * f.chord_m, f.z_m, x_cg, z_cg)  # mid-chord
    g = np.zeros((xb.size, 6))
    g[:, 1] = 1.0
    g[:, 3] = -zb
    g[:, 5] = xb
    return _contrib(a, g)


def _bulb_added_mass(b: Bulb, x_cg: float, z_cg: float) -> NDArray:
    k1, k2 = lamb_k(b.length_m, 0.5 * (b.width_m + b.height_m))
    vol = b.volume_m3
    xb, zb = to_body(b.x_m, b.z_m, x_cg, z_cg)
    xb, zb = float(xb), float(zb)
    out = _contrib(k1 * RHO_WATER * vol, np.array([[1.0, 0, 0, 0, zb, 0]]))
    out = out + _contrib(k2 * RHO_WATER * vol, np.array([[0, 1.0, 0, -zb, 0, xb]]))
    out = out + _contrib(k2 * RHO_WATER * vol, np.array([[0, 0, 1.0, 0, -xb, 0]]))
    return out
