"""Geodesic solvers and the integral geodesic function μ from Python: accuracy against exact
distances, properties, invariance, and one test per validation branch."""

from __future__ import annotations

import dataclasses
import threading

import numpy as np
import pytest
import trimesh

from partgrasp.errors import GeometryError, InvalidInputError
from partgrasp.geodesic import (
    METHODS,
    DijkstraGeodesicSolver,
    HeatGeodesicSolver,
    IntegralGeodesicResult,
    geodesic_distance,
    geodesic_solver,
    integral_geodesic,
    vertex_areas,
)
from partgrasp.mesh import Mesh, load_mesh

from conftest import shrec_path


def _icosphere(level: int) -> Mesh:
    tm = trimesh.creation.icosphere(subdivisions=level, radius=1.0)
    return Mesh(tm.vertices, tm.faces)


def _great_circle(mesh: Mesh, source: int) -> np.ndarray:
    v = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    return np.arccos(np.clip(v @ v[source], -1.0, 1.0))


def _relative_error(d: np.ndarray, exact: np.ndarray, min_exact: float) -> tuple[float, float]:
    """Mean and max of |d − d*| / d* away from the source (where d* >= min_exact)."""
    keep = exact >= min_exact
    e = np.abs(d[keep] - exact[keep]) / exact[keep]
    return float(e.mean()), float(e.max())


def _mean_edge(mesh: Mesh) -> float:
    tm = mesh.to_trimesh()
    return float(tm.edges_unique_length.mean())


def _lumpy() -> Mesh:
    """An icosphere bent into a lopsided ellipsoid: no rotational symmetry, clear extremities."""
    v = _icosphere(3).vertices
    x, y, z = v.T
    w = np.stack([2.0 * x, 1.2 * y + 0.15 * x**2, z + 0.4 * x**2 + 0.2 * np.maximum(x, 0) * y], 1)
    return Mesh(w, _icosphere(3).faces)


def _rigid_scale(angle: float, axis: np.ndarray, scale: float, shift: np.ndarray) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    R = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    X = np.eye(4)
    X[:3, :3] = scale * R
    X[:3, 3] = shift
    return X


# -- accuracy --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("method", "max_mean_error"),
    [("heat", 0.03), ("dijkstra", 0.12), ("fast_marching", 0.01)],
)
def test_sphere_distances_match_great_circles(method, max_mean_error):
    mesh = _icosphere(4)
    solver = geodesic_solver(mesh, method)
    h = _mean_edge(mesh)
    for source in (0, 1000, 2561):
        mean, worst = _relative_error(solver.distance(source), _great_circle(mesh, source), 2 * h)
        assert mean < max_mean_error, (method, source, mean)
        assert worst < 0.25, (method, source, worst)


def test_heat_converges_under_refinement():
    errors = []
    for level in (2, 3, 4):
        mesh = _icosphere(level)
        d = HeatGeodesicSolver(mesh).distance(0)
        errors.append(_relative_error(d, _great_circle(mesh, 0), 2 * _mean_edge(mesh))[0])
    assert errors[2] < errors[1] < errors[0]


