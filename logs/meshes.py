"""Triangle meshes as plain arrays, in the boat BODY frame (x forward, y starboard, z down, metres).

The real hull comes from ``forces.lines`` as arrays; these helpers convert boat-file
coordinates and build simple stand-ins (box, parametric hull, fin, triangular sail) so a log
always has something to draw.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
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
    return Mesh(name, v, np.asarray(tris)[:, ::-1], rgba)  # wound outward (tested)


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
                     [2, 6, 7], [2, 7, 3], [3, 7, 4], [3, 4, 0]])[:, ::-1]  # outward
    return Mesh(name, v, tris, rgba, None if pivot is None else tuple(pivot))


def sail_mesh(name: str, tack: Sequence[float], head: Sequence[float], clew: Sequence[float],
              rgba: RGBA = (1.0, 1.0, 1.0, 0.85), pivot: Sequence[float] | None = None, *,
              depth: float = 0.10, rows: int = 8, cols: int = 6, role: str = "headsail") -> Mesh:
    """A triangular sail as a flat ``rows`` x ``cols`` grid, both windings (shows from both sides).

    Corners in body coordinates (z down, so the head has a negative z). ``pivot`` defaults to
    the tack (mast foot / forestay), so ``parts.<name>`` rotates the sail about it. The mesh
    is flat (Foxglove draws it so); ``extra`` records the grid and the camber ``depth``
    (maximum depth / chord) from which `sail_camber` shapes it for views that trim sails,
    and its ``role`` (``main``, ``headsail`` or ``spinnaker``: which sheet angle turns it).
    """
    tack_a, head_a, clew_a = (np.asarray(p, dtype=float) for p in (tack, head, clew))
    u = np.linspace(0.0, 1.0, rows + 1)[:, None, None]  # foot .. head
    s = np.linspace(0.0, 1.0, cols + 1)[None, :, None]  # luff .. leech
    luff = tack_a + u * (head_a - tack_a)
    leech = clew_a + u * (head_a - clew_a)
    v = (luff + s * (leech - luff)).reshape(-1, 3)
    tris = _grid_triangles(rows, cols)
    extra = {"kind": "sail", "role": role, "grid": f"{rows}x{cols}", "depth": f"{float(depth):g}"}
    return Mesh(name, v, np.concatenate([tris, tris[:, ::-1]]), rgba,
                tuple(float(c) for c in (tack if pivot is None else pivot)), extra)


def _grid_triangles(rows: int, cols: int) -> np.ndarray:
    idx = np.arange((rows + 1) * (cols + 1)).reshape(rows + 1, cols + 1)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def sail_camber(mesh: Mesh) -> np.ndarray | None:
    """Sideways offsets (m, + = starboard) of a `sail_mesh` grid at its full camber.

    The section is a thin mean line ``depth * chord * f(s)`` with its maximum (1) at about
    40 % of the chord from the luff: ``f`` = the mean of ``4 s (1 - s)`` (peak at 50 %) and
    ``27/4 s (1 - s)^2`` (peak at 33 %), scaled to a peak of 1. None for a mesh that is not a
    sail grid.
    """
    if mesh.extra.get("kind") != "sail" or "grid" not in mesh.extra:
        return None
    try:
        rows, cols = (int(x) for x in mesh.extra["grid"].split("x"))
        depth = float(mesh.extra.get("depth", "0.1"))
    except ValueError:
        return None
    if (rows + 1) * (cols + 1) != len(mesh.vertices):
        return None
    g = mesh.vertices.reshape(rows + 1, cols + 1, 3)
    chord = np.linalg.norm(g[:, -1] - g[:, 0], axis=-1)[:, None]
    s = np.linspace(0.0, 1.0, cols + 1)[None, :]
    return (depth * chord * _camber_shape(s)).reshape(-1)


def _camber_shape(s: np.ndarray) -> np.ndarray:
    def f(x: np.ndarray) -> np.ndarray:
        return 2.0 * x * (1.0 - x) + 27.0 / 8.0 * x * (1.0 - x) ** 2

    return f(s) / float(np.max(f(np.linspace(0.0, 1.0, 2001))))


def sails_up(sail_names: Sequence[str], sail_sets: Sequence[str], index: int | None
             ) -> set[str]:
    """The sails set in sail set ``index`` of ``sail_sets`` (names joined by ``+``, as the aero
    model names its sets: ``main+jib``): those named in it; all of them when the set names
    none of ``sail_names``, when ``index`` is None or out of range, or without set names;
    none for ``index`` -1 (no sails)."""
    names = set(sail_names)
    if index is not None and index == -1:
        return set()
    if index is None or not sail_sets or not 0 <= index < len(sail_sets):
        return names
    members = set(str(sail_sets[index]).split("+"))
    return names & members if names & members else names


def single_sided(mesh: Mesh) -> np.ndarray:
    """The triangles of ``mesh`` without the reversed copies a double-sided mesh carries."""
    t = mesh.triangles
    h = len(t) // 2
    if len(t) % 2 == 0 and h and np.array_equal(t[h:], t[:h, ::-1]):
        return t[:h]
    return t


def vertex_normals(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Unit normals per vertex: the area-weighted sum of the adjacent face normals.

    Faces wound counter-clockwise seen from outside (right-handed) give outward normals.
    A vertex no face uses gets (0, 0, -1) (up in the body frame).
    """
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    n = np.zeros_like(v)
    if len(t):
        fn = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
        for k in range(3):
            np.add.at(n, t[:, k], fn)
    norm = np.linalg.norm(n, axis=1)
    out = np.tile([0.0, 0.0, -1.0], (len(v), 1))
    ok = norm > 1e-12
    out[ok] = n[ok] / norm[ok, None]
    return out


