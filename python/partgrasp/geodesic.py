"""Geodesic distances and the integral geodesic function μ (paper §III).

The segmentation builds its Reeb graph on μ(v) = Σ_b g(v, b) · area(b), a sum of geodesic
distances g from every vertex to base vertices b spread evenly over the surface, each weighted by
the area it stands for (Hilaga et al. 2001). μ is small at the "centre" of a shape and large at
its extremities, and it does not change when the object is moved or scaled, which is why the
paper uses it.

Three solvers compute g, all in the C++ core, all built once per mesh and then queried per source:

``"heat"``
    The heat method (Crane, Weischedel, Wardetzky 2013) through CGAL, on the intrinsic Delaunay
    triangulation: one sparse factorisation at construction, two back-substitutions per source.
    Mean error about 1% on an icosphere, 1.5-2.5% on a SHREC'07 model; smooth, but it
    underestimates where edge lengths vary a lot (its time step follows the mean edge).
``"dijkstra"``
    Shortest paths along edges. Cheapest per source, but paths must follow edges, so distances
    come out 6-9% too long on average (metrication error), up to 41% across a regular grid.
``"fast_marching"``
    Dijkstra's order with triangle-unfolding updates (Kimmel & Sethian 1998; Novotni & Klein
    2002): 0.2% mean error on an icosphere, about 1% on a SHREC'07 model, exact on developable
    surfaces; no factorisation. The default for :func:`integral_geodesic`.
``"fast_marching_idt"``
    The same fast marching on the intrinsic Delaunay triangulation of the same vertices
    (Bobenko & Springborn 2007; Sharp, Soliman & Crane 2019): edges are flipped once per solver,
    by their lengths alone, until the two angles opposite every edge sum to at most π, which
    removes the slivers fast marching is least accurate on. The surface does not change, so the
    distances at the input vertices are read off directly. Against exact geodesics (μ's max
    relative error): SHREC'07 bearing 344 6.55% -> 0.40%, table 141 at 10K vertices 2.00% ->
    0.60%, all 100 dev meshes within 2%. The flips cost about 10 ms at 10K vertices, once.
    Not :func:`partgrasp.segment`'s default: its merge filter keeps the parts of two built-in
    objects only with fast marching's error (exact μ loses them too; session 10).

Every mesh must be a closed, oriented, single-component 2-manifold
(:class:`~partgrasp.errors.GeometryError` otherwise); the GIL is released while the core works.

Examples
--------
>>> import numpy as np, trimesh
>>> from partgrasp.mesh import Mesh
>>> from partgrasp.geodesic import HeatGeodesicSolver, integral_geodesic
>>> sphere = Mesh.from_trimesh(trimesh.creation.icosphere(4))
>>> solver = HeatGeodesicSolver(sphere)          # factorises once
>>> d = solver.distance(0)                        # (n,) distances from vertex 0
>>> bool(abs(d.max() - np.pi) < 0.1)              # the antipode is π away
True
>>> mu = integral_geodesic(sphere, n_bases=32).mu  # (n,) in [0, 1]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from partgrasp import _core
from partgrasp._validation import frozen
from partgrasp.errors import GeometryError, InvalidInputError
from partgrasp.mesh import Mesh

__all__ = [
    "METHODS",
    "SAMPLINGS",
    "DijkstraGeodesicSolver",
    "GeodesicMethod",
    "HeatGeodesicSolver",
    "IntegralGeodesicResult",
    "Sampling",
    "geodesic_distance",
    "geodesic_solver",
    "integral_geodesic",
    "vertex_areas",
]

_cg = _core.geodesic

#: Names accepted for ``method``.
GeodesicMethod = Literal["heat", "dijkstra", "fast_marching", "fast_marching_idt"]
#: Names accepted for ``sampling``.
Sampling = Literal["farthest_point", "area_uniform"]

METHODS: tuple[str, ...] = ("heat", "dijkstra", "fast_marching", "fast_marching_idt")
SAMPLINGS: tuple[str, ...] = ("farthest_point", "area_uniform")


def _check_mesh(mesh: Any, func: str) -> Mesh:
    if not isinstance(mesh, Mesh):
        raise InvalidInputError(
            f"{func}: expected a partgrasp.mesh.Mesh, got {type(mesh).__name__} "
            "(use Mesh.from_trimesh or Mesh(vertices, faces))"
        )
    return mesh


def _method(method: str, func: str) -> Any:
    if method not in METHODS:
        raise InvalidInputError(
            f"{func}: method must be one of {', '.join(map(repr, METHODS))}, got {method!r}"
        )
    return getattr(_cg.GeodesicMethod, method)


def _sources(sources: int | ArrayLike, func: str) -> int | list[int]:
    """An int for a single source, a list of ints otherwise (range checks are the core's)."""
    if isinstance(sources, (bool, np.bool_)):
        raise InvalidInputError(f"{func}: sources must be vertex indices, got {sources!r}")
    if isinstance(sources, (int, np.integer)):
        return int(sources)
    arr = np.asarray(sources)
    if arr.ndim != 1:
        raise InvalidInputError(
            f"{func}: sources must be an int or a 1-D sequence of ints, got shape {arr.shape}"
        )
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise InvalidInputError(f"{func}: sources must hold integers, got dtype {arr.dtype}")
    return [int(i) for i in arr]


def _with_source(exc: GeometryError, mesh: Mesh) -> GeometryError:
    return GeometryError(f"{mesh.source}: {exc}") if mesh.source else exc


class _Solver:
    """Shared query interface; subclasses build the core object."""

    __slots__ = ("_mesh", "_solver")

    _solver: Any
    _mesh: Mesh

    def distance(self, sources: int | ArrayLike) -> np.ndarray:
        """Geodesic distance from every vertex to the nearest source.

        Parameters
        ----------
        sources : int or (k,) array_like of int
            One source vertex, or several (duplicates are harmless).

        Returns
        -------
        (n,) float64 ndarray
            Zero at the sources.

        Raises
        ------
        InvalidInputError
            An empty source list, a non-integer, or an index outside [0, n) (the message names
            it).
        """
        return np.asarray(self._solver.distance(_sources(sources, "distance")), dtype=np.float64)

    @property
    def n_vertices(self) -> int:
        """Number of vertices of the mesh."""
        return int(self._solver.n_vertices())

    @property
    def method(self) -> str:
        """The algorithm: ``"heat"``, ``"dijkstra"``, ``"fast_marching"`` or
        ``"fast_marching_idt"``."""
        return str(self._solver.method().name)

    @property
    def mesh(self) -> Mesh:
        """The mesh the solver was built on."""
        return self._mesh

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n_vertices={self.n_vertices}, method={self.method!r})"