def test_cylinder_with_sliver_sides_against_unrolled_distances():
    # trimesh's cylinder has one ring per cap: the sides are 60:1 slivers. Exact geodesics on this
    # polyhedron from a bottom-ring vertex: straight chords across the flat bottom cap, and on the
    # developable side, straight lines of the unrolled strip to the top ring.
    n, r, height = 48, 1.0, 8.0
    tm = trimesh.creation.cylinder(radius=r, height=height, sections=n)
    mesh = Mesh(tm.vertices, tm.faces)
    v = mesh.vertices
    ring = np.abs(np.hypot(v[:, 0], v[:, 1]) - r) < 1e-9
    source = int(np.flatnonzero(ring & (v[:, 2] < 0))[0])
    angle = np.arctan2(v[:, 1], v[:, 0]) - np.arctan2(v[source, 1], v[source, 0])
    k = np.rint(np.abs((angle + np.pi) % (2 * np.pi) - np.pi) / (2 * np.pi / n))
    chord = 2 * r * np.sin(np.pi / n)
    same_side = v[:, 2] < 0
    exact = np.where(same_side, 2 * r * np.sin(np.pi * k / n), np.hypot(k * chord, height))
    exact[source] = 0.0
    # Measured: heat 6.9% (its time step is the squared *mean* edge length, here set by the long
    # sides, so heat diffuses far across the small caps), fast marching 0.7%, Dijkstra 9.8%.
    for method, bound in [("heat", 0.08), ("fast_marching", 0.015), ("dijkstra", 0.15)]:
        d = geodesic_distance(mesh, source, method=method)
        mean, _ = _relative_error(d[ring], exact[ring], 1e-6)
        assert mean < bound, (method, mean)


def test_heat_on_split_long_edges_of_the_sliver_cylinder():
    # The same polyhedron as above; with max_edge_ratio=2 the heat flow runs on a copy whose long
    # sides are split, so CGAL's time step (squared mean edge) suits more of the mesh. Measured:
    # mean relative error on the rings 6.9% -> 4.9%.
    tm = trimesh.creation.cylinder(radius=1.0, height=8.0, sections=48)
    mesh = Mesh(tm.vertices, tm.faces)
    v = mesh.vertices
    ring = np.abs(np.hypot(v[:, 0], v[:, 1]) - 1.0) < 1e-9
    source = int(np.flatnonzero(ring & (v[:, 2] < 0))[0])
    exact = DijkstraGeodesicSolver(mesh, triangle_updates=True).distance(source)  # 0.7% here
    keep = ring & (exact > 0)
    errors = []
    for ratio in (0.0, 2.0):
        solver = HeatGeodesicSolver(mesh, max_edge_ratio=ratio)
        assert solver.max_edge_ratio == ratio
        d = solver.distance(source)
        assert d.shape == (mesh.n_vertices,) and d[source] == pytest.approx(0.0, abs=1e-9)
        errors.append(float(np.mean(np.abs(d[keep] - exact[keep]) / exact[keep])))
    assert errors[1] < 0.8 * errors[0], errors


@pytest.mark.parametrize("ratio", [0.5, -1.0, float("inf")])
def test_heat_max_edge_ratio_is_checked(ratio):
    with pytest.raises(InvalidInputError, match="max_edge_ratio"):
        HeatGeodesicSolver(_icosphere(2), max_edge_ratio=ratio)


@pytest.mark.slow
def test_heat_mu_on_a_mesh_with_long_edges_needs_the_split():
    # SHREC'07 cup 21 has edges up to 15 times the mean. Measured against exact (MMP) geodesics
    # from each method's own bases (benchmarks/bench_mu_accuracy.py --models 21): max relative
    # error of μ_raw heat 18%, heat with max_edge_ratio=2 2.2%, fast marching 0.5%.
    mesh = load_mesh(shrec_path(21))
    ref = np.asarray(integral_geodesic(mesh, method="fast_marching").mu_raw)

    def rel_max(r):
        return float(np.max(np.abs(np.asarray(r.mu_raw) - ref) / ref))

    assert rel_max(integral_geodesic(mesh, method="heat")) > 0.1
    assert rel_max(integral_geodesic(mesh, method="heat", heat_max_edge_ratio=2.0)) < 0.04


def _obtuse_sphere() -> Mesh:
    """icosphere(4) with every face split 1-to-3 at its centroid, lifted onto the unit sphere:
    a 120-degree angle in every face."""
    tm = trimesh.creation.icosphere(4)
    v0, f0 = np.asarray(tm.vertices), np.asarray(tm.faces)
    c = v0[f0].mean(axis=1)
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    ci = len(v0) + np.arange(len(f0))
    f = np.vstack([np.c_[f0[:, 0], f0[:, 1], ci], np.c_[f0[:, 1], f0[:, 2], ci],
                   np.c_[f0[:, 2], f0[:, 0], ci]])
    return Mesh(np.vstack([v0, c]), f)