def submesh(mesh: Mesh, faces: np.ndarray, name: str, rgba: RGBA) -> Mesh | None:
    """The faces selected by the boolean mask ``faces`` as a new mesh (vertices compacted)."""
    t = mesh.triangles[np.asarray(faces, dtype=bool)]
    if not len(t):
        return None
    used, inv = np.unique(t.reshape(-1), return_inverse=True)
    return Mesh(name, mesh.vertices[used], inv.reshape(-1, 3), rgba, mesh.pivot, dict(mesh.extra))


def hull_parts(hull: Mesh, z_waterline_m: float = 0.0, *,
               topsides: RGBA = (0.95, 0.95, 0.97, 1.0), bottom: RGBA = (0.16, 0.22, 0.42, 1.0),
               deck: RGBA = (0.72, 0.70, 0.66, 1.0)) -> list[Mesh]:
    """Split a closed hull (body frame) into ``hull`` (topsides), ``bottom`` (faces whose
    centre lies below the waterline ``z_waterline_m``, antifouling colour) and ``deck``
    (horizontal faces, normal within 45 deg of vertical, in the top tenth of the hull's
    height), so each has its colour. Faces are wound outward, deck faces upward."""
    hull = oriented(hull)
    v, t = hull.vertices, hull.triangles
    fn = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    area = np.linalg.norm(fn, axis=1)
    nz = np.where(area > 0, fn[:, 2] / np.where(area > 0, area, 1.0), 0.0)
    zc = v[t].mean(axis=1)[:, 2]
    z_top, z_bot = float(v[:, 2].min()), float(v[:, 2].max())
    below = zc > z_waterline_m
    up = (np.abs(nz) > np.sqrt(0.5)) & (zc < z_top + 0.1 * (z_bot - z_top)) & ~below
    t = np.where((up & (nz > 0))[:, None], t[:, ::-1], t)  # deck faces point up (body -z)
    hull = Mesh(hull.name, v, t, hull.rgba, hull.pivot, dict(hull.extra))
    out = [submesh(hull, ~below & ~up, hull.name, topsides), submesh(hull, below, "bottom", bottom),
           submesh(hull, up, "deck", deck)]
    return [m for m in out if m is not None]


