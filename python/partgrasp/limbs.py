"""Limb boundaries moved up to where the limb flares into the part it hangs from.

The merge filter cuts a limb where μ's level set leaves the body's (paper §III). Where the limb
meets the body obliquely -- a cow's or a pig's leg, a human's arm, a plier's handle -- that level
lies well down the limb: the body's own end (a rump, a shoulder) reaches the same μ, so the leg's
level set joins it late, and the SHREC'07 fourlegs kept only their hooves as legs. The boundary
refinement (:mod:`partgrasp.boundaries`) moves a boundary only inside a band about one radius
wide, not the length of a thigh.

:func:`extend_limbs` measures the limb instead of μ. For a leaf part L of the part graph (one
neighbour P, one boundary loop) it grows geodesic rings from L's tip (its vertex farthest from
the boundary) and records the length p(s) of the ring at distance s. Along a limb p is its girth
and changes slowly; where the surface turns out onto the body the ring runs out over it and p
grows like a circle's circumference on a plane (dp/ds = 2π). The limb ends at the first ring beyond its current
boundary where dp/ds exceeds ``flare`` · π -- the surface turned more than 30° away from the limb
(a cone of half-angle α has dp/ds = 2π sin α) at the default 1 -- and takes the faces of P inside
the last ring before it. L keeps its boundary when

- a ring beyond the boundary is shorter than ``narrowing`` times the longest ring before it
  (from half-way along L on): L is a bulge such as a head whose boundary already sits at its
  neck, and going on would run down the neck;
- P is smaller than L (by the merge filter's areas): P is then a piece of the same limb;

- the ring holds more than ``max_take`` of P: P is then the limb's continuation, not a body.

Over all its limbs together P keeps at least ``1 − max_take`` of the area the merge filter gave
it, and ``min_part_area`` of the whole; a ring whose faces would take more, border a third part
or cut P into more pieces is not taken (the part graph must not change), and the limb ends at
the last ring before the flare that does none of these.

Rings come from Dijkstra on the mesh's edges: a graph metric, longer than the geodesic (13 % on
a flat grid of right triangles, where the threshold is then nearer 32° than 30°) but the same
for every ring, so slopes compare; the search stops at four times the straight distance from the
tip to the far side of the boundary. Part ids in the log are the merge filter's (``segment``
re-sorts parts by area afterwards).

Measured on the SHREC'07 development set (README, ``partgrasp.limbs``): 1−RI 0.1403 → 0.1363 and
CD 0.2135 → 0.2038 over 95 models, the per-class check unchanged (20 / 25).

:func:`hold_limbs` runs after the boundary refinement (``segment(limb_hold=...)``): a limb the
step carried up onto its flare keeps what the step gave it, since the refinement's band, as wide
as the flare ring, otherwise reaches back down to the knee and cuts there (session 12).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra

from partgrasp.boundaries import _pair_loops, edge_faces

__all__ = ["LimbExtension", "extend_limbs", "hold_limbs", "isoline_lengths"]

#: Smoothing window (rings) of p(s) before its slope is taken: one ring is one mean edge length
#: apart, and a single ring's length jitters with the triangles it crosses.
_SMOOTH = 3
#: The search from a limb's tip stops at this many times the straight distance to the far side
#: of its boundary. A limb the filter cut near its end (a hoof, the foot of a leg cut at a third
#: of its length) has its flare three limb stubs or more beyond the boundary; 2 was as good on
#: the SHREC'07 dev models a review checked, and 40 % cheaper, but misses those.
_REACH = 4.0
#: The first run of rings reaches this many times the boundary's far side from the tip.
_FIRST_RUN = 2.5
#: :func:`hold_limbs` holds a limb whose boundary loop the step made at least this many times
#: longer. Chosen on the SHREC'07 dev set (tuned, not held out) in the gap between the longest
#: ratio of a limb the hold made worse or left alone (1.29, hand 184 +0.011 1−RI; fish 222 1.28)
#: and the shortest of the fourlegs' legs the refinement cut at the knee (1.35, cow 382's; cat
#: 384's hind leg 1.44): a narrow gap. Holding every extended limb (1) made tables, chairs,
#: fish and birds worse (table 141's top corners, the filter's leaves, 1−RI 0.110 -> 0.168).
_HOLD_WIDENING = 1.3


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
    extended : list of (int, int, float, float)
        Every limb whose boundary moved, for :func:`hold_limbs`: (limb, parent, length of its
        boundary loop before, after).
    """

    face_labels: np.ndarray
    moved_faces: int
    log: list[str] = field(default_factory=list)
    extended: list[tuple[int, int, float, float]] = field(default_factory=list)