def test_fast_marching_on_obtuse_triangles_matches_great_circles():
    # Every face of this sphere has a 120-degree angle (icosphere(4), each face split 1-to-3 at its
    # centroid, lifted onto the sphere). Vertices are often final, by an edge path, before the
    # triangle update that reaches them straight across is available; the solver reopens them
    # (dijkstra.cpp, kReopen). Measured: mean 0.3%, max 1.3% relative error beyond 0.2 rad.
    mesh = _obtuse_sphere()
    v = mesh.vertices
    solver = DijkstraGeodesicSolver(mesh, triangle_updates=True)
    for source in (0, 100, 1000):
        exact = np.arccos(np.clip(v @ v[source], -1.0, 1.0))
        far = exact > 0.2
        rel = np.abs(solver.distance(source)[far] - exact[far]) / exact[far]
        assert rel.mean() < 0.005 and rel.max() < 0.02, (source, rel.mean(), rel.max())


def _brick_slab(rows: int, h: float, cols: int = 24, w: float = 1.0, depth: float = 0.5):
    """A closed box whose top (z = 0, [0, cols·w] × [0, rows·h]) is a brick pattern: rows of
    w-long edges, every other row shifted by w/2, so nearly every top face is an isosceles
    triangle with apex angle 2·atan(w / 2h) (137° for h = 0.2 w, 171° for h = 0.04 w). The
    bottom (z = −depth) is the same pattern, the sides are quads. Returns the mesh and the mask
    of top vertices, whose exact geodesic distance to a top vertex is the planar one (the top is
    convex: a path over the sides projects into it and is no shorter)."""
    pts, grid = [], []
    for i in range(rows + 1):
        if i % 2 == 0:
            xs = np.arange(cols + 1) * w
        else:
            xs = np.r_[0.0, (np.arange(cols) + 0.5) * w, cols * w]
        grid.append(list(range(len(pts), len(pts) + len(xs))))
        pts.extend((x, i * h, 0.0) for x in xs)
    top_v = np.array(pts)
    faces = []
    for lo, up in zip(grid[:-1], grid[1:]):  # zip the two rows by x, counter-clockwise from +z
        i = j = 0
        while i < len(lo) - 1 or j < len(up) - 1:
            if j == len(up) - 1 or (i < len(lo) - 1 and top_v[lo[i + 1], 0] <= top_v[up[j + 1], 0]):
                faces.append((lo[i], lo[i + 1], up[j]))
                i += 1
            else:
                faces.append((lo[i], up[j + 1], up[j]))
                j += 1
    top = np.array(faces)
    n = len(top_v)
    loop = (grid[0] + [r[-1] for r in grid[1:]] + grid[-1][::-1][1:]
            + [r[0] for r in grid[::-1][1:-1]])
    sides = [f for a, b in zip(loop, loop[1:] + loop[:1]) for f in ((b, a, a + n), (b, a + n, b + n))]
    bottom_v = top_v - [0.0, 0.0, depth]
    mesh = Mesh(np.vstack([top_v, bottom_v]), np.vstack([top, top[:, ::-1] + n, sides]))
    return mesh, np.arange(2 * n) < n


def _brick_slab_problem(h: float) -> tuple[Mesh, np.ndarray, int, np.ndarray, np.ndarray]:
    """The brick slab at spacing h, a source on its top near (7, 3.1), the planar distances
    from it and the top vertices more than 2 away (where the error is measured)."""
    mesh, top = _brick_slab(rows=int(round(9 / h)), h=h)
    v = mesh.vertices
    source = int(np.flatnonzero(top)[np.argmin(np.linalg.norm(v[top] - [7.0, 3.1, 0.0], axis=1))])
    exact = np.linalg.norm(v[:, :2] - v[source, :2], axis=1)
    return mesh, top, source, exact, top & (exact > 2.0)


