"""A small analytic stand-in force model for the VPP solver tests (kept in tests, not vpp/).

Two sail sets ("main+jib" upwind, "main+asym" spinnaker) with smooth CL/CD(AWA) curves,
a flat-plate-like hull (friction + Froude-power residuary + induced drag), a GM-type
righting moment plus a crew moment linear in the crew position. The ``body`` view is the
same physics resolved in body axes with a keel and a rudder lifting linearly with leeway
and rudder angle, so ``balanced`` converges close to ``orc``.
"""

from __future__ import annotations

import math

import numpy as np
from yachtsim.forces.constants import RHO_AIR, RHO_WATER, G
from yachtsim.forces.wind import apparent_wind_orc
from yachtsim.vpp.model import BodyTerms, OrcTerms

AREA = np.array([100.0, 180.0])
ZCE = np.array([7.5, 9.0])
XCE = np.array([0.4, 1.2])  # ahead of the origin, m


class StandIn:
    sail_sets = ("main+jib", "main+asym")
    kinds = ("upwind", "spinnaker")

    def __init__(self, disp_kg: float = 6500.0, lwl_m: float = 11.9) -> None:
        self.flat_min = np.array([0.42, 0.42])
        self.reef_min = np.array([0.25, 0.85])
        self.displacement_kg = disp_kg
        self.lwl_m = lwl_m
        self.rm4_m = 0.43 * 2.3
        self.calls = 0
        self.points = 0

    # --- shared physics -------------------------------------------------------------------
    def _aero(self, s, tws, twa, vs, heel, flat, reef):
        s = np.asarray(s)
        zce = ZCE[s] * reef
        aws, awa = apparent_wind_orc(tws, np.abs(twa), vs, heel, z_m=zce)
        spin = s == 1
        cl_j = 1.45 * (1 - np.exp(-(awa / 0.30) ** 2)) * (1 - 0.6 * (awa / math.pi) ** 2)
        cl_s = 1.30 * (1 - np.exp(-(awa / 0.80) ** 2)) * (1 - 0.9 * (awa / math.pi) ** 2)
        cl = flat * np.where(spin, cl_s, cl_j)
        cd = np.where(spin, 0.10 + 0.6 * awa / math.pi + 0.06 * cl**2,
                      0.04 + 0.25 * awa / math.pi + 0.09 * cl**2)
        q = 0.5 * RHO_AIR * aws**2 * AREA[s] * reef**2
        drive = q * (cl * np.sin(awa) - cd * np.cos(awa))
        fha = q * (cl * np.cos(awa) + cd * np.sin(awa))
        return drive, fha, fha * zce, aws, awa

    def _drag(self, vs, heel, fha):
        qw = 0.5 * RHO_WATER * vs**2
        fn = vs / math.sqrt(G * self.lwl_m)
        w = self.displacement_kg * G
        rf = qw * 28.0 * 0.0035 * (1 + 0.3 * np.sin(heel))
        rr = w * 0.012 * (fn / 0.35) ** 6 * (1 + 0.6 * heel)
        ri = fha**2 / (qw * math.pi * 2.0**2 + 1e-9 + 50.0)
        return rf + rr + ri

    def _rm(self, heel, crew):
        w = self.displacement_kg * G
        return w * 1.1 * np.sin(heel) * (1 - 0.3 * np.sin(heel) ** 2) \
            + crew * 700.0 * G * 1.6 * np.cos(heel)

    def orc(self, sail_set, tws_ms, twa_rad, vs_ms, heel_rad, flat, reef, crew):
        self.calls += 1
        self.points += np.size(vs_ms)
        drive, fha, hma, aws, awa = self._aero(sail_set, tws_ms, twa_rad, vs_ms, heel_rad,
                                               flat, reef)
        qw = 0.5 * RHO_WATER * np.maximum(vs_ms, 1e-3) ** 2
        return OrcTerms(drive_N=drive, drag_N=self._drag(vs_ms, heel_rad, fha),
                        heeling_moment_Nm=hma + self.rm4_m * fha,
                        righting_moment_Nm=self._rm(heel_rad, crew), heeling_force_N=fha,
                        leeway_rad=fha / (qw * 4.0 * 3.0), aws_ms=aws, awa_rad=awa)

    def body(self, sail_set, tws_ms, twa_rad, u_ms, v_ms, phi_rad, rudder_rad, flat, reef,
             crew):
        self.calls += 1
        self.points += np.size(u_ms)
        tack = np.where(np.asarray(twa_rad) >= 0, 1.0, -1.0)
        heel = np.maximum(-tack * phi_rad, 0.0)
        vs = np.hypot(u_ms, v_ms)
        drive, fha, hma, aws, awa = self._aero(sail_set, tws_ms, twa_rad, vs, heel, flat,
                                               reef)
        s = np.asarray(sail_set)
        qw = 0.5 * RHO_WATER * np.maximum(u_ms, 1e-3) ** 2
        beta = v_ms / np.maximum(u_ms, 1e-3)
        fy_k = -qw * 4.0 * 2.4 * beta
        fy_r = -qw * 4.0 * 0.6 * (beta + rudder_rad)
        side = fy_k + fy_r
        drag = self._drag(vs, heel, side) + qw * 0.6 * 0.3 * rudder_rad**2
        fy_a = -tack * fha
        x = drive - drag
        y = fy_a + side
        k = -(hma * tack) - self.rm4_m * side + tack * self._rm(heel, crew)
        n = XCE[s] * fy_a - 0.3 * fy_k - 5.0 * fy_r
        return BodyTerms(X_N=x, Y_N=y, K_Nm=k, N_Nm=n, aws_ms=aws, awa_rad=awa)


def test_standin_mirror_and_zero_wind():
    m = StandIn()
    a = m.body(0, 6.0, 0.8, 3.0, -0.1, -0.2, 0.02, 1.0, 1.0, 1.0)
    b = m.body(0, 6.0, -0.8, 3.0, 0.1, 0.2, -0.02, 1.0, 1.0, 1.0)
    assert a.X_N == b.X_N and a.Y_N == -b.Y_N and a.K_Nm == -b.K_Nm and a.N_Nm == -b.N_Nm
    t = m.orc(0, 0.0, 0.8, 0.0, 0.0, 1.0, 1.0, 0.0)
    assert abs(t.drive_N) < 1e-12 and abs(t.heeling_moment_Nm) < 1e-12
