"""Immersed-transom drag, ORC VPP section 6.6 (eqs. 6.45-6.59).

Wave height at the end of the static waterline (6.45-6.48), the two stern-flow regimes
(6.49-6.54), the wave height at the real transom (6.55-6.57), the immersed transom area and
Hoerner's base drag (6.59).

Deviations (stated in docs/hydro.md):
* ``log`` in eq. 6.47 is the natural log (a1 = 0 at Fn 0.2, where the a2 separation term of
  6.50 starts).
* Regime 2 (6.52-6.54): the degradation factor a4 steps 0.25/0.5/0.75/1 over the Fn indices
  after a2 reaches 1; here it ramps continuously from 0 at that Fn to 1 at +0.1 (four 0.025
  steps), so the drag is continuous across the regime change.
* The transom geometry of a main-dimension boat is its waterline beam ``transom_beam_m`` and
  immersion at rest ``transom_depth_m``; the immersed area is ``0.7 beam x depth`` (a
  V-shaped transom section; ORC integrates the offsets).
* Eq. 6.59 is printed garbled; Hoerner's base-drag formula is used:
  ``Cd_tr = 0.029 (A_tr / AMS1)^1.5 / sqrt(Cd_hull)`` on AMS1, ``Cd_hull = Rf / (q AMS1)``.
* The crew-forward trim (2012) is applied: the transom is raised by the trim of a crew shift
  forward, in steps of 0.01 LSM1 up to 0.15 LSM1, until there is no immersion at Fn 0.35.
"""

from __future__ import annotations

import numpy as np


def vlr_mult(volume_m3: float, lsm1_m: float) -> float:
    """ORC eq. 6.46."""
    return 2.1 * (volume_m3 ** (1.0 / 3.0) / lsm1_m) ** 1.5


def wave_height_wl_end(fn: np.ndarray, volume_m3: float, lsm1_m: float) -> np.ndarray:
    """ORC eqs. 6.45-6.48: wave height at the end of the static waterline (m), >= 0."""
    vm = vlr_mult(volume_m3, lsm1_m)
    a1 = np.maximum(1.233 * np.log(np.maximum(fn, 1e-6)) + 1.985, 0.0)
    c = min(vm / 0.15, 1.0)
    return a1 * vm / 10.0 * lsm1_m * c**5


def wave_height_std_overhang(fn: np.ndarray, wh_end: np.ndarray, volume_m3: float,
                             lsm1_m: float) -> np.ndarray:
    """ORC eqs. 6.49-6.54: wave height at the standard overhang length 0.135 LSM1."""
    vm = vlr_mult(volume_m3, lsm1_m)
    sep = 0.30 + (0.115 / vm) ** 4  # 6.51
    raw = 56.0 * np.maximum(fn - 0.20, 0.0) ** 1.75 * sep
    a2 = np.minimum(raw, 1.0)  # 6.50
    regime1 = wh_end * (1.0 - 1.0 / np.maximum(a2, 1e-6))  # 6.49
    # Fn at which a2 reaches 1
    fn_i = 0.20 + (1.0 / (56.0 * sep)) ** (1.0 / 1.75)
    a3 = (1.1 - fn) / 0.975  # 6.53
    a4 = np.clip((fn - fn_i) / 0.1, 0.0, 1.0)  # 6.54, made continuous
    regime2 = wh_end * a3 * a4  # 6.52
    return np.where(raw >= 1.0, regime2, np.maximum(regime1, -10.0 * lsm1_m))


def transom_immersion(fn: np.ndarray, volume_m3: float, lsm1_m: float, overhang_m: float,
                      ztran_m: float) -> np.ndarray:
    """ORC eqs. 6.55-6.57: water height above the lower transom edge (m; <= 0: dry).

    ``ztran_m`` is the height of the transom's lower edge above the static waterplane
    (negative when immersed at rest), ``overhang_m`` = LSM5c - LSM1c (0 when immersed)."""
    wh_end = wave_height_wl_end(fn, volume_m3, lsm1_m)
    wh_std = wave_height_std_overhang(fn, wh_end, volume_m3, lsm1_m)
    dwh = wh_end - wh_std
    ref = 0.15 * lsm1_m
    wh_stern = dwh * (ref - overhang_m) / ref + wh_std - min(ztran_m, 0.0)
    return wh_stern - max(ztran_m, 0.0)


def transom_drag(q: np.ndarray, immersion_m: np.ndarray, transom_beam_m: float,
                 ams1_m2: float, rf_hull_n: np.ndarray) -> np.ndarray:
    """Hoerner base drag of the immersed transom (ORC 6.59, see module doc), N."""
    a_tr = 0.7 * transom_beam_m * np.maximum(immersion_m, 0.0)
    cd_hull = np.maximum(rf_hull_n / np.maximum(q * ams1_m2, 1e-9), 1e-4)
    cd_tr = 0.029 * (a_tr / ams1_m2) ** 1.5 / np.sqrt(cd_hull)
    return cd_tr * q * ams1_m2


def crew_trim_rise_m(crew_kg: float, shift_m: float, displacement_kg: float,
                     awp_m2: float, lwl_m: float, lcf_m: float) -> float:
    """Rise of the transom (m) for a crew shift forward ``shift_m``: trim moment over the
    longitudinal stiffness, ``I_L ~ 0.07 Awp LWL^2`` (typical yacht waterplane), times the
    lever from the centre of flotation to the stern."""
    il = 0.07 * awp_m2 * lwl_m**2
    vol = displacement_kg / 1025.0
    gml = il / vol
    trim = crew_kg * shift_m / (displacement_kg * gml)
    return trim * max(lwl_m - lcf_m, 0.0)