@pytest.mark.parametrize(("h", "fallback_min", "unfolded_max"), [(0.08, 1.2e-3, 2e-5),
                                                                   (0.04, 3e-3, 5e-4)])
def test_obtuse_angles_are_unfolded_on_a_brick_slab(h, fallback_min, unfolded_max):
    # Kimmel & Sethian's split of obtuse angles (dijkstra.cpp): on the brick top (apex angles
    # 157° and 171°) the edge fallback at obtuse angles leaves a max relative error of 0.18% and
    # 0.42% (measured), the unfolded updates 3e-8 and 0.011%: the planar answer up to the
    # strips that are too narrow to unfold within kMaxUnfoldSteps.
    mesh, top, source, exact, keep = _brick_slab_problem(h)
    worst = {}
    for unfold in (False, True):
        solver = DijkstraGeodesicSolver(mesh, triangle_updates=True, unfold_obtuse=unfold)
        assert solver.unfold_obtuse is unfold
        d = solver.distance(source)
        worst[unfold] = float((np.abs(d[keep] - exact[keep]) / exact[keep]).max())
    assert worst[False] > fallback_min, worst
    assert worst[True] < unfolded_max, worst


@pytest.mark.parametrize("h", [0.04, 0.02])
def test_intrinsic_delaunay_is_exact_on_a_brick_slab(h):
    # The brick top is flat, so its intrinsic Delaunay triangulation is the planar Delaunay
    # triangulation of the same points, and fast marching there is exact for a point source:
    # measured max relative error 3e-8 (the single-precision wings), against 1.1e-4 and 8e-7 for
    # the 171° and 176° slivers of the input triangulation, and never below the planar distance
    # by more than that round-off.
    mesh, top, source, exact, keep = _brick_slab_problem(h)
    worst = {}
    for idt in (False, True):
        solver = DijkstraGeodesicSolver(mesh, triangle_updates=True, intrinsic_delaunay=idt)
        assert solver.intrinsic_delaunay is idt
        d = solver.distance(source)
        worst[idt] = float((np.abs(d[keep] - exact[keep]) / exact[keep]).max())
        if idt:
            assert solver.intrinsic_flips > 0
            assert (d[top] >= exact[top] * (1 - 1e-6) - 1e-9).all()
    assert worst[True] < 1e-6, worst
    assert worst[True] <= worst[False], worst


def test_intrinsic_delaunay_on_obtuse_sphere_is_at_least_as_accurate():
    # icosphere(4) with every face split 1-to-3 at its centroid: 120° angles everywhere, which
    # the flips undo (the split edges are not Delaunay). Measured against great circles beyond
    # 0.2 rad.
    mesh = _obtuse_sphere()
    v = mesh.vertices
    fmm = DijkstraGeodesicSolver(mesh, triangle_updates=True)
    idt = DijkstraGeodesicSolver(mesh, triangle_updates=True, intrinsic_delaunay=True)
    assert idt.intrinsic_flips > 0
    for source in (0, 100, 1000):
        exact = np.arccos(np.clip(v @ v[source], -1.0, 1.0))
        far = exact > 0.2
        errs = [np.abs(s.distance(source)[far] - exact[far]) / exact[far] for s in (fmm, idt)]
        assert errs[1].mean() <= errs[0].mean() * 1.05, (source, errs[0].mean(), errs[1].mean())
        assert errs[1].max() < 0.02, (source, errs[1].max())


