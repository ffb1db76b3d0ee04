"""Boundary refinement by a minimum cut (Katz & Tal 2003, §4): boundaries move onto creases,
parts and the part graph stay."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from conftest import SHREC_DIR, shrec_path

from partgrasp._core import reeb as _core_reeb
from partgrasp.boundaries import (
    _CAP_SCALE,
    BoundaryRefinement,
    _refine_boundaries_py,
    dual_graph,
    refine_boundaries,
    vertex_labels_from_faces,
)
from partgrasp.mesh import Mesh, load_mesh, validate
from partgrasp.objects import make_object
from partgrasp.segmentation import segment


def _stepped_cylinder(n_around: int = 48, per_unit: int = 12, dyadic: bool = False) -> Mesh:
    """A thick cylinder (radius 1, z in [-2, 0]) under a thin one (radius 0.5, z in [0, 2]).

    The thin one meets the step's annulus at a concave crease (z = 0, radius 0.5); the annulus
    meets the thick one at a convex rim. ``dyadic`` rounds the circles to multiples of 1/64, so
    that the GoogleTest (tests/cpp/test_boundaries.cpp) builds the same bits (32 around, 8 per
    unit: 1186 vertices, 2368 faces).
    """
    corners = [(1.0, -2.0), (1.0, 0.0), (0.5, 0.0), (0.5, 2.0)]
    profile = [corners[0]]
    for (r0, z0), (r1, z1) in zip(corners[:-1], corners[1:]):
        k = max(1, int(round(np.hypot(r1 - r0, z1 - z0) * per_unit)))
        profile += [(r0 + (r1 - r0) * t, z0 + (z1 - z0) * t) for t in np.arange(1, k + 1) / k]
    theta = 2 * np.pi * np.arange(n_around) / n_around
    cx, cy = np.cos(theta), np.sin(theta)
    if dyadic:
        cx, cy = np.round(64 * cx) / 64, np.round(64 * cy) / 64
    rings = [np.c_[r * cx, r * cy, np.full(n_around, z)] for r, z in profile]
    vertices = np.vstack([[0.0, 0.0, -2.0], *rings, [0.0, 0.0, 2.0]])
    top = len(vertices) - 1
    idx = np.arange(n_around)
    ring = lambda i: 1 + i * n_around + idx  # noqa: E731
    nxt = lambda i: 1 + i * n_around + (idx + 1) % n_around  # noqa: E731
    faces = [np.c_[np.zeros(n_around, int), nxt(0), ring(0)]]
    for i in range(len(profile) - 1):
        faces.append(np.c_[ring(i), nxt(i), nxt(i + 1)])
        faces.append(np.c_[ring(i), nxt(i + 1), ring(i + 1)])
    last = len(profile) - 1
    faces.append(np.c_[ring(last), nxt(last), np.full(n_around, top)])
    mesh = Mesh(vertices, np.vstack(faces))
    assert validate(mesh).ok
    return mesh


def _components(g, labels: np.ndarray) -> list[int]:
    """Connected components of each part's faces across the dual graph."""
    out = []
    for p in np.unique(labels):
        inside = labels == p
        keep = inside[g.face_a] & inside[g.face_b]
        idx = np.flatnonzero(inside)
        local = np.full(len(labels), -1)
        local[idx] = np.arange(len(idx))
        adj = sp.coo_matrix((np.ones(int(keep.sum())), (local[g.face_a[keep]],
                                                         local[g.face_b[keep]])),
                            shape=(len(idx),) * 2)
        out.append(connected_components(adj, directed=False)[0])
    return out


def _labels_above(mesh: Mesh, z: float) -> np.ndarray:
    return (mesh.vertices[mesh.faces].mean(axis=1)[:, 2] > z).astype(np.int64)


def test_cut_moves_an_offset_boundary_onto_the_concave_crease():
    mesh = _stepped_cylinder()
    centre = mesh.vertices[mesh.faces].mean(axis=1)
    thin = (centre[:, 2] > 0) & (np.hypot(centre[:, 0], centre[:, 1]) < 0.75)
    labels = _labels_above(mesh, 0.75)  # a ring 0.75 up the thin cylinder
    r = refine_boundaries(mesh.vertices, mesh.faces, labels, band_width=2.0)
    area = mesh.face_areas()
    assert area[thin & (r.face_labels == 1)].sum() / area[thin].sum() > 0.99
    assert (r.face_labels[~thin] == 0).all()
    assert r.moved_faces > 0 and "faces moved" in r.log[0]