def tube_mesh(name: str, start: Sequence[float], end: Sequence[float], radius_start_m: float,
              radius_end_m: float | None = None, *, sides: int = 10,
              rgba: RGBA = (0.75, 0.75, 0.78, 1.0), pivot: Sequence[float] | None = None) -> Mesh:
    """A (tapered) round spar from ``start`` to ``end`` (mast, boom, pole), ends closed."""
    p0, p1 = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    r1 = radius_start_m if radius_end_m is None else radius_end_m
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length <= 0.0:
        raise ValueError(f"spar {name!r}: start and end coincide")
    a = axis / length
    ref = np.array([0.0, 0.0, 1.0]) if abs(a[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(a, ref)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    ang = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.cos(ang)[:, None] * e1 + np.sin(ang)[:, None] * e2
    v = np.concatenate([p0 + radius_start_m * ring, p1 + r1 * ring, [p0, p1]])
    i = np.arange(sides)
    j = (i + 1) % sides
    c0, c1 = 2 * sides, 2 * sides + 1
    side = np.concatenate([np.stack([i, j, sides + j], 1), np.stack([i, sides + j, sides + i], 1)])
    caps = np.concatenate([np.stack([np.full(sides, c0), j, i], 1),
                           np.stack([np.full(sides, c1), sides + i, sides + j], 1)])
    tris = np.concatenate([side, caps])
    # wind outward: the side faces must point away from the axis
    fn = np.cross(v[tris[0, 1]] - v[tris[0, 0]], v[tris[0, 2]] - v[tris[0, 0]])
    if fn @ (v[tris[0, 0]] - p0) < 0:
        tris = tris[:, ::-1]
    return Mesh(name, v, tris, rgba, None if pivot is None else tuple(float(c) for c in pivot),
                {"kind": "spar"})


def rig_meshes(mast_foot: Sequence[float], masthead: Sequence[float],
               main: tuple[Sequence[float], Sequence[float], Sequence[float]] | None,
               headsails: Mapping[str, tuple[Sequence[float], Sequence[float], Sequence[float]]]
               | None = None,
               spinnakers: Mapping[str, tuple[Sequence[float], Sequence[float], Sequence[float]]]
               | None = None, *, mast_radius_m: float = 0.09) -> list[Mesh]:
    """Mast, boom and sails from their corners (tack, head, clew) in body coordinates.

    The boom runs from the main's tack to its clew and turns with it (pivot at the tack,
    part name ``boom``); headsails pivot about their tack, spinnakers are deeper (camber 0.22).
    """
    out = [tube_mesh("mast", mast_foot, masthead, mast_radius_m, 0.6 * mast_radius_m,
                     rgba=(0.55, 0.56, 0.6, 1.0))]
    if main is not None:
        tack, head, clew = main
        out.append(tube_mesh("boom", tack, clew, 0.7 * mast_radius_m, 0.5 * mast_radius_m,
                             rgba=(0.55, 0.56, 0.6, 1.0), pivot=tack))
        out.append(sail_mesh("main", tack, head, clew, rgba=(0.97, 0.97, 0.95, 0.92),
                             role="main"))
    for name, (tack, head, clew) in (headsails or {}).items():
        out.append(sail_mesh(name, tack, head, clew, rgba=(0.93, 0.93, 0.85, 0.9)))
    for name, (tack, head, clew) in (spinnakers or {}).items():
        out.append(sail_mesh(name, tack, head, clew, rgba=(0.95, 0.45, 0.2, 0.9), depth=0.22,
                             rows=10, cols=8, role="spinnaker"))
    return out


def demo_boat_meshes(lwl_m: float = 10.0, beam_m: float = 3.5, draft_m: float = 2.0) -> list[Mesh]:
    """Parametric hull (topsides, bottom, deck) + keel + rudder + mast, boom, main and jib
    (body origin amidships on the waterline)."""
    freeboard = 0.1 * lwl_m
    mast_x = 0.12 * lwl_m
    p = 1.3 * lwl_m  # mast height above deck
    tack = (mast_x, 0.0, -freeboard - 0.8)
    return [
        *hull_parts(parametric_hull_mesh(lwl_m, beam_m, 0.25 * draft_m, freeboard)),
        fin_mesh("keel", 0.08 * lwl_m, 0.2 * draft_m, 0.15 * lwl_m, 0.09 * lwl_m, 0.8 * draft_m,
                 sweep_le_m=0.05 * lwl_m, thickness_m=0.12),
        fin_mesh("rudder", -0.38 * lwl_m, 0.1 * draft_m, 0.07 * lwl_m, 0.045 * lwl_m,
                 0.6 * draft_m, sweep_le_m=0.01 * lwl_m, thickness_m=0.05,
                 pivot=(-0.38 * lwl_m - 0.015 * lwl_m, 0.0, 0.0)),
        *rig_meshes((mast_x, 0.0, -freeboard), (mast_x, 0.0, -freeboard - p),
                    (tack, (mast_x, 0.0, -freeboard - p), (mast_x - 0.42 * lwl_m, 0.0,
                                                           -freeboard - 0.9)),
                    {"jib": ((0.5 * lwl_m, 0.0, -freeboard),
                             (mast_x + 0.05, 0.0, -freeboard - 0.85 * p),
                             (mast_x - 0.05 * lwl_m, 0.0, -freeboard - 0.3))}),
    ]


def signed_volume(mesh: Mesh) -> float:
    """Enclosed volume (m^3) of a closed mesh; > 0 when its faces are wound outward. Taken
    about the vertices' centroid, so an open shell (a hull bottom) keeps a meaningful sign."""
    t = mesh.triangles
    if not len(t):
        return 0.0
    v = mesh.vertices - mesh.vertices.mean(axis=0)
    return float(np.einsum("ij,ij->i", v[t[:, 0]], np.cross(v[t[:, 1]], v[t[:, 2]])).sum() / 6.0)


def oriented(mesh: Mesh) -> Mesh:
    """``mesh`` with its faces wound outward (reversed when `signed_volume` < 0)."""
    if mesh.extra.get("kind") == "sail" or signed_volume(mesh) >= 0.0:
        return mesh
    return Mesh(mesh.name, mesh.vertices, mesh.triangles[:, ::-1], mesh.rgba, mesh.pivot,
                dict(mesh.extra))