class HeatGeodesicSolver(_Solver):
    """Heat-method geodesic distances, factorised once per mesh.

    Parameters
    ----------
    mesh : Mesh
        A closed, oriented, single-component 2-manifold.
    intrinsic_delaunay : bool
        Build the Laplacian on the intrinsic Delaunay triangulation (default): much more accurate
        on slivers and decimated meshes. ``False`` uses the input triangulation as is.
    max_edge_ratio : float
        0 (default): the mesh as given. Otherwise (>= 1) the heat flow runs on a copy whose edges
        longer than this many mean edge lengths are split at their midpoints: the same
        polyhedron (the same exact geodesics), but CGAL's time step, the squared mean edge
        length, is then right for every element. Distances are returned for the input vertices.
        With 2, μ's max relative error against exact geodesics went 18% -> 2.2% on SHREC'07 cup
        21 and 30% -> 1.8% on table 141 decimated to 10K vertices.

    Raises
    ------
    GeometryError
        The mesh is not a closed manifold (the message lists the problems).

    Notes
    -----
    Construction assembles and factorises the matrices (about 0.15 s at 10K vertices); each
    :meth:`distance` call then costs a few milliseconds. Several sources are handled as the
    minimum over single-source solves, so the cost grows with their number. Not safe to query
    from several threads at once.

    Examples
    --------
    >>> import trimesh
    >>> solver = HeatGeodesicSolver(Mesh.from_trimesh(trimesh.creation.icosphere(3)))
    >>> d = solver.distance([0, 10])          # distance to the nearer of two vertices
    """

    __slots__ = ()

    def __init__(self, mesh: Mesh, *, intrinsic_delaunay: bool = True,
                 max_edge_ratio: float = 0.0):
        self._mesh = _check_mesh(mesh, "HeatGeodesicSolver")
        try:
            self._solver = _cg.HeatGeodesicSolver(
                mesh.vertices, mesh.faces, bool(intrinsic_delaunay), float(max_edge_ratio)
            )
        except GeometryError as exc:
            raise _with_source(exc, mesh) from None

    @property
    def intrinsic_delaunay(self) -> bool:
        """Whether the solver works on the intrinsic Delaunay triangulation."""
        return bool(self._solver.intrinsic_delaunay())

    @property
    def max_edge_ratio(self) -> float:
        """Edges longer than this many mean edge lengths are split first (0: none)."""
        return float(self._solver.max_edge_ratio())


