"""Single-sail coefficient tables (ORC Tables 5.1-5.9) and their selection (Tables 5.2, 5.5).

Each sail's final table (the L/H/M blend, low-tech and furling deltas, battens, the
HHW/HLP interpolation of Table 5.9: all applied at the table's own breakpoints) is joined by
PCHIP (``forces.interp``: C1, never overshooting a tabulated value, so no trim or angle
optimum sticks to a table breakpoint) and stored once on the 1-degree grid
:data:`AWA_GRID_DEG` (0 ... 180 deg) as values and slopes. All breakpoints of Tables
5.1-5.9 are whole degrees, so the cubic Hermite on this grid IS the PCHIP of the original
table (outside a table's range the end value is held). Run time needs one gather per call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from yachtsim.forces import interp
from yachtsim.forces.boat.model import RigConfig

AWA_GRID_DEG = np.arange(0.0, 181.0, 1.0)
"""Common AWA grid of every coefficient table, degrees."""


def on_grid(beta_deg: list[float] | np.ndarray, values: list[float] | np.ndarray) -> np.ndarray:
    """The PCHIP of a table at the nodes of :data:`AWA_GRID_DEG` (ends held)."""
    return interp.on_uniform_grid(np.asarray(beta_deg, float), np.asarray(values, float),
                                  AWA_GRID_DEG)[0]


def on_grid_slopes(beta_deg: list[float] | np.ndarray,
                   values: list[float] | np.ndarray) -> np.ndarray:
    """Its slopes (per degree) at the same nodes (0 outside the table)."""
    return interp.on_uniform_grid(np.asarray(beta_deg, float), np.asarray(values, float),
                                  AWA_GRID_DEG)[1]


def _coeffs(beta: Any, cl: Any, cd: Any, kp: float, label: str) -> SailCoefficients:
    b = np.asarray(beta, float)
    return SailCoefficients(on_grid(b, cl), on_grid(b, cd), kp, label,
                            on_grid_slopes(b, cl), on_grid_slopes(b, cd))


# ---- Table 5.1: mainsail -----------------------------------------------------------------
KP_MAIN = 0.01379
MAIN_BETA = [0, 7, 9, 12, 28, 60, 90, 120, 150, 180]
MAIN_CD_LOW = [0.04310, 0.02586, 0.02328, 0.02328, 0.03259, 0.11302, 0.38250, 0.96888,
               1.31578, 1.34483]
MAIN_CL_LOW = [0.00000, 0.86207, 1.05172, 1.16379, 1.34698, 1.35345, 1.26724, 0.93103,
               0.38793, -0.11207]
MAIN_CD_HI = [0.03448, 0.01724, 0.01466, 0.01466, 0.02586, 0.11302, 0.38250, 0.96888,
              1.31578, 1.34483]
MAIN_CL_HI = [0.00000, 0.94828, 1.13793, 1.25000, 1.42681, 1.38319, 1.26724, 0.93103,
              0.38793, -0.11207]
# ---- Table 5.3: mainsail low-tech credit (2016: 33 % of 2015) ---------------------------
MAIN_LOWTECH_DCD = [0.0028, 0.0028, 0.0028, 0.0028, 0.0028, 0.0, 0.0, 0.0, 0.0, 0.0]
MAIN_LOWTECH_DCL = [0.0000, 0.0284, 0.0284, 0.0284, 0.0284, 0.0085, 0.0, 0.0, 0.0, 0.0]
# ---- Table 5.4: jib / genoa --------------------------------------------------------------
KP_JIB = 0.016
JIB_BETA = [7, 15, 20, 27, 50, 60, 100, 150, 180]
JIB_CD = [0.05000, 0.03200, 0.03100, 0.03700, 0.25000, 0.35000, 0.73000, 0.95000, 0.90000]
JIB_CL_LOW = [0.00000, 1.00000, 1.37500, 1.45000, 1.45000, 1.25000, 0.40000, 0.00000, -0.10000]
JIB_CL_HI = [0.00000, 1.10000, 1.47500, 1.50000, 1.45000, 1.25000, 0.40000, 0.00000, -0.10000]
# roller-furling genoa lift reduction (5.2.2); low-tech jib credit = 33 % of it
JIB_FURL_DCL = [0.0, 0.10, 0.10, 0.05, 0.00, 0.00, 0.0, 0.0, 0.0]
JIB_LOWTECH_FRACTION = 0.33
# ---- Tables 5.6-5.8: spinnakers ---------------------------------------------------------
SPI_BETA = [28, 41, 50, 60, 67, 75, 100, 115, 130, 150, 170, 180]
KP_SYM = 0.02639
SYM_CD = [0.18194, 0.26744, 0.33721, 0.41724, 0.46512, 0.50616, 0.58824, 0.61500, 0.63600,
          0.65000, 0.65000, 0.63954]
SYM_CL = [-0.02360, 0.65965, 0.86143, 0.99180, 1.02600, 1.02600, 0.92000, 0.80500, 0.63500,
          0.36000, 0.11000, 0.00000]
KP_ASC = 0.02648
ASC_CD = [0.15405, 0.23925, 0.30877, 0.38852, 0.43624, 0.47713, 0.54530, 0.56574, 0.47500,
          0.35200, 0.29000, 0.26200]
ASC_CL = [0.01738, 0.69825, 0.89933, 1.04000, 1.07200, 1.07500, 0.98500, 0.80500, 0.37200,
          0.10000, 0.02000, 0.00000]
KP_ASP = 0.02648
ASP_CD = [0.15405, 0.23925, 0.30877, 0.38852, 0.43624, 0.47713, 0.54530, 0.58500, 0.62000,
          0.65000, 0.65000, 0.63954]
ASP_CL = [0.01738, 0.69825, 0.89933, 1.04000, 1.07200, 1.07500, 0.98500, 0.84000, 0.64700,
          0.36000, 0.11000, 0.00000]
# ---- Table 5.9: headsails set flying ----------------------------------------------------
FHS_RATIOS = np.array([0.50, 0.55, 0.625, 0.73, 0.807, 0.85])
_FHS_TEXT = """
7 0.000 0.050 0.000 0.050 0.000 0.050 0.000 0.050 -0.194 0.049 -0.380 0.048 1.000 0.830
15 1.050 0.032 0.800 0.037 0.630 0.044 0.350 0.050 -0.078 0.068 -0.314 0.081 1.028 0.830
20 1.425 0.031 1.210 0.035 0.960 0.045 0.620 0.055 0.165 0.087 -0.247 0.105 1.040 0.830
27 1.500 0.037 1.420 0.045 1.315 0.060 0.980 0.077 0.601 0.126 -0.029 0.147 1.055 0.830
35 1.505 0.090 1.485 0.075 1.440 0.095 1.150 0.130 0.902 0.184 0.410 0.200 1.060 0.830
41 1.505 0.145 1.510 0.105 1.475 0.135 1.220 0.170 1.028 0.223 0.698 0.239 1.060 0.880
45 1.498 0.190 1.515 0.140 1.480 0.165 1.265 0.200 1.082 0.252 0.805 0.267 1.058 0.880
50 1.465 0.245 1.505 0.185 1.460 0.205 1.300 0.240 1.140 0.291 0.899 0.309 1.056 0.880
53 1.418 0.280 1.490 0.215 1.450 0.235 1.310 0.265 1.160 0.315 0.945 0.333 1.055 0.880
60 1.267 0.355 1.320 0.280 1.400 0.295 1.300 0.320 1.185 0.369 1.040 0.389 1.055 0.930
67 1.100 0.430 1.160 0.335 1.265 0.355 1.270 0.385 1.180 0.422 1.072 0.436 1.055 0.970
70 1.025 0.460 1.090 0.360 1.200 0.380 1.255 0.410 1.170 0.441 1.076 0.455 1.055 0.980
75 0.900 0.510 0.980 0.395 1.090 0.415 1.222 0.450 1.150 0.466 1.075 0.477 1.052 0.990
80 0.785 0.560 0.880 0.430 0.995 0.455 1.140 0.475 1.125 0.483 1.060 0.492 1.049 0.994
90 0.570 0.650 0.690 0.500 0.800 0.500 0.960 0.510 1.065 0.512 1.030 0.521 1.040 0.998
100 0.390 0.664 0.513 0.522 0.608 0.522 0.741 0.525 0.920 0.530 0.985 0.545 1.033 1.000
115 0.205 0.656 0.281 0.512 0.357 0.510 0.451 0.520 0.585 0.540 0.805 0.566 1.027 1.000
120 0.160 0.652 0.224 0.507 0.291 0.504 0.357 0.510 0.450 0.527 0.660 0.545 1.025 1.000
130 0.090 0.639 0.136 0.498 0.176 0.486 0.200 0.480 0.244 0.473 0.372 0.475 1.015 1.000
150 0.000 0.614 0.024 0.474 0.024 0.451 0.032 0.422 0.035 0.390 0.100 0.352 1.000 1.000
170 -0.070 0.592 -0.024 0.451 -0.012 0.392 -0.006 0.352 0.000 0.318 0.020 0.290 1.000 1.000
180 -0.100 0.585 -0.043 0.444 -0.022 0.370 -0.011 0.322 0.000 0.290 0.000 0.262 1.000 1.000
"""
_FHS = np.array([[float(x) for x in line.split()] for line in _FHS_TEXT.strip().splitlines()])
FHS_BETA = _FHS[:, 0]
FHS_CL = _FHS[:, 1:13:2]  # (n_beta, 6)
FHS_CD = _FHS[:, 2:13:2]
FHS_KCL = _FHS[:, 13]
FHS_KCD = _FHS[:, 14]


@dataclass(frozen=True)
class SailCoefficients:
    """Coefficient set of one sail on :data:`AWA_GRID_DEG`."""

    cl: np.ndarray
    cd0: np.ndarray
    kp: float
    label: str  # e.g. "mainsail H (Table 5.1)"
    dcl: np.ndarray  # slopes per degree at the grid nodes (the C1 table)
    dcd0: np.ndarray


def f_coef(fractionality: float) -> float:
    """ORC eq. 5.5: sqrt(sin[pi/0.6 min(0.3, max(0, 1/frac - 1))])."""
    x = min(0.3, max(0.0, 1.0 / fractionality - 1.0))
    return math.sqrt(math.sin(math.pi / 0.6 * x))


# Tables 5.2 / 5.5: rows none, backstay only, running backstays only, >= 2 backstays;
# columns forestay fixed, adj fwd, adj aft, adj fwd & aft. "E" = error, "W" = warning;
# the letter in brackets is the set ORC would use.
_MAIN_TABLE = (("L", "L", "E(M)", "E(M)"),
               ("M", "L", "M", "M"),   # printed "П" in the source text copy: read as M
               ("W(L)", "W(L)", "L", "L"),
               ("H", "H", "H", "H"))
_JIB_TABLE = (("L", "H", "E(M)", "E(H)"),
              ("L", "H", "M", "H"),
              ("W(H)", "W(H)", "H", "H"),
              ("H", "H", "H", "H"))
_ROWS = ("no backstay", "backstay only", "running backstays only",
         "two or more backstays / adjustable inner forestay")
_COLS = {"none": 0, "fwd": 1, "aft": 2, "fwd_aft": 3}


def rig_row(cfg: RigConfig) -> int:
    """Row of Tables 5.2/5.5 from the rig configuration (checkstays count as a backstay)."""
    n = int(cfg.backstay) + int(cfg.running_backstays) + int(cfg.checkstays)
    if n >= 2 or cfg.inner_forestay_adjustable:
        return 3
    if cfg.backstay:
        return 1
    if cfg.running_backstays or cfg.checkstays:
        return 2
    return 0


def table_cell(cfg: RigConfig, which: str) -> tuple[str, str, str | None, str | None]:
    """(letter, cell text, warning, error) of Table 5.2 (``which="main"``) or 5.5 ("jib")."""
    row = rig_row(cfg)
    col = _COLS[cfg.forestay_adjust]
    cell = (_MAIN_TABLE if which == "main" else _JIB_TABLE)[row][col]
    letter = cell[-2] if "(" in cell else cell
    where = (f"rig.config: {_ROWS[row]}, forestay_adjust = {cfg.forestay_adjust!r}")
    tab = "Table 5.2 (mainsail)" if which == "main" else "Table 5.5 (jib)"
    warn = err = None
    if cell.startswith("W"):
        warn = f"{where}: ORC {tab} flags this rig configuration as a warning (set {letter})"
    if cell.startswith("E"):
        err = (f"{where}: ORC {tab} rates this rig configuration an error: an adjustable-aft "
               "forestay needs a backstay or running backstays (fields rig.config.backstay, "
               "rig.config.running_backstays, rig.config.forestay_adjust)")
    return letter, cell, warn, err


def mainsail_coefficients(letter: str, fractionality: float, low_tech: bool,
                          mizzen: bool = False) -> SailCoefficients:
    """Table 5.1 set L/H or the medium blend (5.6) with f_coef (5.5); low-tech credit
    (Table 5.3: lift reduced by dcl, drag increased by dcd)."""
    cl_lo, cl_hi = np.array(MAIN_CL_LOW), np.array(MAIN_CL_HI)
    cd_lo, cd_hi = np.array(MAIN_CD_LOW), np.array(MAIN_CD_HI)
    if letter == "L":
        cl, cd, lab = cl_lo, cd_lo, "L"
    elif letter == "H":
        cl, cd, lab = cl_hi, cd_hi, "H"
    else:
        f = f_coef(fractionality)
        cl = cl_lo * (1 - f / 2) + cl_hi * f / 2
        cd = cd_lo * (1 - f / 2) + cd_hi * f / 2
        lab = f"M (f_coef {f:.4f})"
    if low_tech:
        cl = cl - np.array(MAIN_LOWTECH_DCL)
        cd = cd + np.array(MAIN_LOWTECH_DCD)
        lab += " low-tech"
    name = "mizzen (mainsail L, Table 5.1)" if mizzen else f"mainsail {lab} (Table 5.1)"
    return _coeffs(MAIN_BETA, cl, cd, KP_MAIN, name)


def jib_coefficients(letter: str, fractionality: float, roller_furling: bool,
                     low_tech: bool) -> SailCoefficients:
    """Table 5.4 set L/H or the medium blend (5.9); roller-furling and low-tech deltas."""
    cl_lo, cl_hi = np.array(JIB_CL_LOW), np.array(JIB_CL_HI)
    cd = np.array(JIB_CD)
    if letter == "L":
        cl, lab = cl_lo, "L"
    elif letter == "H":
        cl, lab = cl_hi, "H"
    else:
        f = f_coef(fractionality)
        cl = cl_lo * f + cl_hi * (1 - f)
        lab = f"M (f_coef {f:.4f})"
    dcl = np.array(JIB_FURL_DCL)
    if roller_furling:
        cl = cl - dcl
        lab += " roller-furling"
    if low_tech:
        cl = cl - JIB_LOWTECH_FRACTION * dcl
        lab += " low-tech"
    return _coeffs(JIB_BETA, cl, cd, KP_JIB, f"jib {lab} (Table 5.4)")


def spinnaker_coefficients(kind: str) -> SailCoefficients:
    """Tables 5.6 (symmetric), 5.7 (asymmetric on the centreline), 5.8 (asymmetric on a pole)."""
    if kind == "symmetric":
        return _coeffs(SPI_BETA, SYM_CL, SYM_CD, KP_SYM, "symmetric spinnaker (Table 5.6)")
    if kind == "asymmetric_centreline":
        return _coeffs(SPI_BETA, ASC_CL, ASC_CD, KP_ASC,
                       "asymmetric spinnaker on centreline (Table 5.7)")
    if kind == "asymmetric_pole":
        return _coeffs(SPI_BETA, ASP_CL, ASP_CD, KP_ASP,
                       "asymmetric spinnaker on pole (Table 5.8)")
    raise ValueError(kind)


def flying_weight(ratio: float) -> float:
    """Jib (0) to spinnaker (1) blend of a flying headsail: (HHW/HLP - 0.50) / 0.35 in [0, 1]
    (ORC 5.2.5 "smooth transition" of CEH and effective height; linear is our choice)."""
    return min(1.0, max(0.0, (ratio - 0.50) / 0.35))


def flying_coefficients(ratio: float, battens: bool) -> SailCoefficients:
    """Table 5.9 interpolated linearly on HHW/HLP between its six columns (clamped to
    0.50 ... 0.85); battened sails multiply CL by kcl and CD by kcd. kp (not in the table)
    blends linearly from the jib's kpj (0.50) to the asymmetric spinnaker's (0.85)."""
    r = min(max(ratio, FHS_RATIOS[0]), FHS_RATIOS[-1])
    j = int(min(np.searchsorted(FHS_RATIOS, r, side="right") - 1, len(FHS_RATIOS) - 2))
    t = (r - FHS_RATIOS[j]) / (FHS_RATIOS[j + 1] - FHS_RATIOS[j])
    cl = FHS_CL[:, j] * (1 - t) + FHS_CL[:, j + 1] * t
    cd = FHS_CD[:, j] * (1 - t) + FHS_CD[:, j + 1] * t
    lab = f"flying headsail HHW/HLP {ratio:.3f} (Table 5.9)"
    if battens:
        cl = cl * FHS_KCL
        cd = cd * FHS_KCD
        lab += " battened"
    w = flying_weight(ratio)
    kp = KP_JIB * (1 - w) + KP_ASC * w
    return _coeffs(FHS_BETA, cl, cd, kp, lab)