def isoline_lengths(vertices: np.ndarray, faces: np.ndarray, values: np.ndarray, step: float,
                    n_levels: int) -> np.ndarray:
    """Length of the iso-line ``values == k * step`` for k = 1 … n_levels.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
        The faces to sum over (any subset of a mesh's faces).
    values : (n,) float
        A per-vertex function, linear on each face; faces with a non-finite value are skipped,
        and levels at or below 0 are not counted.
    step : float
        Spacing of the levels (> 0).
    n_levels : int

    Returns
    -------
    (n_levels,) float
    """
    if not step > 0:
        raise ValueError(f"isoline_lengths: step must be > 0, got {step}")
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    d = np.asarray(values, dtype=np.float64)
    out = np.zeros(n_levels + 1)
    if len(f) == 0 or n_levels <= 0:
        return out[1:]
    f = f[np.isfinite(d[f]).all(axis=1)]
    f = f[d[f].min(axis=1) < n_levels * step]  # faces wholly above the last level cross none
    order = np.argsort(d[f], axis=1)
    fs = np.take_along_axis(f, order, axis=1)
    a, b, c = (d[fs[:, i]] for i in range(3))
    # A face crosses only the few levels between its smallest and largest value, so the sum runs
    # over (face, crossed level) pairs, not over every level of every face: face i takes levels
    # k0[i] … k0[i] + count[i] - 1, then the exact test below drops the ends that miss.
    k0 = np.floor(a / step).astype(np.int64) + 1
    count = np.floor(c / step).astype(np.int64) - k0 + 2
    count = np.clip(count, 0, None)
    face = np.repeat(np.arange(len(fs)), count)
    first = np.cumsum(count) - count
    k = k0[face] + (np.arange(len(face)) - first[face])
    s = k * step
    a_, b_, c_ = a[face], b[face], c[face]
    # Half-open (a, c]: a level running along a mesh edge counts once, in the face below it.
    ok = (s > a_) & (s <= c_) & (k >= 1) & (k <= n_levels)
    face, k, s, a_, b_, c_ = face[ok], k[ok], s[ok], a_[ok], b_[ok], c_[ok]
    A, B, C = (v[fs[face, i]] for i in range(3))
    # One end on the long edge a–c, the other on a–b below b's value, on b–c above it.
    p1 = A + ((s - a_) / (c_ - a_))[:, None] * (C - A)
    low = s < b_
    t = np.where(low, (s - a_) / np.where(b_ > a_, b_ - a_, 1.0),
                 (s - b_) / np.where(c_ > b_, c_ - b_, 1.0))
    start = np.where(low[:, None], A, B)
    end = np.where(low[:, None], B, C)
    p2 = start + t[:, None] * (end - start)
    np.add.at(out, k, np.linalg.norm(p1 - p2, axis=1))
    return out[1:]


def _face_components(fa: np.ndarray, fb: np.ndarray, m: int, mask: np.ndarray) -> np.ndarray:
    """Component id per face of the faces in ``mask`` joined across their shared edges (``fa``,
    ``fb``: the two faces of each mesh edge, :func:`partgrasp.boundaries.edge_faces`)."""
    keep = mask[fa] & mask[fb]
    g = sp.coo_matrix((np.ones(int(keep.sum())), (fa[keep], fb[keep])), shape=(m, m))
    return connected_components(g, directed=False)[1]