@pytest.mark.shrec
def test_intrinsic_delaunay_removes_the_sliver_fan_error_of_bearing_344():
    # SHREC'07 bearing 344: a fan of slivers round hub vertex 55 (a 332° cone point), where the
    # input triangulation's updates are 1.6-5.5% short even from exact inputs (dijkstra.cpp).
    # Against exact polyhedral geodesics (MMP, the optional pygeodesic of the bench extra),
    # measured max relative error from vertex 1000: 8.1% on the input triangulation, 1.0% on
    # the intrinsic Delaunay one.
    pg = pytest.importorskip("pygeodesic.geodesic", reason="pygeodesic is a bench dependency")
    mesh = load_mesh(shrec_path(344))
    algo = pg.PyGeodesicAlgorithmExact(mesh.vertices, mesh.faces.astype(np.int32))
    exact = np.asarray(algo.geodesicDistances(np.array([1000], dtype=np.int32), None)[0])
    far = exact > 1e-9
    err = {}
    for idt in (False, True):
        d = DijkstraGeodesicSolver(mesh, triangle_updates=True,
                                   intrinsic_delaunay=idt).distance(1000)
        err[idt] = float(np.max(np.abs(d[far] - exact[far]) / exact[far]))
    assert err[False] > 0.05, err
    assert err[True] < 0.015, err


def test_intrinsic_delaunay_edges_are_surface_paths():
    # Every edge of the intrinsic Delaunay triangulation stands for a straight segment across
    # the input faces, so plain Dijkstra on its graph measures surface paths and can never be
    # shorter than the exact polyhedral geodesic (MMP). A flip whose new length came out short
    # (round-off in the quad's unfolding on slivers, a flip across a near-degenerate triangle)
    # would show here. Built-in chair 4, a manifold3d union with long thin faces: 507 flips;
    # measured shortfall at most 1e-15 (session 10), where fast marching on the same graph is
    # up to 4.5% short near the legs' rims (its point-source update, not the lengths).
    pg = pytest.importorskip("pygeodesic.geodesic", reason="pygeodesic is a bench dependency")
    from partgrasp.objects import make_object

    mesh = make_object("chair", seed=4).to_mesh()
    solver = DijkstraGeodesicSolver(mesh, triangle_updates=False, intrinsic_delaunay=True)
    assert solver.intrinsic_flips > 100 and solver.refused_flips == 0
    algo = pg.PyGeodesicAlgorithmExact(mesh.vertices, mesh.faces.astype(np.int32))
    for source in (0, 1730, 3428):
        exact = np.asarray(algo.geodesicDistances(np.array([source], dtype=np.int32), None)[0])
        d = solver.distance(source)
        assert (d >= exact * (1 - 1e-9) - 1e-12).all(), (source, float(np.min(d - exact)))


def _plate_with_a_long_edge(H: float, h: float, eps: float = 0.05):
    """A closed unit-square plate of thickness H whose top has the edge A–B across its whole
    width (A, B at eps from the left and right rims) with apexes C, D at ±h off its midpoint;
    the bottom is a fan round its centre. Returns (mesh, bottom centre, C, D)."""
    top = [(0, 0), (1, 0), (1, 1), (0, 1), (eps, 0.5), (1 - eps, 0.5), (0.5, 0.5 + h),
           (0.5, 0.5 - h)]
    p0, p1, p2, p3, a, b, c, d = range(8)
    bottom = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)]
    v = [(x, y, H) for x, y in top] + [(x, y, 0.0) for x, y in bottom]
    q = [8 + i for i in range(5)]
    f = [(a, d, b), (a, b, c), (a, c, p3), (c, p2, p3), (c, b, p2), (p0, a, p3), (b, p1, p2),
         (p0, d, a), (p0, p1, d), (d, p1, b)]
    f += [(q[4], q[(i + 1) % 4], q[i]) for i in range(4)]
    f += [t for i in range(4) for t in ((q[i], q[(i + 1) % 4], (i + 1) % 4),
                                        (q[i], (i + 1) % 4, i))]
    return Mesh(np.array(v, dtype=float), np.array(f)), q[4], c, d


