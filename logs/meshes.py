"""Triangle meshes as plain arrays, in the boat BODY frame (x forward, y starboard, z down, metres).

The real hull comes from ``forces.lines`` as arrays; these helpers convert boat-file
coordinates and build simple stand-ins (box, parametric hull, fin, triangular sail) so a log
always has something to draw.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Mesh:
    """A named triangle mesh in the body frame.

    ``vertices`` (N, 3) float metres, ``triangles`` (M, 3) int indices into ``vertices``,
    ``rgba`` colour components in [0, 1]. ``pivot`` (body frame, m) makes the mesh a movable
    *part* (rudder, sail) that ``write_parts`` / ``parts.<name>`` rotate about the body z axis
    through the pivot; ``None`` means fixed to the hull.
    """

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    rgba: RGBA = (0.8, 0.8, 0.8, 1.0)
    pivot: tuple[float, float, float] | None = None
    extra: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float).reshape(-1, 3)
        t = np.asarray(self.triangles, dtype=np.int64).reshape(-1, 3)
        if t.size and (t.min() < 0 or t.max() >= len(v)):
            raise ValueError(f"mesh {self.name!r}: triangle index outside 0..{len(v) - 1}")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "triangles", t)
        object.__setattr__(self, "rgba", tuple(float(c) for c in self.rgba))
        if self.pivot is not None:
            object.__setattr__(self, "pivot", tuple(float(c) for c in self.pivot))


def as_mesh(item: Mesh | Sequence) -> Mesh:
    """Accept a `Mesh` or a tuple ``(name, vertices, triangles, rgba[, pivot])``."""
    if isinstance(item, Mesh):
        return item
    if isinstance(item, dict):
        return Mesh(**item)
    return Mesh(*item)


def boatfile_to_body(vertices_boatfile: np.ndarray, x_origin_m: float, z_origin_m: float,
                     starboard_positive_y: bool = True) -> np.ndarray:
    """Boat-file geometry (x AFT of FP, z UP from DWL) -> body frame (x fwd, y stbd, z down).

    ``x_origin_m``/``z_origin_m`` locate the body origin (for example the CG) in boat-file
    coordinates. Set ``starboard_positive_y=False`` if the source has y to port.
    """
    v = np.asarray(vertices_boatfile, dtype=float).reshape(-1, 3)
    out = np.empty_like(v)
    out[:, 0] = x_origin_m - v[:, 0]
    out[:, 1] = v[:, 1] if starboard_positive_y else -v[:, 1]
    out[:, 2] = z_origin_m - v[:, 2]
    return out


def box_mesh(name: str, center: Sequence[float], half_sizes: Sequence[float],
             rgba: RGBA = (0.8, 0.8, 0.8, 1.0), pivot: Sequence[float] | None = None) -> Mesh:
    """Axis-aligned box (8 vertices, 12 triangles)."""
    c = np.asarray(center, dtype=float)
    h = np.asarray(half_sizes, dtype=float)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    v = c + signs * h
    tris = np.array([
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # x- / x+
        [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # y- / y+
        [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # z- / z+
    ])
    return Mesh(name, v, tris, rgba, None if pivot is None else tuple(pivot))


def parametric_hull_mesh(lwl_m: float, beam_m: float, draft_canoe_m: float, freeboard_m: float,
                         *, x_bow_m: float | None = None, stations: int = 21, ribs: int = 9,
                         rgba: RGBA = (0.92, 0.92, 0.97, 1.0), name: str = "hull") -> Mesh:
    """A smooth canoe body from main dimensions, in the body frame.

    Waterlines are ``(1 - (2s-1)^2)``-shaped in plan, sections are semi-ellipses below the
    waterline and vertical topsides up to the sheer. ``x_bow_m`` is the body x of the bow on
    the waterline (default ``lwl/2``: origin amidships); z = 0 is the waterline.
    """
    xb = lwl_m / 2.0 if x_bow_m is None else float(x_bow_m)
    s = np.linspace(0.0, 1.0, stations)
    x = xb - s * lwl_m
    half_b = 0.5 * beam_m * np.sqrt(np.clip(1.0 - (2.0 * s - 1.0) ** 2, 0.0, 1.0)) + 1e-3
    depth = draft_canoe_m * np.sqrt(np.clip(1.0 - (2.0 * s - 1.0) ** 4, 0.0, 1.0)) + 1e-3
    ang = np.linspace(-np.pi / 2, np.pi / 2, ribs)  # port sheer .. keel .. starboard sheer
    verts = []
    for i in range(stations):
        y = half_b[i] * np.sin(ang)
        z = depth[i] * np.cos(ang)
        ring = [(x[i], -half_b[i], -freeboard_m)] + list(zip([x[i]] * ribs, y, z, strict=True)) + [
            (x[i], half_b[i], -freeboard_m)]
        verts.extend(ring)
    n_ring = ribs + 2
    v = np.asarray(verts, dtype=float)
    tris = []
    for i in range(stations - 1):
        a, b = i * n_ring, (i + 1) * n_ring
        for j in range(n_ring - 1):
            tris.append([a + j, b + j, b + j + 1])
            tris.append([a + j, b + j + 1, a + j + 1])
    # deck: fan from the first ring's centre-ish points (close the top)
    for i in range(stations - 1):
        a, b = i * n_ring, (i + 1) * n_ring
        tris.append([a, a + n_ring - 1, b + n_ring - 1])
        tris.append([a, b + n_ring - 1, b])
    return Mesh(name, v, np.asarray(tris), rgba)


def fin_mesh(name: str, x_le_root_m: float, z_root_m: float, chord_root_m: float,
             chord_tip_m: float, span_m: float, sweep_le_m: float = 0.0, thickness_m: float = 0.05,
             rgba: RGBA = (0.3, 0.3, 0.35, 1.0), pivot: Sequence[float] | None = None) -> Mesh:
    """A flat trapezoidal fin (keel or rudder) hanging DOWN (+z) from ``z_root_m``.

    Root leading edge at body ``x_le_root_m``; the tip is ``span_m`` deeper and its leading
    edge ``sweep_le_m`` further aft. Two faces ``thickness_m`` apart.
    """
    t = thickness_m / 2.0
    le_r, te_r = x_le_root_m, x_le_root_m - chord_root_m
    le_t = x_le_root_m - sweep_le_m
    te_t = le_t - chord_tip_m
    zt = z_root_m + span_m
    pts = [(le_r, 0, z_root_m), (te_r, 0, z_root_m), (te_t, 0, zt), (le_t, 0, zt)]
    v = np.array([(px, -t, pz) for px, _, pz in pts] + [(px, t, pz) for px, _, pz in pts], float)
    tris = np.array([[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6],
                     [0, 4, 5], [0, 5, 1], [1, 5, 6], [1, 6, 2],
                     [2, 6, 7], [2, 7, 3], [3, 7, 4], [3, 4, 0]])
    return Mesh(name, v, tris, rgba, None if pivot is None else tuple(pivot))


def sail_mesh(name: str, tack: Sequence[float], head: Sequence[float], clew: Sequence[float],
              rgba: RGBA = (1.0, 1.0, 1.0, 0.85), pivot: Sequence[float] | None = None) -> Mesh:
    """A flat triangular sail (two faces so it shows from both sides).

    Corners in body coordinates (z down, so the head has a negative z). ``pivot`` defaults to
    the tack (mast foot / forestay), so ``parts.<name>`` rotates the sail about it.
    """
    v = np.array([tack, head, clew], dtype=float)
    tris = np.array([[0, 1, 2], [0, 2, 1]])
    return Mesh(name, v, tris, rgba, tuple(float(c) for c in (tack if pivot is None else pivot)))


def demo_boat_meshes(lwl_m: float = 10.0, beam_m: float = 3.5, draft_m: float = 2.0) -> list[Mesh]:
    """Parametric hull + keel + rudder + main + jib (body origin amidships on the waterline)."""
    freeboard = 0.1 * lwl_m
    mast_x = 0.12 * lwl_m
    p = 1.3 * lwl_m  # mast height above deck
    return [
        parametric_hull_mesh(lwl_m, beam_m, 0.25 * draft_m, freeboard),
        fin_mesh("keel", 0.08 * lwl_m, 0.2 * draft_m, 0.15 * lwl_m, 0.09 * lwl_m, 0.8 * draft_m,
                 sweep_le_m=0.05 * lwl_m, thickness_m=0.12),
        fin_mesh("rudder", -0.38 * lwl_m, 0.1 * draft_m, 0.07 * lwl_m, 0.045 * lwl_m,
                 0.6 * draft_m, sweep_le_m=0.01 * lwl_m, thickness_m=0.05,
                 pivot=(-0.38 * lwl_m - 0.015 * lwl_m, 0.0, 0.0)),
        sail_mesh("main", (mast_x, 0, -freeboard - 0.8), (mast_x, 0, -freeboard - p),
                  (mast_x - 0.42 * lwl_m, 0, -freeboard - 0.9)),
        sail_mesh("jib", (0.5 * lwl_m, 0, -freeboard), (mast_x + 0.05, 0, -freeboard - 0.85 * p),
                  (mast_x - 0.05 * lwl_m, 0, -freeboard - 0.3), rgba=(0.95, 0.95, 0.8, 0.85)),
    ]