def _n_pieces(fa: np.ndarray, fb: np.ndarray, m: int, mask: np.ndarray) -> int:
    """How many edge-connected pieces the faces in ``mask`` form."""
    return len(np.unique(_face_components(fa, fb, m, mask)[mask]))


def _touches_third(tl: np.ndarray, tr: np.ndarray, leaf: int, parent: int) -> bool:
    """Whether ``leaf`` borders a part other than ``parent`` (``tl``, ``tr``: the labels of the
    two faces of each mesh edge)."""
    return bool((((tl == leaf) & (tr != leaf) & (tr != parent))
                 | ((tr == leaf) & (tl != leaf) & (tl != parent))).any())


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


    total_area = float(area.sum())
    original_area = np.bincount(original, weights=area)
    pieces_of: dict[int, int] = {}
    extended: list[tuple[int, int, float, float]] = []
    for leaf in sorted(neighbours()):
        nbrs = neighbours()
        if len(nbrs.get(leaf, ())) != 1:
            continue
        parent = next(iter(nbrs[leaf]))
        if len(nbrs[parent]) == 1:
            continue  # two parts: neither is a limb of the other
        if original_area[parent] < original_area[leaf]:
            # A limb grows into a body; a parent smaller than the limb is a piece of the same
            # limb (a chair leg the filter cut in two), which the step must not eat away. The
            # merge filter's areas decide, so the order the leaves come in does not.
            log.append(f"limb {leaf} of {parent}: kept (its parent is smaller than it)")
            continue
        on_cut = ((labels[fa] == leaf) & (labels[fb] == parent)) | (
            (labels[fa] == parent) & (labels[fb] == leaf))
        boundary = np.unique(ev[on_cut])
        loops = _pair_loops(labels[fa], labels[fb], ev, leaf, parent)
        if loops[(min(leaf, parent), max(leaf, parent))] != 1:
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
        near = np.isfinite(d[f]).all(axis=1)
        n_levels = int(float(d[np.isfinite(d)].max()) / step)
        if n_levels < _SMOOTH:
            log.append(f"limb {leaf} of {parent}: kept (too few rings: edges long against it)")
            continue
        # Most limbs flare within a few boundary depths: the rings up to there first, and all of
        # them only if no flare shows. A ring's smoothed slope reads its neighbours' lengths two
        # rings on, so a flare counts in the short run only that far from its end, where the
        # result is the full run's to the bit.
        d_lo = np.where(near, d[f].min(axis=1), np.inf)
        short = min(n_levels, int(_FIRST_RUN * float(d[boundary].max()) / step) + 1)
        for k_run in ((short, n_levels) if short < n_levels else (n_levels,)):
            p = isoline_lengths(v, f[d_lo <= k_run * step], d, step, k_run)
            levels = step * np.arange(1, k_run + 1)
            ps = np.convolve(p, np.ones(_SMOOTH) / _SMOOTH, mode="same")
            slope = np.gradient(ps, step)
            usable = np.arange(k_run) < (k_run if k_run == n_levels else k_run - _SMOOTH)
            flares = np.flatnonzero((levels > s_lo) & (slope > flare * np.pi) & usable)
            if len(flares):
                break
        if len(flares) == 0:
            log.append(f"limb {leaf} of {parent}: kept (no flare within reach)")
            continue
        k_end = int(flares[0]) - 1  # the last ring before the flare
        if k_end < 0 or levels[k_end] <= s_lo:
            log.append(f"limb {leaf} of {parent}: kept (flares at its boundary)")
            continue
        # Rings of the limb's outer half count too: a head ends in a neck narrower than itself.
        span = (levels > 0.5 * s_lo) & (levels <= levels[k_end])
        beyond = levels[span] > s_lo
        if (ps[span] < narrowing * np.maximum.accumulate(ps[span]))[beyond].any():
            log.append(f"limb {leaf} of {parent}: kept (narrows beyond its boundary)")
            continue
        face_d = np.where(near, d[f].max(axis=1), np.inf)
        # What the parent must keep: half of what the merge filter gave it (over all its limbs
        # together, so no order of the leaves lets two limbs eat it away), and a part's worth.
        keep_area = max((1.0 - max_take) * original_area[parent], min_part_area * total_area)
        # The parent's pieces (the filter's parts need not be connected); a move never adds one,
        # and the count after an accepted move is kept for the parent's next limb.
        if parent not in pieces_of:
            pieces_of[parent] = _n_pieces(fa, fb, m, labels == parent)
        pieces = pieces_of[parent]

        def trial_at(k: int) -> tuple[np.ndarray | None, str, int]:
            """The labels with the limb grown to ring k (or None), why not, and the parent's
            pieces then."""
            take = (labels == parent) & (face_d <= levels[k])
            trial = labels.copy()
            trial[take] = leaf
            # Only faces the limb reaches through its own.
            comp = _face_components(fa, fb, m, trial == leaf)
            attached = np.isin(comp, np.unique(comp[labels == leaf]))
            trial[take & ~attached] = parent
            take &= attached
            if not take.any():
                return None, "no face of it inside the ring", pieces
            if float(area[trial == parent].sum()) < keep_area:
                return None, "would take too much of it", pieces
            if _touches_third(trial[fa], trial[fb], leaf, parent):
                return None, "would touch another part", pieces
            after = _n_pieces(fa, fb, m, trial == parent)
            if after > pieces:
                return None, "would split it", pieces
            return trial, "", after

        # The limb ends at the last ring before the flare or, where that ring's faces would
        # border a third part, split the parent or take too much of it (the part graph must not
        # change), at the last ring before it that does none of these. Taking more only adds
        # faces, so the search halves the rings between the boundary and the flare.
        k_lo = int(np.searchsorted(levels, s_lo, side="right"))  # first ring past the boundary
        whole = (labels == parent) & (face_d <= levels[k_end])
        if float(area[whole].sum()) > max_take * original_area[parent]:
            # The flare ring holds more than max_take of the parent: the parent is the limb's
            # continuation (a bird's wing running into a narrow body), not a body it hangs from.
            log.append(f"limb {leaf} of {parent}: kept (its flare ring holds "
                       f"{float(area[whole].sum()) / original_area[parent]:.0%} of it)")
            continue
        best, why, best_pieces = trial_at(k_end)
        k_best = k_end
        if best is None:
            lo, hi = k_lo, k_end - 1
            k_best = -1
            while lo <= hi:
                mid = (lo + hi) // 2
                t, _, count = trial_at(mid)
                if t is None:
                    hi = mid - 1
                else:
                    best, k_best, best_pieces, lo = t, mid, count, mid + 1
        if best is None:
            log.append(f"limb {leaf} of {parent}: kept ({why} at every ring to the flare)")
            continue
        pieces_of[parent] = best_pieces
        moved = int((best != labels).sum())
        share = float(area[(best == leaf) & (labels == parent)].sum()) / original_area[parent]
        loop_after = float(elen[((best[fa] == leaf) & (best[fb] == parent))
                                | ((best[fa] == parent) & (best[fb] == leaf))].sum())
        extended.append((int(leaf), int(parent), float(elen[on_cut].sum()), loop_after))
        labels = best
        log.append(f"limb {leaf} of {parent}: ring {s_lo:.3g} -> {levels[k_best]:.3g}, "
                   f"{moved} faces ({share:.1%} of it)"
                   + ("" if k_best == k_end else f"; stopped short of the flare ({why})"))
    return LimbExtension(labels, int((labels != original).sum()), log, extended)


