"""Boat meshes for the views: outward normals, hull split into topsides / bottom / deck,
spars, sail grids and their camber, which sails a sail set hoists."""

from __future__ import annotations

import numpy as np
import pytest
from yachtsim.logs.meshes import (
    Mesh,
    box_mesh,
    demo_boat_meshes,
    hull_parts,
    oriented,
    parametric_hull_mesh,
    rig_meshes,
    sail_camber,
    sail_mesh,
    sails_up,
    signed_volume,
    single_sided,
    tube_mesh,
    vertex_normals,
)


def test_box_normals_point_out_and_volume_is_positive() -> None:
    b = box_mesh("b", (1.0, 2.0, 3.0), (1.0, 0.5, 0.25))
    # 2 x 1 x 0.5 m
    assert signed_volume(b) == pytest.approx(1.0)
    n = vertex_normals(b.vertices, b.triangles)
    out = b.vertices - np.array([1.0, 2.0, 3.0])
    assert np.all(np.einsum("ij,ij->i", n, out) > 0)  # every corner normal points away
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    # an inside-out copy is turned back
    inv = Mesh("b", b.vertices, b.triangles[:, ::-1])
    assert signed_volume(inv) == pytest.approx(-1.0)
    assert signed_volume(oriented(inv)) == pytest.approx(1.0)


def test_every_closed_demo_mesh_is_wound_outward() -> None:
    for m in demo_boat_meshes():
        if m.extra.get("kind") == "sail" or m.name == "deck":
            continue
        assert signed_volume(m) > 0, m.name


def test_hull_parts_split_topsides_bottom_and_deck() -> None:
    hull = parametric_hull_mesh(10.0, 3.5, 0.5, 1.0)
    parts = {m.name: m for m in hull_parts(Mesh("hull", hull.vertices, hull.triangles[:, ::-1]))}
    assert set(parts) == {"hull", "bottom", "deck"}
    assert sum(len(m.triangles) for m in parts.values()) == len(hull.triangles)
    # body z down: the bottom lies below the waterline (z > 0), the deck at the sheer (-1 m)
    assert parts["bottom"].vertices[:, 2].max() > 0.4
    assert parts["deck"].vertices[:, 2] == pytest.approx(-1.0)
    # the deck faces up (body -z) whatever the input winding
    n = vertex_normals(parts["deck"].vertices, parts["deck"].triangles)
    assert np.all(n[:, 2] < -0.9)
    assert parts["bottom"].rgba != parts["hull"].rgba != parts["deck"].rgba


def test_tube_is_closed_outward_and_spans_its_ends() -> None:
    t = tube_mesh("mast", (1.0, 0.0, -1.0), (1.0, 0.0, -20.0), 0.1, 0.05)
    assert signed_volume(t) > 0
    # a truncated cone of a decagon: about pi h (r0^2 + r0 r1 + r1^2) / 3
    h = 19.0
    approx = np.pi * h * (0.01 + 0.005 + 0.0025) / 3.0
    assert signed_volume(t) == pytest.approx(approx, rel=0.08)
    assert t.vertices[:, 2].min() == pytest.approx(-20.0)
    with pytest.raises(ValueError, match="coincide"):
        tube_mesh("x", (0, 0, 0), (0, 0, 0), 0.1)


def test_sail_grid_camber_peaks_at_40_percent_of_the_chord() -> None:
    s = sail_mesh("main", (0.0, 0.0, -2.0), (0.0, 0.0, -18.0), (-5.0, 0.0, -2.0), depth=0.1,
                  rows=8, cols=10)
    assert np.all(s.vertices[:, 1] == 0.0)  # flat as written (Foxglove draws it so)
    assert s.extra["kind"] == "sail" and s.extra["grid"] == "8x10"
    c = sail_camber(s).reshape(9, 11)
    foot = c[0]
    assert foot.max() == pytest.approx(0.1 * 5.0, rel=0.02)  # depth x chord at the foot
    assert np.argmax(foot) == 4  # s = 0.4
    assert foot[0] == foot[-1] == 0.0 and np.all(c[-1] == 0.0)  # luff, leech, head
    assert len(single_sided(s)) * 2 == len(s.triangles)  # written with both windings
    assert sail_camber(box_mesh("b", (0, 0, 0), (1, 1, 1))) is None


def test_rig_meshes_pivot_the_boom_and_sails_about_their_tacks() -> None:
    tack, head, clew = (1.0, 0.0, -2.0), (1.0, 0.0, -18.0), (-4.0, 0.0, -2.0)
    ms = {m.name: m for m in rig_meshes((1.0, 0.0, -1.0), (1.0, 0.0, -19.0),
                                        (tack, head, clew),
                                        {"jib": ((5.0, 0.0, -1.0), (1.2, 0.0, -16.0),
                                                 (0.0, 0.0, -1.5))},
                                        {"asym": ((6.0, 0.0, -1.2), (1.0, 0.0, -18.0),
                                                  (-2.0, 0.0, -2.5))})}
    assert set(ms) == {"mast", "boom", "main", "jib", "asym"}
    assert ms["mast"].pivot is None
    assert ms["boom"].pivot == ms["main"].pivot == tack
    assert ms["jib"].pivot == (5.0, 0.0, -1.0)
    assert [ms[n].extra["role"] for n in ("main", "jib", "asym")] == \
        ["main", "headsail", "spinnaker"]
    assert float(ms["asym"].extra["depth"]) > float(ms["main"].extra["depth"])


@pytest.mark.parametrize(("index", "expected"), [
    (0, {"main", "jib"}), (1, {"main", "asym"}), (-1, set()), (None, {"main", "jib", "asym"}),
    (7, {"main", "jib", "asym"}), (2, {"main", "jib", "asym"}),  # "genoa" names no mesh
])
def test_sails_up(index, expected) -> None:
    sets = ("main+jib", "main+asym", "genoa")
    assert sails_up(["main", "jib", "asym"], sets, index) == expected
    assert sails_up(["main"], (), 0) == {"main"}