@pytest.mark.parametrize(("H", "h"), [(0.1, 0.1), (0.1, 0.2), (0.05, 0.1)])
def test_no_fictitious_source_across_a_long_edge(H, h):
    # From the bottom centre, A and B are reached over the left and right rims (distance
    # 0.5 + H + eps each), C over the far rim: exactly 1 + H − h (the straight line in the
    # unfolding across that rim). The two ends of A–B define a virtual source S only
    # 0.40-0.47 below A–B, and the update S→C gave 0.50-0.67 before the far-side test
    # (dijkstra.cpp, fictitious_source: D lies inside S A B but is much farther than |SD|),
    # 26-48% short. With it every vertex is exact up to round-off (measured 1.5e-8; the plate
    # is flat between the rims, so the fast-marching updates are exact).
    mesh, source, c, d = _plate_with_a_long_edge(H, h)
    dist = DijkstraGeodesicSolver(mesh, triangle_updates=True).distance(source)
    assert dist[c] == pytest.approx(1 + H - h, rel=1e-5)
    assert dist[d] == pytest.approx(1 + H - h, rel=1e-5)
    # Every other vertex against its analytic distance: the corners of the top over a rim, the
    # rest by symmetry from the same unfoldings (the plate is the polyhedron itself).
    x, y, z = mesh.vertices.T
    to_rim = np.minimum.reduce([
        np.hypot(0.5 + H + x, y - 0.5), np.hypot(0.5 + H + (1 - x), y - 0.5),
        np.hypot(0.5 + H + y, x - 0.5), np.hypot(0.5 + H + (1 - y), x - 0.5)])
    exact = np.where(z > 0, to_rim, np.hypot(x - 0.5, y - 0.5))
    far = exact > 0.1
    assert np.max(np.abs(dist[far] - exact[far]) / exact[far]) < 1e-5


def test_unfold_obtuse_needs_triangle_updates(sphere):
    assert not DijkstraGeodesicSolver(sphere, unfold_obtuse=True).unfold_obtuse
    mu_on = integral_geodesic(sphere, n_bases=8, unfold_obtuse=True).mu_raw
    mu_off = integral_geodesic(sphere, n_bases=8, unfold_obtuse=False).mu_raw
    # icosphere faces are acute: nothing to unfold, the same μ either way.
    np.testing.assert_allclose(mu_on, mu_off, rtol=1e-12)


# -- properties ------------------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
def test_distances_are_symmetric_and_zero_at_the_source(method, torus):
    solver = geodesic_solver(torus, method)
    a, b = 3, torus.n_vertices - 10
    da, db = solver.distance(a), solver.distance(b)
    assert da[a] == pytest.approx(0.0, abs=1e-12)
    assert (np.delete(da, a) > 0).all()
    # Exact for graph shortest paths; the approximations only up to their error (heat's is ~3%
    # on this coarse torus, whose tube is only a few heat-method time scales wide).
    rel = {"dijkstra": 1e-12, "heat": 0.05, "fast_marching": 0.002,
           "fast_marching_idt": 0.002}[method]
    assert da[b] == pytest.approx(db[a], rel=rel)


@pytest.mark.parametrize("method", METHODS)
def test_several_sources_give_the_nearest(method, sphere):
    solver = geodesic_solver(sphere, method)
    sources = np.array([0, 100, 500])
    nearest = np.min([solver.distance(int(s)) for s in sources], axis=0)
    np.testing.assert_allclose(solver.distance(sources), nearest, atol=0.01)
    np.testing.assert_allclose(solver.distance([0, 100, 500, 100]), solver.distance(sources))


def test_one_off_matches_the_solver(sphere):
    for method in METHODS:
        np.testing.assert_array_equal(
            geodesic_distance(sphere, [7], method=method),
            geodesic_solver(sphere, method).distance(7),
        )


