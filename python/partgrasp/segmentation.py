"""Part segmentation: Reeb graph of the integral geodesic function and the merge filter (§III).

The pipeline of :func:`segment`:

1. check the mesh (closed, oriented, one component; the mesh layer's errors otherwise);
2. for meshes above ``analysis_vertices``, decimate a copy to that size (quadric edge collapse,
   topology kept) — μ costs one geodesic solve per base vertex, and the paper decimates for the
   same reason;
3. μ(v) = Σ_b g(v, b)·area(b) on that copy (Hilaga et al. 2001), with fast-marching geodesics
   on the intrinsic Delaunay triangulation (or on the input's, or the heat method, one
   factorisation reused, Crane et al. 2013), bases by geodesic farthest-point sampling;
4. μ carried back to every vertex of the input (inverse-distance weights of the 4 nearest
   analysis vertices; μ is smooth, so this costs well under a band width);
5. the Reeb graph of μ at ``levels`` bands on the *input* mesh, triangles split along the
   isolines, so labels are exact per face and per vertex;
6. the merge filter (Berretti, Del Bimbo, Pala 2009): nodes join the part below them where the
   level-set cardinality does not change or where one continuation dominates (girth ratio),
   branches of comparable girth start parts (and so do merges of comparable branches, where a
   loop closes), parts under ``min_part_area`` are absorbed by their neighbour, the two sides of
   one thin wall (a cup's inside and outside, which μ's level sets split at the rim) become one
   part (also when the band round a cup's rim lies between them), a part of a single band
   between two critical events joins the part below, and junctions without a concave crease
   along the minimum cut the refinement (8) would take there (minima rule; or read near μ's
   isoline, ``junction_test="isoline"``) are erased;
7. where μ's minimum is a belt round an elongated trunk, the trunk's two chains join the
   minimum's part, each chain's head cut off at its neck first (``merge_body``,
   :mod:`partgrasp.body`); then each limb's boundary moves up to where the limb flares into its
   parent (``extend_limbs``, :mod:`partgrasp.limbs`);
8. each boundary between two adjacent parts, so far a μ iso-contour, moves onto a minimum cut
   through a band around it (Katz & Tal 2003, §4; :mod:`partgrasp.boundaries`): onto the
   concave crease where a limb meets the body, instead of where the limb's level set leaves
   the body's. Parts and the part graph stay.

Examples
--------
>>> from partgrasp.objects import make_object
>>> from partgrasp.segmentation import segment
>>> seg = segment(make_object("table").to_mesh())     # doctest: +SKIP
>>> seg.n_parts, [round(p.relative_area, 2) for p in seg.parts]  # doctest: +SKIP
(5, [0.55, 0.11, 0.11, 0.11, 0.11])
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from partgrasp import _core
from partgrasp._validation import frozen
from partgrasp.body import merge_body as _merge_body
from partgrasp.boundaries import refine_boundaries as _refine
from partgrasp.boundaries import edge_faces, vertex_labels_from_faces
from partgrasp.errors import InvalidInputError
from partgrasp.geodesic import integral_geodesic
from partgrasp.limbs import extend_limbs as _extend_limbs
from partgrasp.limbs import hold_limbs as _hold_limbs
from partgrasp.mesh import Mesh, simplify, validate

__all__ = ["PartEdgeInfo", "PartInfo", "ReebGraphInfo", "Segmentation", "segment"]

_cr = _core.reeb

#: Relative spread (max − min) / mean of μ below which the surface has no centre and no
#: extremities (a sphere): normalising such a μ would turn sampling noise into fake parts, so the
#: object is one part. Measured spreads: sphere ≈ 0.5–1.5 % (sampling noise), an elongated
#: ellipsoid 3:1 ≈ 60 %, every SHREC'07 model > 20 %.
FLAT_MU_SPREAD = 0.03


@dataclass(frozen=True)
class PartInfo:
    """One part and the attributes recognition uses.

    Attributes
    ----------
    id : int
        Index of the part (parts are sorted by decreasing area).
    area, relative_area : float
        Surface area, and its share of the whole surface.
    mu_range : (2,) float
        Range of μ over the part.
    centroid : (3,) float
        Area-weighted centroid.
    principal_axis : (3,) float
        First PCA axis of the part's surface.
    extents : (3,) float
        Extent along the three PCA axes, largest first.
    elongation : float
        extents[0] / extents[1] (1 for a blob, large for a leg or a handle).
    n_vertices, n_faces : int
        Vertices and faces labelled with this part.
    """

    id: int
    area: float
    relative_area: float
    mu_range: tuple[float, float]
    centroid: tuple[float, float, float]
    principal_axis: tuple[float, float, float]
    extents: tuple[float, float, float]
    elongation: float
    n_vertices: int
    n_faces: int


@dataclass(frozen=True)
class PartEdgeInfo:
    """Adjacency of two parts; ``junctions`` > 1 means the two parts close a loop."""

    a: int
    b: int
    junctions: int
    boundary_length: float


@dataclass(frozen=True)
class ReebGraphInfo:
    """The full Reeb graph (before the merge filter).

    Attributes
    ----------
    levels : int
    node_level : (k,) int64
    node_mu : (k, 2) float64
        μ range of each node.
    node_area : (k,) float64
    node_centroid : (k, 3) float64
    edges : (e, 2) int64
        (lower, upper) node pairs of neighbouring levels.
    edge_length : (e,) float64
        Length of the isoline each edge stands for.
    vertex_node : (n,) int64
    face_node : (m,) int64
    node_part : (k,) int64
        The part each node was merged into.
    """

    levels: int
    node_level: np.ndarray
    node_mu: np.ndarray
    node_area: np.ndarray
    node_centroid: np.ndarray
    edges: np.ndarray
    edge_length: np.ndarray
    vertex_node: np.ndarray
    face_node: np.ndarray
    node_part: np.ndarray

    @property
    def n_nodes(self) -> int:
        """Number of Reeb nodes."""
        return int(self.node_level.shape[0])


@dataclass(frozen=True)
class Segmentation:
    """Result of :func:`segment`.

    Attributes
    ----------
    mesh : Mesh
        The segmented (input) mesh.
    mu : (n,) float64
        The normalised integral geodesic function on the input's vertices.
    vertex_labels : (n,) int64
        Part of each vertex.
    face_labels : (m,) int64
        Part holding the largest share of each face.
    parts : tuple of PartInfo
    part_edges : tuple of PartEdgeInfo
    reeb : ReebGraphInfo
    timings : dict of str to float
        Wall-clock seconds per stage: validate, decimate, mu, transfer, reeb, merge, limbs, refine,
        output, total.
    cpu_timings : dict of str to float
        The same stages in CPU seconds of the calling process (``time.process_time``): the
        one-core cost, which a busy machine does not inflate the way it inflates wall time.
    params : dict
        Every parameter used (for reports and reproducibility).
    """

    mesh: Mesh
    mu: np.ndarray
    vertex_labels: np.ndarray
    face_labels: np.ndarray
    parts: tuple[PartInfo, ...]
    part_edges: tuple[PartEdgeInfo, ...]
    reeb: ReebGraphInfo
    timings: dict[str, float] = field(default_factory=dict)
    params: dict[str, Any] = field(default_factory=dict)
    cpu_timings: dict[str, float] = field(default_factory=dict)

    @property
    def n_parts(self) -> int:
        """Number of parts."""
        return len(self.parts)

    def adjacency(self) -> np.ndarray:
        """(k, k) int64 symmetric matrix of junction counts between parts (0 = not adjacent)."""
        a = np.zeros((self.n_parts, self.n_parts), dtype=np.int64)
        for e in self.part_edges:
            a[e.a, e.b] = a[e.b, e.a] = e.junctions
        return a

    @property
    def cycle_rank(self) -> int:
        """Independent loops of the part graph (Σ junctions − parts + 1); 1 for a cup."""
        return sum(e.junctions for e in self.part_edges) - self.n_parts + 1

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (labels included as lists)."""
        return {
            "source": self.mesh.source,
            "n_vertices": self.mesh.n_vertices,
            "n_faces": self.mesh.n_faces,
            "n_parts": self.n_parts,
            "cycle_rank": self.cycle_rank,
            "parts": [
                {
                    "id": p.id,
                    "area": p.area,
                    "relative_area": p.relative_area,
                    "mu_range": list(p.mu_range),
                    "centroid": list(p.centroid),
                    "principal_axis": list(p.principal_axis),
                    "extents": list(p.extents),
                    "elongation": p.elongation,
                    "n_vertices": p.n_vertices,
                    "n_faces": p.n_faces,
                }
                for p in self.parts
            ],
            "part_edges": [
                {"a": e.a, "b": e.b, "junctions": e.junctions, "boundary_length": e.boundary_length}
                for e in self.part_edges
            ],
            "reeb": {
                "levels": self.reeb.levels,
                "n_nodes": self.reeb.n_nodes,
                "n_edges": int(self.reeb.edges.shape[0]),
            },
            "timings": dict(self.timings),
            "cpu_timings": dict(self.cpu_timings),
            "params": dict(self.params),
            "face_labels": self.face_labels.tolist(),
            "vertex_labels": self.vertex_labels.tolist(),
        }