class DijkstraGeodesicSolver(_Solver):
    """Shortest-path geodesic distances, optionally with fast-marching triangle updates.

    Parameters
    ----------
    mesh : Mesh
        A closed, oriented, single-component 2-manifold.
    triangle_updates : bool
        ``False`` (default): plain Dijkstra on the edge graph, which overestimates distances by
        its metrication error (about 7% mean on an icosphere). ``True``: a vertex may also be
        reached across a triangle whose other two vertices are final, the fast-marching update,
        which brings the error to a few tenths of a percent at two to three times the cost.
    unfold_obtuse : bool
        With triangle updates: split every obtuse angle by a virtual edge to a vertex found by
        unfolding its neighbours into its plane (Kimmel & Sethian 1998), so the update there is
        a true, causal triangle update (``True``, default); ``False`` keeps the edge update at
        obtuse angles (the behaviour before session 6, for comparisons). Ignored otherwise.
    intrinsic_delaunay : bool
        Work on the intrinsic Delaunay triangulation of the same vertices (``False``, default:
        the input triangulation). Edges whose two opposite angles sum to more than π are
        flipped once, at construction, with the new edge's length from the law of cosines; the
        edge graph, the triangle updates and the obtuse-corner unfolding then use intrinsic edge
        lengths. A flip that would make two edges join the same two vertices is refused
        (:attr:`refused_flips`).

    Raises
    ------
    GeometryError
        The mesh is not a closed manifold.
    """

    __slots__ = ()

    def __init__(self, mesh: Mesh, *, triangle_updates: bool = False, unfold_obtuse: bool = True,
                 intrinsic_delaunay: bool = False):
        self._mesh = _check_mesh(mesh, "DijkstraGeodesicSolver")
        try:
            self._solver = _cg.DijkstraGeodesicSolver(
                mesh.vertices, mesh.faces, bool(triangle_updates), bool(unfold_obtuse),
                bool(intrinsic_delaunay),
            )
        except GeometryError as exc:
            raise _with_source(exc, mesh) from None

    @property
    def triangle_updates(self) -> bool:
        """Whether fast-marching triangle updates are on."""
        return bool(self._solver.triangle_updates())

    @property
    def unfold_obtuse(self) -> bool:
        """Whether obtuse angles are split by unfolding (only with triangle updates)."""
        return bool(self._solver.unfold_obtuse())

    @property
    def intrinsic_delaunay(self) -> bool:
        """Whether the solver works on the intrinsic Delaunay triangulation."""
        return bool(self._solver.intrinsic_delaunay())

    @property
    def intrinsic_flips(self) -> int:
        """Edges flipped to reach the intrinsic Delaunay triangulation (0 without it)."""
        return int(self._solver.intrinsic_flips())

    @property
    def refused_flips(self) -> int:
        """Flips refused because they would create a multi-edge (counted per refusal)."""
        return int(self._solver.refused_flips())