def test_solver_attributes(sphere):
    heat = HeatGeodesicSolver(sphere, intrinsic_delaunay=False)
    assert heat.n_vertices == sphere.n_vertices
    assert heat.method == "heat"
    assert not heat.intrinsic_delaunay
    assert heat.mesh is sphere
    fmm = DijkstraGeodesicSolver(sphere, triangle_updates=True)
    assert fmm.method == "fast_marching"
    assert fmm.triangle_updates
    assert "DijkstraGeodesicSolver(n_vertices=642" in repr(fmm)
    assert not fmm.intrinsic_delaunay
    assert fmm.intrinsic_flips == 0
    idt = geodesic_solver(sphere, "fast_marching_idt")
    assert idt.method == "fast_marching_idt"
    assert idt.intrinsic_delaunay and idt.triangle_updates
    assert idt.refused_flips == 0
    assert heat.distance(np.int64(3)).dtype == np.float64


def test_vertex_areas_sum_to_area(torus):
    a = vertex_areas(torus)
    assert a.shape == (torus.n_vertices,)
    assert (a > 0).all()
    assert a.sum() == pytest.approx(torus.area, rel=1e-12)


def test_queries_release_the_gil(sphere):
    # Two threads on two solvers must both finish; with the GIL held this would still pass, so
    # the check is only that the release does not deadlock or crash.
    solvers = [HeatGeodesicSolver(sphere), DijkstraGeodesicSolver(sphere, triangle_updates=True)]
    out: dict[int, np.ndarray] = {}

    def run(i: int) -> None:
        out[i] = solvers[i].distance(list(range(0, 600, 50)))

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert set(out) == {0, 1}


# -- integral geodesic -----------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("sampling", ["farthest_point", "area_uniform"])
def test_mu_range_bases_and_areas(method, sampling):
    mesh = _lumpy()
    r = integral_geodesic(mesh, n_bases=32, sampling=sampling, method=method, seed=3)
    assert isinstance(r, IntegralGeodesicResult)
    assert r.mu.shape == (mesh.n_vertices,)
    assert r.mu.min() == 0.0
    assert r.mu.max() == 1.0
    assert r.n_bases == 32
    assert len(set(r.bases.tolist())) == 32
    assert r.bases.dtype == np.int64
    assert r.base_areas.sum() == pytest.approx(mesh.area, rel=1e-9)
    assert (r.mu_raw > 0).all()
    assert r.method == method
    assert r.sampling == sampling
    assert 0 <= r.seconds_factorize <= r.seconds_total
    assert r.seconds_distances <= r.seconds_total
    # The maximum of μ is at one of the two tips of the long axis (x = ±2).
    assert abs(mesh.vertices[np.argmax(r.mu), 0]) > 1.5


def test_mu_result_is_frozen():
    r = integral_geodesic(_icosphere(2), n_bases=8, method="dijkstra")
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.mu = np.zeros(3)  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        r.mu[0] = 0.5


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("sampling", ["farthest_point", "area_uniform"])
def test_mu_invariant_to_rotation_translation_and_scale(method, sampling):
    mesh = _lumpy()
    moved = mesh.transformed(
        _rigid_scale(2.1, np.array([0.2, 1.0, -0.4]), 0.37, np.array([5, 1, -2]))
    )
    a = integral_geodesic(mesh, n_bases=32, sampling=sampling, method=method, seed=9)
    b = integral_geodesic(moved, n_bases=32, sampling=sampling, method=method, seed=9)
    np.testing.assert_array_equal(a.bases, b.bases)
    np.testing.assert_allclose(a.mu, b.mu, atol=1e-6)
    assert b.mu_raw.sum() / a.mu_raw.sum() == pytest.approx(0.37**3, rel=1e-6)


def test_area_uniform_is_seeded():
    mesh = _lumpy()
    a = integral_geodesic(mesh, n_bases=16, sampling="area_uniform", method="dijkstra", seed=1)
    b = integral_geodesic(mesh, n_bases=16, sampling="area_uniform", method="dijkstra", seed=1)
    c = integral_geodesic(mesh, n_bases=16, sampling="area_uniform", method="dijkstra", seed=2)
    np.testing.assert_array_equal(a.mu, b.mu)
    assert not np.array_equal(a.bases, c.bases)


