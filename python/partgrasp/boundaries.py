"""Part boundaries refined by a minimum cut in a fuzzy band (Katz & Tal 2003, §4).

The merge filter's parts are unions of Reeb nodes, so every boundary is a μ iso-contour: where a
thick limb's level set separates from the body's, which for a thigh lies well down the leg, not
at the concave crease a person cuts along. Katz & Tal ("Hierarchical mesh decomposition using
fuzzy clustering and cuts", SIGGRAPH 2003, §4) find the exact boundary between two parts by a
minimum cut through a fuzzy region between them. :func:`refine_boundaries` does that for each
pair (A, B) of adjacent parts:

1. the band: faces of A and of B within a geodesic width of their current boundary (distances
   between face centroids across the dual graph), the width a multiple of the boundary's radius
   (its length / 2π per junction: the girth of the protrusion it rings) and at most half of each
   part's own depth from the boundary, so both parts keep faces outside the band;
2. a minimum s-t cut on the band's dual graph (faces = nodes, mesh edges = arcs), with every
   face of A outside the band contracted into the source and every face of B outside it into
   the sink. The capacity of an arc is Katz & Tal's, times the edge's length:
   ``length / (1 + ang_dist / mean ang_dist)``, ``ang_dist = η (1 − cos α)`` with α the
   dihedral angle between the face normals, η = 1 on concave edges and ``convex_eta`` (0.03)
   on convex ones (mean over the whole mesh). The cut follows a concave crease where the band holds one
   and is short otherwise;
3. faces on the sink side are B's, the rest of the band A's. The new labels are kept only if
   neither part becomes disconnected and the boundaries of A and B with every part keep their
   number of loops (so the part graph, junctions included, is unchanged); otherwise the pair
   keeps its old boundary.

The refinement runs in C++ (``partgrasp._core.reeb.refine_boundaries``, Boykov & Kolmogorov's
maximum flow); :func:`_refine_boundaries_py`, the numpy + scipy original, is kept as its
reference: the C++ computes every float the way numpy does, so the integer capacities, the band
and the cut (the residual reachability from the source after a maximum flow: the minimal minimum
cut, the same for every maximum flow) are the same, and so are the labels and the log.

Labels move only inside a band and only between its two parts, so the number of parts and their
identities never change. Pairs are refined one after the other (in order of their part ids), each
on the labels the previous ones left. The default band, 1.5 boundary radii, was chosen on the
SHREC'07 development set among 1, 1.5, 2 and 3, and η 0.03 among 0.1, 0.03 and 0 (README,
``partgrasp.boundaries``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components, dijkstra, maximum_flow

from partgrasp._core import reeb as _core_reeb

__all__ = ["BoundaryRefinement", "DualGraph", "dual_graph", "edge_faces", "refine_boundaries",
           "vertex_labels_from_faces"]

#: Largest integer capacity of one arc: ``maximum_flow`` takes int32 capacities, and a cut
#: crosses at most a few thousand arcs, so the flow stays far below 2³¹ with 4 decimal digits
#: of resolution on a capacity.
_CAP_SCALE = 10_000


@dataclass(frozen=True)
class DualGraph:
    """Interior edges of a closed mesh as arcs between their two faces.

    Attributes
    ----------
    face_a, face_b : (e,) int64
        The two faces of each edge.
    edge_v : (e, 2) int64
        The edge's vertices.
    length : (e,) float64
        Edge length.
    centroid_dist : (e,) float64
        Distance between the two face centroids (the dual arc's length).
    ang_dist : (e,) float64
        Katz & Tal's angular distance η (1 − cos α).
    """

    face_a: np.ndarray
    face_b: np.ndarray
    edge_v: np.ndarray
    length: np.ndarray
    centroid_dist: np.ndarray
    ang_dist: np.ndarray


@dataclass(frozen=True)
class BoundaryRefinement:
    """What :func:`refine_boundaries` did.

    Attributes
    ----------
    face_labels : (m,) int64
        The refined per-face labels.
    moved_faces : int
        Faces whose label changed.
    log : list of str
        One line per adjacent pair: refined (faces moved, cut cost before → after) or kept (why).
    """

    face_labels: np.ndarray
    moved_faces: int
    log: list[str] = field(default_factory=list)


def edge_faces(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two faces (e,), (e,) and the vertices (e, 2) of every edge of a closed 2-manifold,
    edges in order of their sorted vertex pair."""
    f = np.asarray(faces, dtype=np.int64)
    key = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    code = key[:, 0] * (int(key.max()) + 1) + key[:, 1]
    order = np.argsort(code)
    code = code[order]
    # A closed 2-manifold lists every edge twice, consecutively once sorted.
    first = np.flatnonzero(code[:-1] == code[1:])
    return order[first] // 3, order[first + 1] // 3, key[order[first]]


def dual_graph(vertices: np.ndarray, faces: np.ndarray, *, convex_eta: float = 0.03) -> DualGraph:
    """The dual graph of a closed, oriented mesh with Katz & Tal's angular distances.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        Consistently oriented (outward normals), every edge shared by exactly two faces.
    convex_eta : float
        η of convex edges (concave ones have η = 1): a convex fold is not a part boundary
        (the minima rule; Katz & Tal 2003 take η small, 0.1-0.2). 0.03, because at 0.1 the
        sharp convex edges of a box, where the mean angular distance is tiny, were still cheap
        enough to carry the cut (SHREC'07 mech 322, 323).

    Returns
    -------
    DualGraph
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    fa, fb, ev = edge_faces(f)
    p0, p1, p2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    normal = np.cross(p1 - p0, p2 - p0)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    centroid = (p0 + p1 + p2) / 3.0
    cos_a = np.clip(np.einsum("ij,ij->i", normal[fa], normal[fb]), -1.0, 1.0)
    # Concave where the second face's centroid lies on the outer side of the first one's plane.
    concave = np.einsum("ij,ij->i", centroid[fb] - centroid[fa], normal[fa]) > 0
    eta = np.where(concave, 1.0, float(convex_eta))
    return DualGraph(
        face_a=fa, face_b=fb, edge_v=ev,
        length=np.linalg.norm(v[ev[:, 0]] - v[ev[:, 1]], axis=1),
        centroid_dist=np.linalg.norm(centroid[fa] - centroid[fb], axis=1),
        ang_dist=eta * (1.0 - cos_a),
    )


def vertex_labels_from_faces(faces: np.ndarray, face_labels: np.ndarray, old_vertex_labels:
                             np.ndarray, changed_faces: np.ndarray) -> np.ndarray:
    """Vertex labels consistent with refined face labels.

    A vertex of a face whose label changed keeps its label if one of its faces still has it;
    otherwise it takes the label most of its faces have. Other vertices are not touched, so
    where nothing moved the labels are the Reeb graph's exact ones.
    """
    f = np.asarray(faces, dtype=np.int64)
    labels = np.array(old_vertex_labels, dtype=np.int64, copy=True)
    touched = np.unique(f[np.asarray(changed_faces, dtype=bool)])
    if touched.size == 0:
        return labels
    n_labels = int(max(labels.max(), face_labels.max())) + 1
    rows = f.reshape(-1)
    cols = np.repeat(np.asarray(face_labels, dtype=np.int64), 3)
    count = sp.csr_matrix((np.ones(len(rows)), (rows, cols)),
                          shape=(len(labels), n_labels))[touched].toarray()
    keep = count[np.arange(len(touched)), labels[touched]] > 0
    labels[touched[~keep]] = np.argmax(count[~keep], axis=1)
    return labels


def _pair_loops(la: np.ndarray, lb: np.ndarray, edge_v: np.ndarray, a: int, b: int
                ) -> dict[tuple[int, int], int]:
    """Boundary loops (connected sets of boundary edges) of every pair touching part a or b.

    ``la``, ``lb`` are the labels of the two faces of each edge in ``edge_v``, which must hold
    every edge with a face in a or b.
    """
    cross = (la != lb) & ((la == a) | (la == b) | (lb == a) | (lb == b))
    lo, hi = np.minimum(la[cross], lb[cross]), np.maximum(la[cross], lb[cross])
    ev = edge_v[cross]
    out: dict[tuple[int, int], int] = {}
    for p, q in set(zip(lo.tolist(), hi.tolist())):
        e = ev[(lo == p) & (hi == q)]
        used, inv = np.unique(e.reshape(-1), return_inverse=True)
        inv = inv.reshape(-1, 2)
        g = sp.coo_matrix((np.ones(len(e)), (inv[:, 0], inv[:, 1])), shape=(len(used),) * 2)
        out[(p, q)] = connected_components(g, directed=False)[0]
    return out


def _components(ia: np.ndarray, ib: np.ndarray, lab: np.ndarray, a: int, b: int
                ) -> tuple[int, int]:
    """Connected components of parts a and b over local dual arcs (ia, ib), labels ``lab``."""
    keep = lab[ia] == lab[ib]
    g = sp.coo_matrix((np.ones(int(keep.sum())), (ia[keep], ib[keep])), shape=(len(lab),) * 2)
    comp = connected_components(g, directed=False)[1]
    return len(np.unique(comp[lab == a])), len(np.unique(comp[lab == b]))


def refine_boundaries(vertices: np.ndarray, faces: np.ndarray, face_labels: np.ndarray, *,
                      band_width: float = 1.5, convex_eta: float = 0.03,
                      max_band_share: float = 0.5) -> BoundaryRefinement:
    """Move each boundary between two adjacent parts onto a minimum cut in a band around it.

    The work is done in C++ (``partgrasp._core.reeb.refine_boundaries``, Boykov & Kolmogorov's
    maximum flow);
    :func:`_refine_boundaries_py` is the reference it reproduces: the same labels, moved-face
    counts and log lines (tests/python/test_boundaries.py).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        A closed, oriented mesh.
    face_labels : (m,) int
        Part per face (0 .. P−1).
    band_width : float
        Geodesic half-width of the band on each side of the boundary, in units of the
        boundary's radius (length / 2π per loop). 0 returns the labels unchanged.
    convex_eta : float
        η of convex edges in the angular distance (see :func:`dual_graph`).
    max_band_share : float
        The band reaches at most this share of a part's depth (largest distance from the
        boundary), so that each side keeps faces outside the band, i.e. a terminal.

    Returns
    -------
    BoundaryRefinement

    Raises
    ------
    ValueError
        On arrays of the wrong shape, labels not one per face or negative, indices out of range.
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    labels = np.ascontiguousarray(face_labels, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"refine_boundaries: vertices must be (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"refine_boundaries: faces must be (m, 3), got {f.shape}")
    if labels.ndim != 1:
        raise ValueError(f"refine_boundaries: face_labels must be (m,), got {labels.shape}")
    out = _core_reeb.refine_boundaries(v, f, labels, band_width=float(band_width),
                                       convex_eta=float(convex_eta),
                                       max_band_share=float(max_band_share))
    return BoundaryRefinement(np.asarray(out.face_labels, dtype=np.int64).reshape(-1),
                              int(out.moved_faces), list(out.log))


def _refine_boundaries_py(vertices: np.ndarray, faces: np.ndarray, face_labels: np.ndarray, *,
                          band_width: float = 1.5, convex_eta: float = 0.03,
                          max_band_share: float = 0.5) -> BoundaryRefinement:
    """The Python (numpy + scipy ``maximum_flow``) implementation of :func:`refine_boundaries`,
    kept as the reference the C++ one is tested against; parameters and result as there."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    labels = np.array(face_labels, dtype=np.int64, copy=True)
    m = len(f)
    log: list[str] = []
    if band_width <= 0 or m == 0 or labels.max() == labels.min():
        return BoundaryRefinement(labels, 0, log)
    g = dual_graph(v, f, convex_eta=convex_eta)
    mean_ang = float(g.ang_dist.mean())
    cap = g.length / (1.0 + g.ang_dist / max(mean_ang, 1e-300))
    cap_scale = _CAP_SCALE / max(float(cap.max()), 1e-300)
    start = labels.copy()
    la, lb = start[g.face_a], start[g.face_b]
    pairs = sorted(set(zip(np.minimum(la, lb)[la != lb].tolist(),
                           np.maximum(la, lb)[la != lb].tolist())))
    for a, b in pairs:
        # Everything below reads only the edges with a face in A or B.
        ab_face = (labels == a) | (labels == b)
        touch = np.flatnonzero(ab_face[g.face_a] | ab_face[g.face_b])
        fa, fb = g.face_a[touch], g.face_b[touch]
        la, lb = labels[fa], labels[fb]
        inner = ab_face[fa] & ab_face[fb]
        boundary = inner & (la != lb)
        if not boundary.any():
            log.append(f"parts {a}-{b}: kept (no longer adjacent)")
            continue
        edge_v = g.edge_v[touch]
        before_loops = _pair_loops(la, lb, edge_v, a, b)
        n_loops = before_loops.get((a, b), 1)
        radius = float(g.length[touch][boundary].sum()) / (2.0 * np.pi * n_loops)
        width = band_width * radius
        # Geodesic distance from the boundary within A ∪ B, along the dual graph.
        faces_ab = np.flatnonzero(ab_face)
        local = np.full(m, -1)
        local[faces_ab] = np.arange(len(faces_ab))
        ia, ib = local[fa[inner]], local[fb[inner]]
        w = g.centroid_dist[touch][inner]
        n_ab = len(faces_ab)
        dual = sp.csr_matrix((np.r_[w, w], (np.r_[ia, ib], np.r_[ib, ia])), shape=(n_ab, n_ab))
        seeds = np.unique(np.r_[local[fa[boundary]], local[fb[boundary]]])
        dist = dijkstra(dual, directed=False, indices=seeds, min_only=True,
                        limit=width / max_band_share)
        lab_ab = labels[faces_ab]
        band = np.zeros(n_ab, dtype=bool)
        for part in (a, b):
            mine = lab_ab == part
            d = dist[mine]
            depth = np.inf if np.isinf(d).any() else float(d.max())
            band[mine] = d <= min(width, max_band_share * depth)
        # Nodes: band faces 0..k-1, source k, sink k+1. Arcs: dual edges with both ends in the
        # band, and those from a band face to a face of A (B) outside it, onto the source (sink).
        k = int(band.sum())
        node = np.full(n_ab, -1)
        node[band] = np.arange(k)
        src, snk = k, k + 1
        na = np.where(band[ia], node[ia], np.where(lab_ab[ia] == a, src, snk))
        nb = np.where(band[ib], node[ib], np.where(lab_ab[ib] == a, src, snk))
        c = np.maximum(np.rint(cap[touch][inner] * cap_scale), 1).astype(np.int32)
        use = band[ia] | band[ib]
        na, nb, c = na[use], nb[use], c[use]
        if not ((na == snk) | (nb == snk)).any() or not ((na == src) | (nb == src)).any():
            log.append(f"parts {a}-{b}: kept (a side has no terminal)")
            continue
        cap_m = sp.csr_matrix((np.r_[c, c], (np.r_[na, nb], np.r_[nb, na])), shape=(k + 2,) * 2)
        cap_m.sum_duplicates()
        cap_m.data = cap_m.data.astype(np.int32)
        flow = maximum_flow(cap_m, src, snk)
        residual = cap_m - flow.flow
        residual.data[residual.data < 0] = 0
        residual.eliminate_zeros()
        reach = breadth_first_order(residual, src, directed=True, return_predecessors=False)
        source_side = np.zeros(k + 2, dtype=bool)
        source_side[reach] = True
        new_lab = lab_ab.copy()
        new_lab[band] = np.where(source_side[:k], a, b)
        moved = int((new_lab != lab_ab).sum())
        old_cut = int(c[(lab_ab[ia[use]] != lab_ab[ib[use]])].sum())
        if moved == 0:
            log.append(f"parts {a}-{b}: unchanged (cut {old_cut})")
            continue
        before = _components(ia, ib, lab_ab, a, b)
        after = _components(ia, ib, new_lab, a, b)
        if after[0] > before[0] or after[1] > before[1]:
            log.append(f"parts {a}-{b}: kept (the cut would disconnect a part)")
            continue
        trial = labels.copy()
        trial[faces_ab] = new_lab
        if _pair_loops(trial[fa], trial[fb], edge_v, a, b) != before_loops:
            log.append(f"parts {a}-{b}: kept (the cut would change the part graph)")
            continue
        labels = trial
        log.append(f"parts {a}-{b}: {moved} faces moved, cut {old_cut} -> {int(flow.flow_value)}")
    return BoundaryRefinement(labels, int((labels != start).sum()), log)