def geodesic_solver(
    mesh: Mesh, method: GeodesicMethod = "heat"
) -> HeatGeodesicSolver | DijkstraGeodesicSolver:
    """The solver for a method name: ``"heat"`` (intrinsic Delaunay), ``"dijkstra"``,
    ``"fast_marching"`` (Dijkstra with triangle updates) or ``"fast_marching_idt"`` (the same on
    the intrinsic Delaunay triangulation)."""
    _method(method, "geodesic_solver")
    if method == "heat":
        return HeatGeodesicSolver(mesh)
    return DijkstraGeodesicSolver(mesh, triangle_updates=method != "dijkstra",
                                  intrinsic_delaunay=method == "fast_marching_idt")


def geodesic_distance(
    mesh: Mesh, sources: int | ArrayLike, method: GeodesicMethod = "heat"
) -> np.ndarray:
    """One-off geodesic distances from every vertex to the nearest source.

    Builds a solver and discards it; for several queries on one mesh keep a
    :class:`HeatGeodesicSolver` or :class:`DijkstraGeodesicSolver` instead.

    Parameters
    ----------
    mesh : Mesh
        A closed, oriented, single-component 2-manifold.
    sources : int or (k,) array_like of int
        Source vertex or vertices.
    method : {"heat", "dijkstra", "fast_marching", "fast_marching_idt"}
        The algorithm (see the module docstring).

    Returns
    -------
    (n,) float64 ndarray

    Raises
    ------
    GeometryError
        The mesh is not a closed manifold.
    InvalidInputError
        Bad sources or an unknown method.
    """
    mesh = _check_mesh(mesh, "geodesic_distance")
    m = _method(method, "geodesic_distance")
    src = _sources(sources, "geodesic_distance")
    try:
        src_list = [src] if isinstance(src, int) else src
        out = _cg.geodesic_distance(mesh.vertices, mesh.faces, src_list, m)
    except GeometryError as exc:
        raise _with_source(exc, mesh) from None
    return np.asarray(out, dtype=np.float64)


def vertex_areas(mesh: Mesh) -> np.ndarray:
    """(n,) float64 area per vertex: one third of each incident face's area.

    The areas sum to the surface area; they are the weights of μ's quadrature.
    """
    mesh = _check_mesh(mesh, "vertex_areas")
    return np.asarray(_cg.vertex_areas(mesh.vertices, mesh.faces), dtype=np.float64)


@dataclass(frozen=True)
class IntegralGeodesicResult:
    """The integral geodesic function and how it was obtained (see :func:`integral_geodesic`).

    Attributes
    ----------
    mu : (n,) float64 ndarray
        μ normalised to [0, 1]: (μ_raw − min) / (max − min).
    mu_raw : (n,) float64 ndarray
        Σ_b g(v, b) · area(b), in length³ (scales by s³ when the mesh is scaled by s).
    bases : (k,) int64 ndarray
        Base vertices, in the order they were chosen.
    base_areas : (k,) float64 ndarray
        Area of each base's geodesic Voronoi cell (sums to the surface area).
    method, sampling : str
        The solver and base sampling used.
    seconds_factorize, seconds_distances, seconds_total : float
        Time to validate and build the solver, for the k distance fields, and in all.
    """

    mu: np.ndarray
    mu_raw: np.ndarray
    bases: np.ndarray
    base_areas: np.ndarray
    method: str
    sampling: str
    seconds_factorize: float
    seconds_distances: float
    seconds_total: float

    @property
    def n_bases(self) -> int:
        """Number of base vertices actually used (n_bases clamped to the vertex count)."""
        return int(self.bases.shape[0])