def hold_limbs(faces: np.ndarray, extension: LimbExtension, refined_labels: np.ndarray, *,
               widening: float = _HOLD_WIDENING) -> tuple[np.ndarray, list[str]]:
    """Give a limb carried up onto its flare the faces the boundary refinement moved back down.

    The refinement (:mod:`partgrasp.boundaries`) cuts in a band 1.5 boundary radii wide on
    each side of a boundary. Where :func:`extend_limbs` carried a limb's boundary up onto its
    flare -- a thigh, a ham, a shoulder --, that boundary's loop is much longer than the limb
    below it, and so is the band's reach: it runs back down the limb past the limb's narrowest
    girth (a knee, a hock), where the cut, whose cost is a length, lands because the loop
    round the shin is short. On SHREC'07 cat 384 it took back nearly all the step had added to
    a hind leg (4.8 % → 8.1 % → 5.0 % of the area), and people's hind-leg segments (8-13 %)
    then had their majority in our body. Such a limb gets the union of the step's faces and
    the refinement's, so the cut may still carry the boundary further up onto a crease beyond
    the flare ring, not back down the limb. A limb whose union would touch a third part, fall
    into pieces, leave its parent in more pieces or meet it in more than one loop keeps the
    refinement's labels.

    Only limbs whose loop the step made at least ``widening`` times longer are held: where the
    step moved a boundary along a limb of even girth (a table's corner, a chair's leg, a bird's
    wing) the band reaches no narrower girth than the boundary's own, and the refinement's cut
    there is a crease, or a smoothing of the ring, that it should keep (see ``_HOLD_WIDENING``).

    Parameters
    ----------
    faces : (m, 3) int
        The mesh the labels are on (a closed 2-manifold).
    extension : LimbExtension
        What :func:`extend_limbs` did, on the labels the refinement started from.
    refined_labels : (m,) int
        The refinement's labels.
    widening : float
        Least ratio of a limb's boundary loop after the step to before it for the limb to be
        held (> 0; 1 holds every limb the step lengthened the loop of).

    Returns
    -------
    labels : (m,) int64
    log : list of str
        One line per held limb the refinement had shrunk: held (faces given back) or not (why).
    """
    if not widening > 0:
        raise ValueError(f"hold_limbs: widening must be > 0, got {widening}")
    f = np.asarray(faces, dtype=np.int64)
    labels = np.array(refined_labels, dtype=np.int64, copy=True)
    step = np.asarray(extension.face_labels, dtype=np.int64)
    if labels.shape != step.shape:
        raise ValueError(f"hold_limbs: {labels.shape[0]} refined labels for "
                         f"{step.shape[0]} labels of the limb step")
    m = len(f)
    fa, fb, ev = edge_faces(f)
    log: list[str] = []

    for leaf, parent, loop_before, loop_after in extension.extended:
        if loop_after < widening * loop_before:
            continue
        back = (step == leaf) & (labels == parent)
        if not back.any():
            continue
        trial = labels.copy()
        trial[back] = leaf
        tl, tr = trial[fa], trial[fb]
        why = ""
        if _touches_third(tl, tr, leaf, parent):
            why = "would touch another part"
        elif _n_pieces(fa, fb, m, trial == leaf) > _n_pieces(fa, fb, m, labels == leaf):
            why = "would fall into pieces"
        elif _n_pieces(fa, fb, m, trial == parent) > _n_pieces(fa, fb, m, labels == parent):
            why = "would split its parent"
        elif _pair_loops(tl, tr, ev, leaf, parent)[(min(leaf, parent), max(leaf, parent))] != 1:
            why = "would meet its parent in more than one loop"
        if why:
            log.append(f"limb {leaf} of {parent}: not held ({why})")
            continue
        labels = trial
        log.append(f"limb {leaf} of {parent}: held, {int(back.sum())} faces the refinement "
                   f"moved back to its parent (loop {loop_before:.3g} -> {loop_after:.3g})")
    return labels, log
