"""Limb boundaries moved up to where the limb flares into the part it hangs from.

The merge filter cuts a limb where μ's level set leaves the body's (paper §III). Where the limb
meets the body obliquely -- a cow's or a pig's leg, a human's arm, a plier's handle -- that level
lies well down the limb: the body's own end (a rump, a shoulder) reaches the same μ, so the leg's
level set joins it late, and the SHREC'07 fourlegs kept only their hooves as legs. The boundary
refinement (:mod:`partgrasp.boundaries`) moves a boundary only inside a band about one radius
wide, not the length of a thigh.

:func:`extend_limbs` measures the limb instead of μ. For a leaf part L of the part graph (one
neighbour P, one boundary loop) it grows geodesic rings from L's tip (its vertex farthest from the boundary) and
records the length p(s) of the ring at distance s. Along a limb p is its girth and changes slowly;
where the surface turns out onto the body the ring runs out over it and p grows like a circle's
circumference on a plane (dp/ds = 2π). The limb ends at the first ring beyond its current
boundary where dp/ds exceeds ``flare`` · π -- the surface turned more than 30° away from the limb
(a cone of half-angle α has dp/ds = 2π sin α) at the default 1 -- and takes the faces of P inside
that ring. The move is refused (the old boundary kept) when

- a ring beyond the boundary is shorter than ``narrowing`` times the longest ring before it
  (from half-way along L on): L is a bulge such as a head whose boundary already sits at its
  neck, and going on would run down the neck;
- P is smaller than L, or L would take more than ``max_take`` of P's area (P is then a piece of
  L or its continuation, not a body), or leave P below ``min_part_area`` of the whole (the merge
  filter's smallest part).

A ring whose faces would border a third part or cut P in two is not taken (the part graph must
not change): the limb then ends at the last ring before the flare that does neither.

Rings come from Dijkstra on the mesh's edges (a graph metric, a few per cent longer than the
geodesic, the same for every ring, so slopes are comparable), limited to a few limb lengths.
Measured on the SHREC'07 development set (README, ``partgrasp.limbs``): 1−RI 0.1403 → 0.1362 and
CD 0.2135 → 0.2037 over 95 models, the per-class check unchanged (20 / 25).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra

from partgrasp.boundaries import edge_faces

__all__ = ["LimbExtension", "extend_limbs", "isoline_lengths"]

#: Smoothing window (rings) of p(s) before its slope is taken: one ring is one mean edge length
#: apart, and a single ring's length jitters with the triangles it crosses.
_SMOOTH = 3
#: The search from a limb's tip stops at this many times the straight distance to the far side
#: of its boundary: the flare lies within a limb length or two beyond it.
_REACH = 4.0


@dataclass(frozen=True)
class LimbExtension:
    """What :func:`extend_limbs` did.

    Attributes
    ----------
    face_labels : (m,) int64
        Per-face labels with every extended limb's new faces.
    moved_faces : int
        Faces whose label changed.
    log : list of str
        One line per leaf part: extended (ring distance before → after, share of the parent
        taken) or kept (why).
    """

    face_labels: np.ndarray
    moved_faces: int
    log: list[str] = field(default_factory=list)


def isoline_lengths(vertices: np.ndarray, faces: np.ndarray, values: np.ndarray, step: float,
                    n_levels: int) -> np.ndarray:
    """Length of the iso-line ``values == k * step`` for k = 1 … n_levels.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        The faces to sum over (any subset of a mesh's faces).
    values : (n,) float
        A per-vertex function, linear on each face; faces with a non-finite value are skipped.
    step : float
        Spacing of the levels.
    n_levels : int

    Returns
    -------
    (n_levels,) float
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    d = np.asarray(values, dtype=np.float64)
    out = np.zeros(n_levels + 1)
    if len(f) == 0 or n_levels <= 0:
        return out[1:]
    f = f[np.isfinite(d[f]).all(axis=1)]
    order = np.argsort(d[f], axis=1)
    fs = np.take_along_axis(f, order, axis=1)
    a, b, c = (d[fs[:, i]] for i in range(3))
    pa, pb, pc = (v[fs[:, i]] for i in range(3))
    # A face crosses only the few levels between its smallest and largest value, so the sum runs
    # over (face, crossed level) pairs, not over every level of every face.
    k0 = np.floor(a / step).astype(np.int64) + 1
    span = int(np.ceil(float(((c - a) / step).max()))) + 1 if len(f) else 0
    for j in range(span):
        k = k0 + j
        s = k * step
        ok = (s > a) & (s < c) & (k <= n_levels)
        if not ok.any():
            continue
        s, a_, b_, c_ = s[ok], a[ok], b[ok], c[ok]
        A, B, C = pa[ok], pb[ok], pc[ok]
        # One end on the long edge a–c, the other on a–b below b's value, on b–c above it.
        p1 = A + ((s - a_) / (c_ - a_))[:, None] * (C - A)
        low = s < b_
        t = np.where(low, (s - a_) / np.where(b_ > a_, b_ - a_, 1.0),
                     (s - b_) / np.where(c_ > b_, c_ - b_, 1.0))
        start = np.where(low[:, None], A, B)
        end = np.where(low[:, None], B, C)
        p2 = start + t[:, None] * (end - start)
        np.add.at(out, k[ok], np.linalg.norm(p1 - p2, axis=1))
    return out[1:]


def extend_limbs(vertices: np.ndarray, faces: np.ndarray, face_labels: np.ndarray,
                 mu: np.ndarray, *, flare: float = 1.0, narrowing: float = 0.9,
                 max_take: float = 0.5, min_part_area: float = 0.01) -> LimbExtension:
    """Move each limb's boundary up to where it flares into its parent (module docstring).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        A closed 2-manifold.
    face_labels : (m,) int
        Part label per face (the merge filter's).
    mu : (n,) float
        The integral geodesic function; it breaks ties between a limb's candidate tips.
    flare : float
        The limb ends where its ring grows faster than ``flare`` · π per unit distance.
    narrowing : float
        A ring shorter than this share of the longest ring before it, beyond the boundary,
        keeps the boundary (the limb is a bulge on a neck).
    max_take : float
        Largest share of the parent's area a limb may take.
    min_part_area : float
        Share of the whole area the parent keeps at least (the merge filter's smallest part).

    Returns
    -------
    LimbExtension
    """
    if not flare > 0:
        raise ValueError(f"extend_limbs: flare must be > 0, got {flare}")
    if not 0 < narrowing <= 1:
        raise ValueError(f"extend_limbs: narrowing must be in (0, 1], got {narrowing}")
    if not 0 < max_take <= 1:
        raise ValueError(f"extend_limbs: max_take must be in (0, 1], got {max_take}")
    if not 0 <= min_part_area < 1:
        raise ValueError(f"extend_limbs: min_part_area must be in [0, 1), got {min_part_area}")
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    mu = np.asarray(mu, dtype=np.float64)
    labels = np.array(face_labels, dtype=np.int64, copy=True)
    original = labels.copy()
    n, m = len(v), len(f)
    fa, fb, ev = edge_faces(f)
    elen = np.linalg.norm(v[ev[:, 0]] - v[ev[:, 1]], axis=1)
    step = float(elen.mean())
    graph = sp.coo_matrix((elen, (ev[:, 0], ev[:, 1])), shape=(n, n)).tocsr()
    e = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    area = 0.5 * np.linalg.norm(e, axis=1)
    log: list[str] = []

    def neighbours() -> dict[int, set[int]]:
        la, lb = labels[fa], labels[fb]
        cut = la != lb
        out: dict[int, set[int]] = {}
        for x, y in set(zip(la[cut].tolist(), lb[cut].tolist())):
            out.setdefault(x, set()).add(y)
        return out

    def n_components(mask: np.ndarray) -> int:
        keep = mask[fa] & mask[fb]
        g = sp.coo_matrix((np.ones(int(keep.sum())), (fa[keep], fb[keep])), shape=(m, m))
        _, comp = connected_components(g, directed=False)
        return len(np.unique(comp[mask]))

    for leaf in sorted(neighbours()):
        nbrs = neighbours()
        if len(nbrs.get(leaf, ())) != 1:
            continue
        parent = next(iter(nbrs[leaf]))
        if len(nbrs[parent]) == 1:
            continue  # two parts: neither is a limb of the other
        parent_area = float(area[labels == parent].sum())
        if parent_area < float(area[labels == leaf].sum()):
            # A limb grows into a body; a parent smaller than the limb is a piece of the same
            # limb (a chair leg the filter cut in two), which the step must not eat away.
            log.append(f"limb {leaf} of {parent}: kept (its parent is smaller than it)")
            continue
        on_cut = ((labels[fa] == leaf) & (labels[fb] == parent)) | (
            (labels[fa] == parent) & (labels[fb] == leaf))
        ring = ev[on_cut]
        g = sp.coo_matrix((np.ones(len(ring)), (ring[:, 0], ring[:, 1])), shape=(n, n))
        _, comp = connected_components(g, directed=False)
        boundary = np.unique(ring)
        if len(np.unique(comp[boundary])) != 1:
            log.append(f"limb {leaf} of {parent}: kept (meets it in more than one loop)")
            continue
        # The tip: the limb's vertex farthest from its boundary (through the limb), so rings
        # start at the centre of a flat end (a table leg's foot, where μ is level) and not at
        # a point on its rim; ties go to the larger μ.
        own = np.unique(f[labels == leaf])
        sub = graph[own][:, own]
        depth = dijkstra(sub, directed=False,
                         indices=np.flatnonzero(np.isin(own, boundary)), min_only=True)
        far = np.flatnonzero(depth >= depth[np.isfinite(depth)].max() * (1 - 1e-9))
        tip = int(own[far[np.argmax(mu[own[far]])]])
        reach = float(np.linalg.norm(v[boundary] - v[tip], axis=1).max())
        d = dijkstra(graph, directed=False, indices=tip, limit=_REACH * reach)
        s_lo = float(d[boundary].min())
        finite = np.isfinite(d)
        n_levels = int(float(d[finite].max()) / step)
        levels = step * np.arange(1, n_levels + 1)
        p = isoline_lengths(v, f[np.isfinite(d[f]).all(axis=1)], d, step, n_levels)
        ps = np.convolve(p, np.ones(_SMOOTH) / _SMOOTH, mode="same")
        slope = np.gradient(ps, step) if len(ps) > 1 else np.zeros_like(ps)
        flares = np.flatnonzero((levels > s_lo) & (slope > flare * np.pi))
        if len(flares) == 0:
            log.append(f"limb {leaf} of {parent}: kept (no flare within reach)")
            continue
        s_end = float(levels[flares[0]] - step)
        if s_end <= s_lo:
            log.append(f"limb {leaf} of {parent}: kept (flares at its boundary)")
            continue
        # Rings of the limb's outer half count too: a head ends in a neck narrower than itself.
        span = (levels > 0.5 * s_lo) & (levels <= s_end)
        beyond = levels[span] > s_lo
        if (ps[span] < narrowing * np.maximum.accumulate(ps[span]))[beyond].any():
            log.append(f"limb {leaf} of {parent}: kept (narrows beyond its boundary)")
            continue
        face_d = d[f].max(axis=1)
        total_area = float(area.sum())
        # The limb ends at the flare, or at the last ring before it whose faces neither border a
        # third part nor cut the parent in two (the part graph must not change): one ring less
        # at a time, a limb whose flare crosses into a neighbouring body piece stops short of it.
        outcome = "kept (no face of it inside the flare ring)"
        while s_end > s_lo:
            take = (labels == parent) & (face_d <= s_end)
            share = float(area[take].sum()) / parent_area
            if share > max_take:
                outcome = f"kept (would take {share:.0%} of it)"
                break
            if parent_area - float(area[take].sum()) < min_part_area * total_area:
                outcome = "kept (would leave it smaller than a part)"
                break
            trial = labels.copy()
            trial[take] = leaf
            # Only faces the limb reaches through its own.
            grown = trial == leaf
            keep = grown[fa] & grown[fb]
            gg = sp.coo_matrix((np.ones(int(keep.sum())), (fa[keep], fb[keep])), shape=(m, m))
            _, comp = connected_components(gg, directed=False)
            attached = np.isin(comp, np.unique(comp[labels == leaf]))
            trial[take & ~attached] = parent
            take &= attached
            tl, tr = trial[fa], trial[fb]
            touched = ((tl == leaf) & (tr != leaf) & (tr != parent)) | (
                (tr == leaf) & (tl != leaf) & (tl != parent))
            if not take.any():
                break
            if touched.any() or n_components(trial == parent) != 1:
                outcome = "kept (every ring to the flare touches another part or splits it)"
                s_end -= step
                continue
            labels = trial
            outcome = (f"ring {s_lo:.3g} -> {s_end:.3g}, {int(take.sum())} faces "
                       f"({share:.1%} of it)")
            break
        log.append(f"limb {leaf} of {parent}: {outcome}")
    return LimbExtension(labels, int((labels != original).sum()), log)