def test_without_a_crease_the_boundary_stays_where_the_band_is_narrowest():
    # The same labels, but the band reaches only the straight thin cylinder: no crease there,
    # every ring around it costs the same, so the cut may not leave the thin cylinder.
    mesh = _stepped_cylinder()
    centre = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels_above(mesh, 1.25)
    r = refine_boundaries(mesh.vertices, mesh.faces, labels, band_width=1.0)
    moved = r.face_labels != labels
    assert (centre[moved, 2] > 0.5).all()


def test_zero_band_width_changes_nothing():
    mesh = _stepped_cylinder()
    labels = _labels_above(mesh, 0.75)
    r = refine_boundaries(mesh.vertices, mesh.faces, labels, band_width=0.0)
    np.testing.assert_array_equal(r.face_labels, labels)
    assert r.moved_faces == 0


def test_dual_graph_tells_concave_from_convex_edges():
    mesh = _stepped_cylinder()
    g = dual_graph(mesh.vertices, mesh.faces, convex_eta=0.1)
    v = mesh.vertices
    radius = np.hypot(v[:, 0], v[:, 1])

    def ring(r):  # edges with both ends on the circle of radius r at z = 0
        on = (np.abs(v[:, 2]) < 1e-9) & (np.abs(radius - r) < 1e-9)
        return on[g.edge_v[:, 0]] & on[g.edge_v[:, 1]]

    crease, rim = ring(0.5), ring(1.0)
    assert crease.sum() == rim.sum() == 48
    # Both are right angles; η = 1 on the concave crease, 0.1 on the convex rim.
    np.testing.assert_allclose(g.ang_dist[crease], 1.0, atol=1e-6)
    np.testing.assert_allclose(g.ang_dist[rim], 0.1, atol=1e-6)


def test_vertex_labels_follow_moved_faces():
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    old = np.array([0, 0, 0, 1])
    new_faces = np.array([1, 1])
    v = vertex_labels_from_faces(faces, new_faces, old, np.array([True, False]))
    # Vertices of the moved face lost label 0 from all their faces: they take 1; vertex 3's own
    # faces did not move, so it keeps its label.
    assert v.tolist() == [1, 1, 1, 1]


def test_refined_table_legs_end_at_the_top():
    obj = make_object("table")
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    plain = segment(mesh)
    seg = segment(mesh, refine_boundaries=True, refine_band_width=2.0)
    # μ's iso-contours put a corner of the top in each leg's part; the cut moves each boundary
    # to the concave crease where the leg meets the top.
    for gt in range(len(obj.part_tags)):
        mask = obj.face_parts == gt
        counts = np.bincount(seg.face_labels[mask], weights=area[mask], minlength=seg.n_parts)
        label = int(counts.argmax())
        assert counts[label] / area[mask].sum() > 0.99
        assert counts[label] / area[seg.face_labels == label].sum() > 0.99
    assert seg.n_parts == plain.n_parts == 5
    np.testing.assert_array_equal(seg.adjacency(), plain.adjacency())


@pytest.mark.parametrize("name", ["cup", "table", "chair", "plier", "fourleg", "human", "torus"])
def test_refinement_keeps_parts_and_the_part_graph(name):
    mesh = make_object(name).to_mesh()
    plain = segment(mesh, refine_boundaries=False)
    seg = segment(mesh, refine_boundaries=True)
    assert seg.n_parts == plain.n_parts
    assert np.unique(seg.face_labels).size == np.unique(plain.face_labels).size
    # The same graph up to the ids (re-sorted by area): compare the sorted junction degrees.
    degrees = [sorted(s.adjacency().sum(axis=0).tolist()) for s in (seg, plain)]
    assert degrees[0] == degrees[1]
    assert seg.cycle_rank == plain.cycle_rank
    assert [p.area for p in seg.parts] == sorted((p.area for p in seg.parts), reverse=True)
    assert sum(p.relative_area for p in seg.parts) == pytest.approx(1.0)
    # Every vertex's label is one of its faces' labels, and every part stays connected.
    f = mesh.faces
    ok = np.zeros(mesh.n_vertices, dtype=bool)
    for c in range(3):
        np.logical_or.at(ok, f[:, c], seg.face_labels == seg.vertex_labels[f[:, c]])
    assert ok.all()
    g = dual_graph(mesh.vertices, f)
    assert sorted(_components(g, seg.face_labels)) == sorted(_components(g, plain.face_labels))
    assert "refine" in seg.timings and seg.params["refine_boundaries"] is True


# --- The C++ implementation against the Python reference -------------------------------------