def test_n_bases_is_clamped_to_the_vertex_count():
    tetra = trimesh.Trimesh(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    )
    r = integral_geodesic(Mesh.from_trimesh(tetra), n_bases=50, method="dijkstra")
    assert r.n_bases == 4


def test_mu_on_the_builtin_cup():
    from partgrasp.objects import make_object

    cup = make_object("cup").to_mesh()
    r = integral_geodesic(cup, n_bases=32)
    assert np.isfinite(r.mu).all()
    assert r.mu.min() == 0.0
    assert r.mu.max() == 1.0


@pytest.mark.shrec
def test_mu_on_a_shrec_model():
    mesh = load_mesh(shrec_path(1))
    report = mesh.validate()
    if not report.ok:
        pytest.skip(f"SHREC model 1 is not a closed manifold here: {report.summary()}")
    r = integral_geodesic(mesh, n_bases=32)
    assert r.mu.shape == (mesh.n_vertices,)
    assert np.isfinite(r.mu).all()
    assert r.mu.min() == 0.0
    assert r.mu.max() == 1.0
    assert r.base_areas.sum() == pytest.approx(mesh.area, rel=1e-9)


# -- errors ----------------------------------------------------------------------------------------
def _open_sphere() -> Mesh:
    m = _icosphere(2)
    return Mesh(m.vertices, m.faces[1:], source="open.off")


@pytest.mark.parametrize(
    "call",
    [
        lambda m: HeatGeodesicSolver(m),
        lambda m: DijkstraGeodesicSolver(m),
        lambda m: geodesic_distance(m, 0, method="fast_marching"),
        lambda m: integral_geodesic(m),
    ],
)
def test_open_mesh_is_a_geometry_error(call):
    with pytest.raises(GeometryError, match=r"(?s)open\.off: .*boundary"):
        call(_open_sphere())


def test_two_components_are_a_geometry_error(sphere):
    v = np.vstack([sphere.vertices, sphere.vertices + np.array([3.0, 0.0, 0.0])])
    f = np.vstack([sphere.faces, sphere.faces + sphere.n_vertices])
    with pytest.raises(GeometryError, match="component"):
        HeatGeodesicSolver(Mesh(v, f))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("bad", [642, -1])
def test_source_out_of_range_names_the_index(sphere, method, bad):
    solver = geodesic_solver(sphere, method)
    with pytest.raises(InvalidInputError, match=rf"source vertex {bad} .*\[0, 642\)"):
        solver.distance([0, bad])
    with pytest.raises(ValueError, match="out of range"):
        solver.distance(bad)


@pytest.mark.parametrize(
    ("sources", "match"),
    [
        ([], "source list is empty"),
        (np.array([], dtype=np.int64), "source list is empty"),
        ([0.5, 1.0], "must hold integers"),
        ([[0, 1]], r"1-D sequence of ints, got shape \(1, 2\)"),
        (True, "must be vertex indices"),
    ],
)
def test_bad_sources(sphere, sources, match):
    with pytest.raises(InvalidInputError, match=match):
        HeatGeodesicSolver(sphere).distance(sources)
    with pytest.raises(InvalidInputError, match=match):
        geodesic_distance(sphere, sources)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_bases": 0}, "n_bases must be at least 1, got 0"),
        ({"n_bases": 2.5}, "n_bases must be an integer"),
        ({"sampling": "random"}, "sampling must be one of"),
        ({"method": "exact"}, "method must be one of"),
        ({"seed": -1}, "seed must be a non-negative integer"),
    ],
)
def test_bad_integral_geodesic_arguments(sphere, kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        integral_geodesic(sphere, **kwargs)


def test_bad_method_and_mesh_type(sphere):
    with pytest.raises(InvalidInputError, match="method must be one of"):
        geodesic_distance(sphere, 0, method="Heat")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match=r"expected a partgrasp\.mesh\.Mesh, got Trimesh"):
        HeatGeodesicSolver(sphere.to_trimesh())  # type: ignore[arg-type]