class _Clock:
    """Wall and CPU seconds per stage (CPU: ``time.process_time``, the one-core cost)."""

    def __init__(self) -> None:
        self.wall: dict[str, float] = {}
        self.cpu: dict[str, float] = {}
        self._t0 = (time.perf_counter(), time.process_time())
        self._t = self._t0

    def lap(self, stage: str) -> None:
        now = (time.perf_counter(), time.process_time())
        self.wall[stage] = now[0] - self._t[0]
        self.cpu[stage] = now[1] - self._t[1]
        self._t = now

    def total(self) -> None:
        now = (time.perf_counter(), time.process_time())
        self.wall["total"] = now[0] - self._t0[0]
        self.cpu["total"] = now[1] - self._t0[1]


def _transfer(source: np.ndarray, values: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Carry a smooth per-vertex function from one vertex set to another (IDW of 4 nearest)."""
    k = min(4, len(source))
    dist, idx = cKDTree(source).query(target, k=k)
    if k == 1:
        return values[idx]
    # Weights 1/d² (with an exact hit taking everything) keep the map smooth and local.
    w = 1.0 / np.maximum(dist, 1e-12) ** 2
    exact = dist[:, 0] <= 1e-15
    w[exact] = 0.0
    w[exact, 0] = 1.0
    return (w * values[idx]).sum(axis=1) / w.sum(axis=1)


def _relabelled(mesh: Mesh, mu: np.ndarray, face_labels: np.ndarray, vertex_labels: np.ndarray,
                node_part: np.ndarray, parts: tuple[PartInfo, ...],
                edges: tuple[PartEdgeInfo, ...]) -> tuple[Any, ...]:
    """Parts and part edges of refined labels, ids again by decreasing area.

    The refinement keeps every part and the part graph, so junction counts carry over; the
    attributes are recomputed from whole faces (the C++ filter uses the isoline-split pieces,
    which no longer match the refined boundary), and boundary lengths from the mesh edges now
    separating the parts.
    """
    v, f = mesh.vertices, mesh.faces
    n_parts = int(max(face_labels.max(), vertex_labels.max(), node_part.max())) + 1
    face_area = mesh.face_areas()
    area = np.bincount(face_labels, weights=face_area, minlength=n_parts)
    order = np.lexsort((np.arange(n_parts), -area))  # decreasing area, ties by old id
    rank = np.empty(n_parts, dtype=np.int64)
    rank[order] = np.arange(n_parts)
    face_labels, vertex_labels, node_part = rank[face_labels], rank[vertex_labels], rank[node_part]
    area = area[order]
    total = float(area.sum())
    centre = v[f].mean(axis=1)
    mu_face_min, mu_face_max = mu[f].min(axis=1), mu[f].max(axis=1)
    old_parts = parts
    parts = []
    for i in range(n_parts):
        mine = face_labels == i
        if not mine.any():  # a sliver part that holds no face's majority keeps its attributes
            old = old_parts[int(order[i])]
            parts.append(PartInfo(**{**old.__dict__, "id": i,
                                     "n_vertices": int((vertex_labels == i).sum())}))
            continue
        w = face_area[mine]
        c = centre[mine]
        centroid = (w[:, None] * c).sum(axis=0) / max(float(w.sum()), 1e-300)
        d = c - centroid
        cov = (w[:, None, None] * d[:, :, None] * d[:, None, :]).sum(axis=0)
        _, vecs = np.linalg.eigh(cov)
        axes = vecs[:, ::-1]
        samples = np.vstack([c, v[vertex_labels == i]])
        proj = samples @ axes
        extents = proj.max(axis=0) - proj.min(axis=0) if len(samples) else np.zeros(3)
        parts.append(PartInfo(
            id=i, area=float(area[i]), relative_area=float(area[i] / total) if total else 0.0,
            mu_range=(float(mu_face_min[mine].min()), float(mu_face_max[mine].max())),
            centroid=tuple(float(x) for x in centroid),
            principal_axis=tuple(float(x) for x in axes[:, 0]),
            extents=tuple(float(x) for x in extents),
            elongation=float(extents[0] / max(extents[1], 1e-12)),
            n_vertices=int((vertex_labels == i).sum()), n_faces=int(mine.sum())))
    # Boundary length per pair, from the mesh edges between faces of different parts.
    fa, fb, ev = edge_faces(f)
    la, lb = face_labels[fa], face_labels[fb]
    cut = la != lb
    length = np.linalg.norm(v[ev[:, 0]] - v[ev[:, 1]], axis=1)
    lo, hi = np.minimum(la, lb)[cut], np.maximum(la, lb)[cut]
    between: dict[tuple[int, int], float] = {}
    for a, b, ln in zip(lo.tolist(), hi.tolist(), length[cut].tolist()):
        between[(a, b)] = between.get((a, b), 0.0) + ln
    new_edges = []
    for e in edges:
        a, b = sorted((int(rank[e.a]), int(rank[e.b])))
        new_edges.append(PartEdgeInfo(a, b, e.junctions, between.get((a, b), 0.0)))
    new_edges.sort(key=lambda e: (e.a, e.b))
    return face_labels, vertex_labels, node_part, tuple(parts), tuple(new_edges)


def _node_relabelled(mesh: Mesh, mu: np.ndarray, graph: Any, node_part: np.ndarray,
                     old_node_part: np.ndarray,
                     edges: tuple[PartEdgeInfo, ...]) -> tuple[Any, ...]:
    """Labels, parts and part edges of a new part per Reeb node (``body.merge_body``).

    Face and vertex labels are the node labels of their faces and vertices, as the filter's
    are. A part edge has one junction per Reeb edge between its parts, less the loop crossings
    the filter counted once (carried over from the old pair both parts come from, where each
    new part comes from one old part).
    """
    ids, node_part = np.unique(node_part, return_inverse=True)
    face_labels = node_part[np.asarray(graph.face_node, dtype=np.int64)]
    vertex_labels = node_part[np.asarray(graph.vertex_node, dtype=np.int64)]
    n_parts = len(ids)

    def reeb_edges_between(labels: np.ndarray) -> dict[tuple[int, int], int]:
        count: dict[tuple[int, int], int] = {}
        for e in graph.edges:
            a, b = int(labels[e.lower]), int(labels[e.upper])
            if a != b:
                key = (min(a, b), max(a, b))
                count[key] = count.get(key, 0) + 1
        return count

    count = reeb_edges_between(node_part)
    old_count = reeb_edges_between(np.asarray(old_node_part))
    origin: dict[int, set[int]] = {}
    for new, old in zip(node_part.tolist(), np.asarray(old_node_part).tolist()):
        origin.setdefault(new, set()).add(old)
    single = {new: next(iter(olds)) for new, olds in origin.items() if len(olds) == 1}
    inverse = {old: new for new, old in single.items()}
    for e in edges:
        deficit = old_count.get((e.a, e.b), 0) - e.junctions
        if deficit and e.a in inverse and e.b in inverse:
            key = tuple(sorted((inverse[e.a], inverse[e.b])))
            if key in count:
                count[key] -= deficit
    new_edges = tuple(PartEdgeInfo(a, b, n, 0.0) for (a, b), n in sorted(count.items()))
    zero = PartInfo(id=0, area=0.0, relative_area=0.0, mu_range=(0.0, 0.0),
                    centroid=(0.0, 0.0, 0.0), principal_axis=(1.0, 0.0, 0.0),
                    extents=(0.0, 0.0, 0.0), elongation=1.0, n_vertices=0, n_faces=0)
    return _relabelled(mesh, mu, face_labels, vertex_labels, node_part,
                       tuple(zero for _ in range(n_parts)), new_edges)


def segment(
    mesh: Mesh,
    *,
    levels: int = 24,
    n_bases: int = 32,
    analysis_vertices: int = 30000,
    geodesic: str = "fast_marching_idt",
    heat_max_edge_ratio: float = 0.0,
    sampling: str = "farthest_point",
    min_part_area: float = 0.01,
    dominance_ratio: float = 2.0,
    concavity_threshold: float = 0.4,
    concavity_window: int = 3,
    concavity_along_levels: bool = False,
    concavity_radius: float = 0.08,
    thin_wall_share: float = 0.5,
    thin_wall_thickness: float = 0.06,
    merge_starts_part: bool = False,
    concavity_to_narrowest: bool = False,
    concavity_girth_exponent: float = 1.0,
    merge_follows_continuations: bool = True,
    flat_merge_keeps_tips_apart: bool = True,
    tip_persistence: float = 0.34,
    splits_count_absorbed: bool = False,
    narrowing_ratio: float = 2.0,
    narrowing_elongation: bool = True,
    merge_one_level_parts: bool = True,
    thin_wall_bridge_thickness: float = 0.1,
    resolve_loop_crossings: bool = True,
    junction_test: str = "cut",
    refine_boundaries: bool = True,
    refine_band_width: float = 1.5,
    refine_convex_eta: float = 0.03,
    merge_body: bool = True,
    extend_limbs: bool = True,
    limb_flare: float = 1.0,
    limb_hold: bool | None = None,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> Segmentation:
    """Segment a closed mesh into parts (paper §III).

    Parameters
    ----------
    mesh : Mesh
        Closed, oriented, single-component 2-manifold (checked; repair it first otherwise).
    levels : int
        Quantisation levels L of μ for the Reeb graph.
    n_bases : int
        Base vertices of the integral geodesic function.
    analysis_vertices : int
        Meshes above this many vertices get μ on a copy decimated to it (0: never decimate).
        Decimation costs accuracy and exact pose invariance of μ (measured: mean |Δμ| 3.5–5 %
        between two poses of a built-in object decimated to 3,000 vertices, against 0.15–0.3 %
        undecimated), so the default decimates only large meshes.
    geodesic : {"fast_marching_idt", "fast_marching", "heat", "dijkstra"}
        Geodesic distance method; fast marching on the intrinsic Delaunay triangulation by
        default (session 11; see :mod:`partgrasp.geodesic`): its μ is within 2% of the μ of
        exact polyhedral geodesics on all 100 SHREC'07 dev models as shipped and on the 10K
        set (benchmarks/bench_mu_accuracy.py; bearing 344 0.40%). ``"fast_marching"`` on the
        input triangulation (the default of sessions 8-10) misses 2% on bearing 344 (6.55%,
        2.25% at 10K vertices). The iDT is the default with ``junction_test="cut"``: the
        isoline test's thresholds had profited from fast marching's error (built-in table 8 and
        chair 4 lost their parts with the iDT's μ and equally with the exact μ; session 10,
        benchmarks/bench_seg_exact_mu.py). The switch waited on experiment 2's robot horse,
        whose tail stayed in its body (see ``narrowing_elongation``). With session 8's filter,
        fast marching / heat: built-in objects 56 / 56 of 60, SHREC'07 dev 1−RI 0.1726 /
        0.1817, per-class check 18 / 18 of 25.
    heat_max_edge_ratio : float
        With the heat method: split edges longer than this many mean edge lengths before the
        heat flow (:class:`partgrasp.geodesic.HeatGeodesicSolver`; 0, the default, does not).
        2 makes μ far more accurate on meshes with long edges (SHREC'07 cup 21: max relative
        error 18% -> 2.2%) but, with the filter's thresholds chosen on the unsplit μ, scored
        worse on the SHREC'07 development set (1−RI 0.2045 -> 0.2083: human 4's legs and cups
        22 and 24), so it is off by default.
    sampling : {"farthest_point", "area_uniform"}
        How base vertices are spread.
    min_part_area : float
        Parts below this share of the area are merged into a neighbour.
    dominance_ratio : float
        Girth ratio above which a branch continues the part it leaves.
    concavity_threshold : float
        Junctions with less concave crease along them (mean radians per unit of junction length
        over ``concavity_window`` levels on each side) are merged; 0 keeps every junction.
    concavity_window : int
        Levels on each side of a junction searched for a crease.
    concavity_along_levels : bool
        Count a crease only in proportion to how well it follows the level sets.
    concavity_radius : float
        When > 0 (the default), attribute each crease to a junction isoline within this
        fraction of the bounding-box diagonal (the nearest, scaled by girth: see
        ``concavity_girth_exponent``); 0 uses the level window instead. On the
        SHREC'07 development set (95 models) 0.08 gave 1−RI 0.204 / GCE 0.174 / LCE 0.121 /
        CD 0.293 against 0.220 / 0.182 / 0.127 / 0.299 for the window (chosen among 6 variants
        on that same set: the figures are tuned, not held out).
    thin_wall_share : float
        Adjacent parts at least this share of whose area lies across a thin wall from the other
        (within ``thin_wall_thickness``, through the material, normals opposed) are merged: the
        inside and outside of a cup or vase, which μ's level sets split at the rim. 0 disables.
    thin_wall_thickness : float
        Thickest wall the rule considers, as a fraction of the bounding-box diagonal.
    merge_starts_part : bool
        Where comparable branches merge again (a loop closing: the far attachment of a handle),
        start a new part instead of joining them all; junctions without a crease are then erased
        by the concavity criterion, those with one (handle meets body) kept. Off by default: with
        ``concavity_to_narrowest`` it keeps the expected parts of 46 of the 60 built-in objects
        (seeds 0-9 of six objects) against 41, but fails the SHREC human property test.
    concavity_to_narrowest : bool
        Give each concave crease to the narrowest junction within ``concavity_radius`` (the
        protrusion whose base it rings) rather than the nearest one. Off by default: it
        sends a waist's crease to a thin leg beside it (SHREC'07 ants 81-85, octopus 121-122).
    concavity_girth_exponent : float
        Give each crease edge to the junction isoline point minimising d · girth^α (d its
        distance, girth the junction's isoline length, α this exponent; 0 is the nearest
        junction). With 1, the default, the crease ringing a table leg's base goes to the leg's
        own junction although the wide isoline across the top passes nearer to part of it, so
        the leg is not merged into the top as creaseless and the top's isoline is not kept as a
        crease (SHREC'07 table 141: two legs were in the top's halves, and the top was in three
        pieces). Side by side on cached μ (heat / fast marching): built-in objects 48 -> 50 /
        52 -> 52 of 60, dev 1−RI 0.2041 -> 0.1993 / 0.2077 -> 0.1966, SHREC'07 per-class
        check 16 -> 17 / 11 -> 13 of 25 (README, segmentation).
    merge_follows_continuations : bool
        At a merge, join only the lower branches the node continues (their only upper neighbour,
        or the dominant one by ``dominance_ratio``: the test a node with one lower neighbour
        passes). The thin region where a cup's handle rejoins the body then follows the handle
        instead of fusing handle and body (cup seed 0 with fast-marching μ).
    flat_merge_keeps_tips_apart : bool
        The concavity criterion never merges two parts that both hold a tip (a maximum of μ of
        at least ``tip_persistence``: the end of a protrusion), so a part keeps at most one end
        (a chain of the Reeb graph, Berretti et al. 2009). Without it the built-in human's legs
        (fast-marching μ; heat's too on seeds 2, 4, 6) fuse: their hip creases lie along the
        isoline above the crotch, not along the legs' own junctions, so both legs are merged
        into the crotch region one after the other. Only maxima whose part survived the
        small-part merges count.
    tip_persistence : float
        Least persistence of a tip, as a fraction of μ's range: the drop of μ from the maximum to
        the level where its branch joins one with a higher maximum (elder rule of persistent
        homology on the Reeb graph). On the built-in objects' tuning seeds 0-4 every protrusion
        end (leg, arm, tail, jaw, head, chair back) has 9-22 of 24 levels and every other maximum
        (a table top's corners, a chair seat's, a cup handle's on its loop) 1-7, so 0.34 (more
        than 8 levels) separates them; 0 counted every maximum, and a table top's corners then
        kept its halves apart (dev 1−RI 0.2176 instead of 0.2045).
    splits_count_absorbed : bool
        Once a small part is absorbed, the split that separated it from its sibling branch
        still separates that sibling (the absorbed branch counts in the split test). Without
        it, absorbing a table top's corner cap made the leg beside it a continuation of the top
        (SHREC'07 table 145 with fast-marching μ lost a leg; built-in tables 1, 5, 7 with heat).
        Off by default: whether such a cap forms depends on μ's fine detail, so the built-in
        table's leg boundaries then moved between a pose and its rotated, scaled copy (area
        agreement 0.92 against 0.99 without it).
    narrowing_ratio : float
        A node that continues the part below it starts a part of its own when the isoline
        below its lower neighbour is at least this many times longer than the one between
        them: an abrupt narrowing of the level set is a part boundary even where the number of
        level-set components does not change (a leg leaving a table top's edge once the corner
        cap beside it was absorbed, a fourleg's tail leaving the rump). It reads isoline lengths
        only, so unlike ``splits_count_absorbed`` it does not depend on whether a tiny sibling
        formed. Only where the branch above spans at least ``tip_persistence`` of the levels
        (a protrusion begins), so a rounded end or a chair back's knob (SHREC'07 chair 101)
        stays in its part. 0 disables; 2 (the default) is ``dominance_ratio``'s value, not
        tuned. Side by side on cached μ with the girth-scaled creases (heat / fast marching):
        built-in objects 50 -> 56 / 52 -> 56 of 60 (held-out seeds 5-9: 24 -> 28 / 26 -> 28),
        dev 1−RI 0.1993 -> 0.1940 / 0.1966 -> 0.1898, SHREC'07 per-class check 17 -> 17 /
        13 -> 14.
    narrowing_elongation : bool
        The narrowing rule also applies where the branch above spans fewer than
        ``tip_persistence`` of the levels but is longer (the path through its Reeb nodes'
        centroids) than the diameter of the isoline where it narrows (its length / π). Levels
        are fractions of μ's range, so a short limb beside long ones spans few of them:
        experiment 2's robot horse (fourleg seed 3, legs 0.08) has 6 of 24 levels above its
        tail's narrowing and lost the tail to its body (both μ, both junction tests); a
        rounded end or a knob, about as long as its radius, is not elongated.
    merge_one_level_parts : bool
        A part that is a single Reeb node (one band) between a part below and parts above
        joins the part below. Its lower and upper critical events (a split, then another split
        or a narrowing) lie within one band, closer than the Reeb graph at ``levels`` resolves,
        so they are one event cut in two by where a band boundary fell (Berretti, Del Bimbo,
        Pala 2009: a part is a chain between critical nodes, and a one-band chain has no
        interior). SHREC'07 human 4: its shoulder saddle lies just below a band boundary with
        fast-marching μ and just above it with exact μ, and the 2-3 % one-band pieces left
        there failed 11 of its 12 human segmentations (1 with it off, 12 with it on). Minima
        and tips of one band are left to ``min_part_area``.
    thin_wall_bridge_thickness : float
        When > 0 and no adjacent pair passes the thin-wall test, two parts that are not
        adjacent but have at least ``thin_wall_share`` of their area across a wall thinner than
        this (a fraction of the bounding-box diagonal) from each other are merged together with
        the part between them (adjacent to both; the one sharing the longest boundary with
        them). μ's level sets split a cup's inside from its outside where they leave the rim,
        and where the rim is a rounded lip the band round it is a part of its own, so the two
        sides never touch (SHREC'07 cups 21, 22, 24: the body in three parts). 0 disables. The
        bridge asks more than adjacency (both sides meet one band), so it reads thicker walls
        than ``thin_wall_thickness``: 0.1, because the walls of cups 22 and 24 are 6-10 % of
        their diagonal (share of inside and outside across the wall from each other 0.18 /
        0.02 at 0.06, 0.91 / 0.89 at 0.1, the same at 0.15). Chosen on those cups, so not held
        out. With 0.1 for the adjacent rule too, a fourleg's thin tail (SHREC'07 385) had its
        two pieces merged and recognition then tagged five legs.
    resolve_loop_crossings : bool
        A Reeb node that closes a loop (a lower neighbour in another part over an edge on a
        cycle of the Reeb graph) and starts a branch (an upper neighbour in another part),
        exactly one of each, while its own part passes through it, holds two critical events in
        one band: the split where a handle's second arm leaves the body and the merge where the
        arms meet. At finer quantisation they separate into the split and then the loop's
        closure at the handle's top, where the arms join into one part. So the two branches
        form one part and their two edges count as one junction, in the part graph (the cycle
        rank stays the genus) and in the concavity criterion (crease and length summed). Issue
        3: loops survive. Fires only on a Reeb cycle, so genus-0 shapes are unaffected. Built-in
        cups 4 and 9, whose handle was otherwise merged into the body (the handle's lower arm
        ends at a creaseless ring inside the handle), keep it with 24 levels as at 28.
    junction_test : {"isoline", "cut"}
        Where the concavity criterion (``concavity_threshold``) reads a junction's crease.
        ``"isoline"`` (the default of sessions 5-10): the concave edges within
        ``concavity_radius`` of μ's junction isolines, attributed to the nearest by distance ×
        girth, per unit of the isoline's length. ``"cut"`` (the default since session 11): on
        the minimum cuts
        :func:`partgrasp.boundaries.refine_boundaries` would take from the filter's labels
        (``refine_band_width``, ``refine_convex_eta``; pairs in turn, shortest boundary first),
        taken when the junctions are first judged (after a merge a pair's cut is the union of
        its members'); each concave edge within ``concavity_radius`` counts for the nearest cut
        (distance × the cut's length) of a pair that holds its faces' parts, per unit of the
        length of the curve through the cut edges' midpoints (a cut along mesh edges zigzags);
        a part the cuts leave under ``min_part_area`` is absorbed first. The cut lies on the
        crease wherever μ's level boundary fell, so its score does not move with μ by a quarter
        band: built-in chair 4's seat/back junction scores 0.437 / 0.375 on the isoline with
        fast-marching / iDT μ (threshold 0.4) and 1.571 / 1.571 on the cut. With
        ``geodesic="fast_marching_idt"`` and ``narrowing_elongation``: built-ins 59 / 58 of
        60 (fast marching, isoline), per-class 20 / 20 of 25, dev 1−RI 0.1316 / 0.1363, at 10K
        vertices 0.35 / 0.33 s (README, "Session 11"). A pair whose cut refine_boundaries
        refuses is also read on that cut where it runs along a crease
        (``PartOptions.junction_cut_refused_on_cut``, session 12: built-in fourleg 9's hind leg).
    refine_boundaries : bool
        After the merge filter, move each boundary between two adjacent parts onto a minimum
        cut through a band around it (Katz & Tal 2003, §4; :func:`partgrasp.boundaries.
        refine_boundaries`): μ's iso-contours cross a limb where its level set leaves the body's,
        while the cut follows a concave crease where the band holds one. Labels move only inside
        the band and a pair keeps its old boundary when the cut would disconnect a part or
        change the part graph, so parts, their number and the part graph stay. On by default
        (session 9): on the SHREC'07 development set (95 models) 1−RI / GCE / LCE / CD
        0.1726 / 0.160 / 0.112 / 0.250 -> 0.1403 / 0.107 / 0.070 / 0.213, per-class check
        18 -> 20 of 25 (humans 5/5, fourleg 385 passes), built-in objects 58 -> 58 of 60.
        Band widths 1 / 1.5 / 2 / 3 with η 0.1 gave 1−RI 0.1456 / 0.1424 / 0.1442 / -,
        per-class 19 / 20 / 19 / 18 (chosen on that same set: tuned, not held out).
    refine_band_width : float
        Half-width of the band on each side of a boundary, in boundary radii (the length of the
        mesh edges along it / 2π per loop; a zigzag along mesh edges is longer than the
        isoline), at most half of each part's depth from the boundary.
    refine_convex_eta : float
        Katz & Tal's η for convex edges (concave: 1). A small η leaves a convex fold nearly its
        full capacity, so the cut seeks concave creases (the minima rule, Hoffman & Richards
        1984). With band 1.5, η 0.1 / 0.03 / 0: dev 1−RI 0.1424 / 0.1403 / 0.1404, per-class
        20 / 20 / 19; at 0.1 the cut ran along a box's sharp convex edges around a rounded
        recess (SHREC'07 mech 322, 323: 1−RI +0.12; their mean angular distance is tiny, so a
        convex right angle at η 0.1 was still 20 times it).
    merge_body : bool
        After the merge filter, where μ's minimum is a belt round an elongated trunk (its part
        meets exactly two parts, each a chain carrying at least two limbs of its own), join the
        two chains to the minimum's part unless the junction is a narrowing or a sibling branch
        dominates there, after cutting off each chain's head at the base of a neck
        (:func:`partgrasp.body.merge_body`). The filter leaves such a trunk in three pieces
        wherever creases ring it on both sides of the minimum (shoulders and hips): SHREC'07
        fourlegs 381-384, whose body people draw as one part. Fires on none of the 60 built-in
        objects (their trunks are ellipsoids, one part already); on the SHREC'07 dev set on
        fourlegs 381-384, human 5 and vase 361. On by default since session 12, with
        ``limb_hold`` following it and the tagging's mirror pairs (README, ``partgrasp.body``):
        per-class check 20 -> 21 of 25 (cat 384 passes), dev 1−RI 0.1326 -> 0.129; the
        recognition benchmark's kernel ridge, nested + axial, 98.0 -> 96.0 % on 20 classes
        (airplane 61, bust 305, whose graphs it does not change) and 97.3 % on 15 either way.
    extend_limbs : bool
        Before the refinement, move each limb's boundary (a leaf part's, one loop) up to where
        the limb flares into its parent (:func:`partgrasp.limbs.extend_limbs`): the filter cuts
        a limb that meets the body obliquely well down its length (the SHREC'07 fourlegs kept
        their hooves, human arms ended below the shoulder), further than the refinement's band
        reaches. Parts and the part graph stay. On by default (session 10): SHREC'07 dev 1−RI /
        GCE / LCE / CD 0.1403 / 0.107 / 0.070 / 0.213 -> 0.1363 / 0.103 / 0.068 / 0.204,
        per-class 20 -> 20 of 25; better on humans, hands, pliers, birds, fourlegs, ants,
        armadillos and airplanes, slightly worse on fish, busts and teddies. ``limb_flare`` 1
        was the first value run, not chosen among others.
    limb_flare : float
        A limb ends at the first ring, beyond its boundary, whose length grows faster than
        ``limb_flare`` · π per unit distance (1: the surface turned 30° from the limb's axis).
    limb_hold : bool or None
        After the refinement, give each limb the limb step carried up onto its flare (its
        boundary loop 1.3 times longer or more) the faces the refinement moved back to its
        parent (:func:`partgrasp.limbs.hold_limbs`): the refinement's band, 1.5 radii of that
        wide loop, reaches back down the limb to its narrowest girth (a knee, a hock), where the
        cut lands because it is short. The cut may still carry the boundary further up. No
        effect without ``extend_limbs`` and ``refine_boundaries``. ``None`` (the default):
        as ``merge_body``, measured with it (session 12; README, ``hold_limbs``): with the
        trunk one part, SHREC'07 cat 384's and horse 385's legs keep their thighs (the per-class
        check's fourlegs 1/5 -> 2/5). With ``merge_body=False`` it would change the
        recognition's tagging of SHREC'07 horse 382 and pig 383 (their head tagged a fifth leg;
        tests/python/test_recognition.py).
    seed : int
        Seed of every random choice (area-uniform sampling).
    progress : callable, optional
        Called with a short message as each stage starts.

    Returns
    -------
    Segmentation

    Raises
    ------
    GeometryError
        The mesh is open, non-manifold, has several components, degenerate faces, ...
    InvalidInputError
        A parameter is out of range.
    """
    if not isinstance(mesh, Mesh):
        raise InvalidInputError(f"segment: expected a partgrasp Mesh, got {type(mesh).__name__}")
    for name, value, lo in (("levels", levels, 1), ("n_bases", n_bases, 1),
                            ("analysis_vertices", analysis_vertices, 0)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
            raise InvalidInputError(f"segment: {name} must be an integer >= {lo}, got {value!r}")
    if 0 < analysis_vertices < 4:
        raise InvalidInputError("segment: analysis_vertices must be 0 or at least 4")
    if junction_test not in ("isoline", "cut"):
        raise InvalidInputError(
            f"segment: junction_test must be 'isoline' or 'cut', got {junction_test!r}")
    say = progress or (lambda _msg: None)
    clock = _Clock()

    say("validate")
    validate(mesh).raise_if_invalid()
    clock.lap("validate")

    work = mesh
    if analysis_vertices and mesh.n_vertices > analysis_vertices:
        say(f"decimate {mesh.n_vertices} -> {analysis_vertices} vertices")
        work = simplify(mesh, vertices=analysis_vertices).mesh
    clock.lap("decimate")

    say(f"integral geodesic ({n_bases} bases, {geodesic})")
    ig = integral_geodesic(work, n_bases=n_bases, sampling=sampling, method=geodesic, seed=seed,
                           heat_max_edge_ratio=heat_max_edge_ratio)
    clock.lap("mu")

    raw = ig.mu_raw
    spread = float((raw.max() - raw.min()) / max(raw.mean(), 1e-300))
    flat = spread < FLAT_MU_SPREAD
    if work is mesh:
        mu = np.array(ig.mu, dtype=np.float64)
    else:
        mu = _transfer(work.vertices, np.asarray(ig.mu), mesh.vertices)
    if flat:
        mu = np.zeros(mesh.n_vertices)
    else:
        mu = (mu - mu.min()) / (mu.max() - mu.min())
    clock.lap("transfer")

    say(f"Reeb graph at {levels} levels")
    graph = _cr.build_reeb_graph(mesh.vertices, mesh.faces, mu, int(levels))
    clock.lap("reeb")

    say("merge filter")
    opts = _cr.PartOptions()
    opts.min_part_area = float(min_part_area)
    opts.dominance_ratio = float(dominance_ratio)
    opts.concavity_threshold = float(concavity_threshold)
    opts.concavity_window = int(concavity_window)
    opts.concavity_along_levels = bool(concavity_along_levels)
    opts.concavity_radius = float(concavity_radius)
    opts.thin_wall_share = float(thin_wall_share)
    opts.thin_wall_thickness = float(thin_wall_thickness)
    opts.merge_starts_part = bool(merge_starts_part)
    opts.concavity_to_narrowest = bool(concavity_to_narrowest)
    opts.concavity_girth_exponent = float(concavity_girth_exponent)
    opts.merge_follows_continuations = bool(merge_follows_continuations)
    opts.flat_merge_keeps_tips_apart = bool(flat_merge_keeps_tips_apart)
    opts.tip_persistence = float(tip_persistence)
    opts.splits_count_absorbed = bool(splits_count_absorbed)
    opts.narrowing_ratio = float(narrowing_ratio)
    opts.narrowing_elongation = bool(narrowing_elongation)
    opts.merge_one_level_parts = bool(merge_one_level_parts)
    opts.thin_wall_bridge_thickness = float(thin_wall_bridge_thickness)
    opts.resolve_loop_crossings = bool(resolve_loop_crossings)
    if junction_test == "cut":
        # Session 11 (README): the cuts in turn, shortest first, taken once when the junctions
        # are first judged (a merge unites its members' cuts); creases to the nearest cut within
        # their own parts, per unit of the cut's curve length; parts the cuts leave under
        # min_part_area absorbed.
        opts.junction_cut_band_width = float(refine_band_width)
        opts.junction_cut_convex_eta = float(refine_convex_eta)
        opts.junction_cut_attribute = True
        opts.junction_cut_sequential = True
        opts.junction_cut_own_part = True
        opts.junction_cut_curve_length = True
        opts.junction_cut_small_parts = True
        opts.junction_cut_once = True
    seg = _cr.segment_parts(mesh.vertices, mesh.faces, graph, opts)
    clock.lap("merge")

    face_labels = np.asarray(seg.face_part, dtype=np.int64)
    vertex_labels = np.asarray(seg.vertex_part, dtype=np.int64)
    node_part = np.asarray(seg.node_part, dtype=np.int64)
    n_faces = np.bincount(face_labels, minlength=len(seg.parts))
    n_verts = np.bincount(vertex_labels, minlength=len(seg.parts))
    parts = tuple(
        PartInfo(
            id=i,
            area=float(p.area),
            relative_area=float(p.relative_area),
            mu_range=(float(p.f_min), float(p.f_max)),
            centroid=tuple(float(x) for x in p.centroid),
            principal_axis=tuple(float(x) for x in p.principal_axis),
            extents=tuple(float(x) for x in p.extents),
            elongation=float(p.extents[0] / max(p.extents[1], 1e-12)),
            n_vertices=int(n_verts[i]),
            n_faces=int(n_faces[i]),
        )
        for i, p in enumerate(seg.parts)
    )
    edges = tuple(
        PartEdgeInfo(int(e.a), int(e.b), int(e.junctions), float(e.boundary_length))
        for e in seg.edges
    )
    # The Reeb graph's node and edge arrays, for the body step and the result.
    nodes = graph.nodes
    node_level = frozen([n.level for n in nodes], np.int64)
    node_mu = frozen([(n.f_min, n.f_max) for n in nodes], np.float64).reshape(-1, 2)
    node_area = frozen([n.area for n in nodes], np.float64)
    reeb_edges = frozen([(e.lower, e.upper) for e in graph.edges], np.int64).reshape(-1, 2)
    edge_length = frozen([e.boundary_length for e in graph.edges], np.float64)
    body_log: list[str] = []
    if merge_body and len(parts) > 2:
        say("body")
        body = _merge_body(
            node_level, node_mu[:, 0], node_area, reeb_edges, edge_length,
            node_part, narrowing_ratio=float(narrowing_ratio),
            dominance_ratio=float(dominance_ratio), min_part_area=float(min_part_area))
        body_log = body.log
        if body.merged:
            face_labels, vertex_labels, node_part, parts, edges = _node_relabelled(
                mesh, mu, graph, body.node_part, node_part, edges)
    clock.lap("body")
    merged_labels = face_labels
    limb_log: list[str] = []
    limb_faces = 0
    limbs = None
    hold = bool(merge_body) if limb_hold is None else bool(limb_hold)
    if extend_limbs and len(parts) > 2:
        say("limb boundaries")
        limbs = _extend_limbs(mesh.vertices, mesh.faces, face_labels, mu, flare=float(limb_flare),
                              min_part_area=float(min_part_area))
        limb_log, limb_faces = limbs.log, limbs.moved_faces
        face_labels = limbs.face_labels
    clock.lap("limbs")
    refine_log: list[str] = []
    moved_faces = 0
    if refine_boundaries and len(parts) > 1:
        say("boundary refinement (minimum cut)")
        refined = _refine(mesh.vertices, mesh.faces, face_labels,
                          band_width=float(refine_band_width), convex_eta=float(refine_convex_eta))
        refine_log, moved_faces = refined.log, refined.moved_faces
        face_labels = refined.face_labels
        if hold and limbs is not None and limbs.extended:
            face_labels, hold_log = _hold_limbs(mesh.faces, limbs, face_labels)
            limb_log = limb_log + hold_log
    if limb_faces or moved_faces:
        # Both steps keep every part and the part graph (they refuse any move that would not),
        # so only the attributes and the boundary lengths are recomputed.
        changed = face_labels != merged_labels
        vertex_labels = vertex_labels_from_faces(mesh.faces, face_labels, vertex_labels, changed)
        face_labels, vertex_labels, node_part, parts, edges = _relabelled(
            mesh, mu, face_labels, vertex_labels, node_part, parts, edges)
    clock.lap("refine")
    reeb = ReebGraphInfo(
        levels=int(graph.levels),
        node_level=node_level,
        node_mu=node_mu,
        node_area=node_area,
        node_centroid=frozen([n.centroid for n in nodes], np.float64).reshape(-1, 3),
        edges=reeb_edges,
        edge_length=edge_length,
        vertex_node=frozen(graph.vertex_node, np.int64),
        face_node=frozen(graph.face_node, np.int64),
        node_part=frozen(node_part, np.int64),
    )
    clock.lap("output")
    clock.total()
    params = {
        "levels": int(levels), "n_bases": int(n_bases), "analysis_vertices": int(analysis_vertices),
        "analysis_vertices_used": work.n_vertices, "geodesic": geodesic,
        "heat_max_edge_ratio": float(heat_max_edge_ratio), "sampling": sampling,
        "min_part_area": float(min_part_area), "dominance_ratio": float(dominance_ratio),
        "concavity_threshold": float(concavity_threshold), "concavity_window": int(concavity_window),
        "concavity_along_levels": bool(concavity_along_levels),
        "concavity_radius": float(concavity_radius),
        "merged_flat_junctions": int(seg.merged_flat_junctions),
        "thin_wall_share": float(thin_wall_share),
        "thin_wall_thickness": float(thin_wall_thickness),
        "merged_thin_walls": int(seg.merged_thin_walls),
        "merge_starts_part": bool(merge_starts_part),
        "concavity_to_narrowest": bool(concavity_to_narrowest),
        "concavity_girth_exponent": float(concavity_girth_exponent),
        "merge_follows_continuations": bool(merge_follows_continuations),
        "flat_merge_keeps_tips_apart": bool(flat_merge_keeps_tips_apart),
        "tip_persistence": float(tip_persistence),
        "splits_count_absorbed": bool(splits_count_absorbed),
        "narrowing_ratio": float(narrowing_ratio),
        "narrowing_elongation": bool(narrowing_elongation),
        "merge_one_level_parts": bool(merge_one_level_parts),
        "thin_wall_bridge_thickness": float(thin_wall_bridge_thickness),
        "resolve_loop_crossings": bool(resolve_loop_crossings),
        "junction_test": junction_test,
        "refine_boundaries": bool(refine_boundaries),
        "refine_band_width": float(refine_band_width),
        "refine_convex_eta": float(refine_convex_eta),
        "refined_faces": int(moved_faces), "refine_log": list(refine_log),
        "merge_body": bool(merge_body), "body_log": list(body_log),
        "extend_limbs": bool(extend_limbs), "limb_flare": float(limb_flare),
        "limb_hold": bool(hold),
        "limb_faces": int(limb_faces), "limb_log": list(limb_log),
        "seed": int(seed), "mu_spread": spread, "flat_mu": flat,
        "merged_small_parts": int(seg.merged_small_parts),
        "merge_log": [str(line) for line in seg.merge_log],
    }
    return Segmentation(
        mesh=mesh,
        mu=frozen(mu, np.float64),
        vertex_labels=frozen(vertex_labels, np.int64),
        face_labels=frozen(face_labels, np.int64),
        parts=parts,
        part_edges=edges,
        reeb=reeb,
        timings=clock.wall,
        params=params,
        cpu_timings=clock.cpu,
    )