def _assert_same(mesh: Mesh, labels: np.ndarray, **kw) -> BoundaryRefinement:
    py = _refine_boundaries_py(mesh.vertices, mesh.faces, labels, **kw)
    cpp = refine_boundaries(mesh.vertices, mesh.faces, labels, **kw)
    np.testing.assert_array_equal(cpp.face_labels, py.face_labels)
    assert cpp.moved_faces == py.moved_faces
    assert cpp.log == py.log
    return cpp


@pytest.mark.parametrize(("band_width", "z2", "log"), [
    (2.0, np.inf, ["parts 0-1: 416 faces moved, cut 88336 -> 304"]),
    (0.2, np.inf, ["parts 0-1: 96 faces moved, cut 88336 -> 31280"]),
    # Equal-cost rings on the straight cylinder: the minimal source side, as the Python takes it.
    (1.5, 1.5, ["parts 0-1: 416 faces moved, cut 88336 -> 304",
                "parts 1-2: 320 faces moved, cut 31280 -> 31280"]),
])
def test_cpp_matches_the_figures_the_googletest_pins(band_width, z2, log):
    mesh = _stepped_cylinder(32, 8, dyadic=True)
    assert (mesh.n_vertices, len(mesh.faces)) == (1186, 2368)
    z = mesh.vertices[mesh.faces].mean(axis=1)[:, 2]
    labels = np.where(z > z2, 2, (z > 0.8).astype(np.int64))
    assert _assert_same(mesh, labels, band_width=band_width).log == log


def test_cpp_dual_graph_and_capacities_match_the_python():
    mesh = make_object("chair").to_mesh()
    g = dual_graph(mesh.vertices, mesh.faces)
    gc = _core_reeb.dual_graph(mesh.vertices, mesh.faces)
    for key in ("edge_v", "length", "centroid_dist"):
        np.testing.assert_array_equal(np.asarray(getattr(gc, key)).reshape(getattr(g, key).shape),
                                      getattr(g, key))
    # numpy's argsort is not stable, so an edge's two faces may come in the other order; that
    # changes only the concavity test of faces coplanar to rounding, where 1 − cos α ≈ 1e-16.
    differs = g.ang_dist != gc.ang_dist
    assert (g.face_a[differs] != gc.face_a[differs]).all()
    assert np.abs(g.ang_dist - gc.ang_dist).max() < 1e-12
    cap = g.length / (1.0 + g.ang_dist / max(float(g.ang_dist.mean()), 1e-300))
    c = np.maximum(np.rint(cap * (_CAP_SCALE / cap.max())), 1).astype(np.int64)
    np.testing.assert_array_equal(_core_reeb.cut_capacities(gc), c)


_BUILTINS = [pytest.param(n, s, marks=[pytest.mark.slow] if s else [])
             for n in ("cup", "table", "chair", "plier", "fourleg", "human") for s in range(10)]


@pytest.mark.parametrize(("name", "seed"), _BUILTINS)
def test_cpp_refinement_is_the_python_one_on_builtins(name, seed):
    mesh = make_object(name, seed=seed).to_mesh()
    labels = segment(mesh, refine_boundaries=False).face_labels
    _assert_same(mesh, labels)


_SHREC_IDS = sorted(int(p.stem) for p in (SHREC_DIR / "off").glob("*.off")) or [1]


@pytest.mark.shrec
@pytest.mark.slow
@pytest.mark.parametrize("model_id", _SHREC_IDS)
def test_cpp_refinement_is_the_python_one_on_shrec(model_id):
    mesh = load_mesh(shrec_path(model_id))
    labels = segment(mesh, refine_boundaries=False).face_labels
    _assert_same(mesh, labels)


@pytest.mark.parametrize(("args", "match"), [
    ((np.zeros((4, 2)), np.zeros((1, 3), int), np.zeros(1, int)), "vertices must be"),
    ((np.zeros((4, 3)), np.zeros((1, 4), int), np.zeros(1, int)), "faces must be"),
    ((np.zeros((4, 3)), np.zeros((1, 3), int), np.zeros((1, 1), int)), "face_labels must be"),
    ((np.zeros((4, 3)), np.zeros((1, 3), int), np.zeros(2, int)), "2 entries for 1 faces"),
    ((np.zeros((4, 3)), np.array([[0, 1, 4]]), np.zeros(1, int)), "out of range"),
    ((np.zeros((4, 3)), np.zeros((1, 3), int), np.array([-1])), "non-negative"),
])
def test_refine_boundaries_rejects_malformed_input(args, match):
    with pytest.raises(ValueError, match=match):
        refine_boundaries(*args)