def integral_geodesic(
    mesh: Mesh,
    n_bases: int = 32,
    sampling: Sampling = "farthest_point",
    method: GeodesicMethod = "fast_marching",
    seed: int = 0,
    heat_max_edge_ratio: float = 0.0,
    unfold_obtuse: bool = True,
) -> IntegralGeodesicResult:
    """The integral geodesic function μ of Hilaga et al. (2001), normalised to [0, 1].

    μ(v) = Σ_b g(v, b) · area(b), where the base vertices b are spread over the surface and
    area(b) is the area of b's geodesic Voronoi cell, so the sum approximates ∫_S g(v, p) dS(p)
    (the paper's mapping function for the Reeb graph, §III). One solver serves both the base
    sampling and μ; no distance field is computed twice.

    Parameters
    ----------
    mesh : Mesh
        A closed, oriented, single-component 2-manifold. Its pose and scale do not matter.
    n_bases : int
        Number of base vertices, >= 1 (clamped to the vertex count). The cost is one distance
        query per base. μ is smooth: against the exact μ of a SHREC'07 model, 32 bases were
        within 0.023 (max) of it and more bases did not bring any solver closer.
    sampling : {"farthest_point", "area_uniform"}
        ``"farthest_point"``: geodesic farthest-point sampling from the vertex farthest from the
        area-weighted centroid (deterministic, evenly spread). ``"area_uniform"``: vertices drawn
        with probability proportional to their area, reproducibly from `seed`.
    method : {"fast_marching", "fast_marching_idt", "heat", "dijkstra"}
        Geodesic solver (see the module docstring). Fast marching, the default, gave the μ
        closest to the exact one (max / mean error 0.023 / 0.003, against 0.062 / 0.008 for
        Dijkstra and 0.068 / 0.018 for heat) and needs no factorisation.
    seed : int
        Seed of the ``"area_uniform"`` draw (ignored otherwise), >= 0.
    heat_max_edge_ratio : float
        With ``method="heat"``: :class:`HeatGeodesicSolver`'s ``max_edge_ratio`` (0: off).
    unfold_obtuse : bool
        With ``method="fast_marching"`` or ``"fast_marching_idt"``:
        :class:`DijkstraGeodesicSolver`'s ``unfold_obtuse``
        (``False`` only to compare with the edge fallback at obtuse angles).

    Returns
    -------
    IntegralGeodesicResult

    Raises
    ------
    GeometryError
        The mesh is not a closed manifold.
    InvalidInputError
        n_bases < 1, a negative seed, or an unknown sampling or method.

    Examples
    --------
    >>> import numpy as np, trimesh
    >>> sphere = Mesh.from_trimesh(trimesh.creation.icosphere(3))
    >>> cigar = sphere.transformed(np.diag([3.0, 1.0, 1.0, 1.0]))   # stretched along x
    >>> r = integral_geodesic(cigar, n_bases=32)
    >>> bool(r.mu.min() == 0.0 and r.mu.max() == 1.0)
    True
    """
    mesh = _check_mesh(mesh, "integral_geodesic")
    if isinstance(n_bases, bool) or not isinstance(n_bases, (int, np.integer)):
        raise InvalidInputError(f"integral_geodesic: n_bases must be an integer, got {n_bases!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInputError(
            f"integral_geodesic: seed must be a non-negative integer, got {seed!r}"
        )
    if sampling not in SAMPLINGS:
        raise InvalidInputError(
            f"integral_geodesic: sampling must be one of {', '.join(map(repr, SAMPLINGS))}, "
            f"got {sampling!r}"
        )
    opts = _cg.IntegralGeodesicOptions()
    opts.n_bases = int(n_bases)
    opts.sampling = getattr(_cg.BaseSampling, sampling)
    opts.method = _method(method, "integral_geodesic")
    opts.seed = int(seed)
    opts.heat_max_edge_ratio = float(heat_max_edge_ratio)
    opts.unfold_obtuse = bool(unfold_obtuse)
    try:
        r = _cg.integral_geodesic(mesh.vertices, mesh.faces, opts)
    except GeometryError as exc:
        raise _with_source(exc, mesh) from None
    return IntegralGeodesicResult(
        mu=frozen(r.mu, np.float64),
        mu_raw=frozen(r.mu_raw, np.float64),
        bases=frozen(r.bases, np.int64),
        base_areas=frozen(r.base_areas, np.float64),
        method=method,
        sampling=sampling,
        seconds_factorize=float(r.seconds_factorize),
        seconds_distances=float(r.seconds_distances),
        seconds_total=float(r.seconds_total),
    )
