"""The body of an elongated shape as one part: μ's belt minimum joined to its chains, heads cut off.

On an elongated body -- a fourleg's trunk, a human's torso, a fish -- μ's minimum is not a point
but a belt round the middle: its lowest band is a ring, and the level sets move away from it in
both directions at once. The Reeb graph then has a minimum node with two upper chains, and the
merge filter (Berretti, Del Bimbo, Pala 2009: a part is a chain between critical nodes) gives each
chain a part of its own beside the minimum's, so the trunk comes out in three slices (SHREC'07
fourlegs 381-384: the body's best part holds 0.32-0.49 of the body people draw). The belt is a
degenerate critical set (perturbed, it is a point minimum and a saddle next to it), not a
junction of parts: nothing protrudes there.

:func:`merge_body` joins the part of μ's global minimum M with each part C that starts at it
(C's node is the upper end of a Reeb edge from M) where the junction is no protrusion's base:

- no narrowing on either side: the isoline of C one band above the junction, and the share of
  M's isoline one band below it that flows into C (a node's lower isoline split among its upper
  ones by length), are both shorter than ``narrowing_ratio`` times the junction's (the merge
  filter's narrowing test, on both sides);
- C is not dominated at the junction: no other branch leaving the same node of M is more than
  ``dominance_ratio`` times longer than C's ring (the filter's continuation test read the other
  way round: a branch dominated by its sibling is a limb of it).

A chain of the belt often carries the head at its far end (the cow's and the pig's heads sit on
their chest's chain; only the horse's long neck narrows enough for the filter's own narrowing
rule). Before C joins M, C is cut at a neck: the band boundary where C's isoline profile
(summed over C's Reeb edges at each level) is lowest among the levels where the profile rises
toward the body to ``neck_ratio`` times it and toward the tip to ``head_ratio`` times it, moved
toward the body to the base of the neck's tube (the first boundary whose ring is within 10 % of
the narrowest), k*. The nodes of C above k* that are connected to C's highest node through C's nodes above k* become a
part (the head, if it holds ``min_part_area`` of the surface); the rest of C joins M. Only
chains of the belt are cut, so a neck elsewhere (a human's, which the filter already cuts; a
vase's) is left to the filter.

The step works on the Reeb graph's nodes, so labels stay exact per face and per vertex (face
labels are the node labels of their faces, as the filter's are), and it runs before the limb
extension and the boundary refinement, which then move the new boundaries onto creases.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np

__all__ = ["BodyMerge", "merge_body"]

#: A ring within this factor of a neck's narrowest still belongs to the neck's tube.
_NECK_TUBE = 1.1


@dataclass(frozen=True)
class BodyMerge:
    """What :func:`merge_body` did.

    Attributes
    ----------
    node_part : (k,) int64
        Part per Reeb node: parts joined to the body take its id, a head cut from a chain takes
        a new id (one past the largest), and ids in between may be left unused.
    merged : list of int
        Parts joined to the body's part (their ids before the step).
    heads : list of tuple of (int, int)
        (chain part, new part) for each head cut from a chain.
    log : list of str
        One line per part starting at the minimum: joined (with the junction's figures), head
        cut, or kept (why).
    """

    node_part: np.ndarray
    merged: list[int] = field(default_factory=list)
    heads: list[tuple[int, int]] = field(default_factory=list)
    log: list[str] = field(default_factory=list)


def _neck(levels: np.ndarray, lengths: np.ndarray, neck_ratio: float,
          head_ratio: float) -> int | None:
    """The band boundary of a chain's neck, or None (profile ``lengths`` at ``levels``)."""
    best: int | None = None
    for i in range(1, len(levels) - 1):
        r = lengths[i]
        if r <= 0:
            continue
        if lengths[:i].max() >= neck_ratio * r and lengths[i + 1:].max() >= head_ratio * r:
            if best is None or r < lengths[best]:
                best = i
    if best is None:
        return None
    # A neck is a tube: cut at its base, the first boundary from the body whose ring is within
    # _NECK_TUBE of the narrowest, so the neck goes with the head (the "head/neck").
    i = best
    while i > 1 and lengths[i - 1] <= _NECK_TUBE * lengths[best] \
            and lengths[:i - 1].max() >= neck_ratio * lengths[best]:
        i -= 1
    return int(levels[i])


def merge_body(node_level: np.ndarray, node_mu_min: np.ndarray, node_area: np.ndarray,
               edges: np.ndarray, edge_length: np.ndarray, node_part: np.ndarray, *,
               narrowing_ratio: float = 2.0, dominance_ratio: float = 2.0,
               neck_ratio: float = 1.5, head_ratio: float = 1.25,
               min_part_area: float = 0.01, min_limbs: int = 2) -> BodyMerge:
    """Join the belt minimum's part with the chains it starts, heads cut off (module docstring).

    Parameters
    ----------
    node_level : (k,) int
        Band of each Reeb node.
    node_mu_min : (k,) float
        Lowest μ of each node.
    node_area : (k,) float
        Area of each node.
    edges : (e, 2) int
        Reeb edges as (lower node, upper node).
    edge_length : (e,) float
        Length of each edge's isoline loop.
    node_part : (k,) int
        The merge filter's part per node.
    narrowing_ratio, dominance_ratio : float
        The merge filter's ratios (``segment``'s parameters of the same names).
    neck_ratio : float
        How much longer than a neck the chain's isoline must get toward the body.
    head_ratio : float
        How much longer than a neck the chain's isoline must get toward its tip.
    min_part_area : float
        Least share of the surface a head cut from a chain keeps.
    min_limbs : int
        Least number of parts besides the minimum's that each chain of a belt meets.

    Returns
    -------
    BodyMerge
    """
    level = np.asarray(node_level, dtype=np.int64)
    area = np.asarray(node_area, dtype=np.float64)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    length = np.asarray(edge_length, dtype=np.float64)
    part = np.array(node_part, dtype=np.int64, copy=True)
    log: list[str] = []
    if len(part) == 0 or len(e) == 0:
        return BodyMerge(part, log=log)
    total = float(area.sum()) or 1.0
    pairs = list(zip(e.tolist(), length.tolist()))
    below: dict[int, list[tuple[int, float]]] = defaultdict(list)
    above: dict[int, list[tuple[int, float]]] = defaultdict(list)
    adjacent: dict[int, set[int]] = defaultdict(set)
    for (a, b), ln in pairs:
        above[a].append((b, ln))
        below[b].append((a, ln))
        if part[a] != part[b]:
            adjacent[int(part[a])].add(int(part[b]))
            adjacent[int(part[b])].add(int(part[a]))
    body = int(part[int(np.argmin(node_mu_min))])

    # A belt: the minimum's part meets exactly two parts, each a chain that carries limbs of its
    # own (at least ``min_limbs`` other neighbours: a fourleg's pair of legs, its head or tail).
    # A human's minimum lies at the pelvis junction (three chains: two legs and the torso), a
    # bust's or a bearing's between two limbless halves, a pair of glasses' at the bridge
    # between two lenses that carry one temple each.
    if len(adjacent[body]) != 2:
        log.append(f"no belt: the minimum's part {body} meets {len(adjacent[body])} parts, not 2")
        return BodyMerge(part, log=log)
    for c in sorted(adjacent[body]):
        limbs = len(adjacent[c] - {body})
        if limbs < min_limbs:
            log.append(f"no belt: part {c} at the minimum's part {body} carries {limbs} limb(s), "
                       f"fewer than {min_limbs}")
            return BodyMerge(part, log=log)

    # Junctions from the body to the parts that start at it: ring length, the share of the
    # body's ring one band below that flows into the chain (a node's lower ring split among its
    # upper rings by length: where a point minimum's disc wraps round the trunk and splits in
    # two at a saddle, each half gets its half), the chain's ring one band above, the longest
    # sibling branch.
    junction: dict[int, list[float]] = {}
    for (a, b), ln in pairs:
        if part[a] != body or part[b] == body:
            continue
        c = int(part[b])
        j = junction.setdefault(c, [0.0, 0.0, 0.0, 0.0])
        j[0] += ln
        out = sum(x for _, x in above[a])
        j[1] += sum(x for y, x in below[a] if part[y] == body) * ln / out if out > 0 else 0.0
        j[2] += sum(x for y, x in above[b] if part[y] == c)
        j[3] = max([j[3]] + [x for y, x in above[a] if part[y] != c])
    # A chain that also meets the body from above (a loop through it) is no chain of the belt.
    meets_from_above = {int(part[a]) for (a, b), _ in pairs
                        if part[b] == body and part[a] != body}
    next_id = int(part.max()) + 1
    merged: list[int] = []
    heads: list[tuple[int, int]] = []
    for c in sorted(junction):
        ring, lower, upper, sibling = junction[c]
        figures = (f"ring {ring:.4g}, body below {lower:.4g}, chain above {upper:.4g}, "
                   f"longest sibling {sibling:.4g}")
        if c in meets_from_above:
            log.append(f"part {c}: kept (it also meets the body from above: a loop); {figures}")
            continue
        if lower > narrowing_ratio * ring or upper > narrowing_ratio * ring:
            log.append(f"part {c}: kept (narrowing at the junction); {figures}")
            continue
        if sibling > dominance_ratio * ring:
            log.append(f"part {c}: kept (dominated by a sibling branch); {figures}")
            continue
        mine = np.flatnonzero(part == c)
        # The chain's profile: its isoline length at each band boundary inside it.
        profile: dict[int, float] = defaultdict(float)
        for (a, b), ln in pairs:
            if part[a] == c and part[b] == c:
                profile[int(level[b])] += ln
        cut = None
        if len(profile) >= 3:
            ks = np.array(sorted(profile))
            cut = _neck(ks, np.array([profile[k] for k in ks]), neck_ratio, head_ratio)
        if cut is not None:
            tip = int(mine[np.argmax(level[mine])])
            upper_nodes = {int(n) for n in mine if level[n] >= cut}
            seen, stack = {tip}, [tip]
            while stack:
                n = stack.pop()
                for y, _ in above[n] + below[n]:
                    if y in upper_nodes and y not in seen:
                        seen.add(y)
                        stack.append(y)
            head = np.array(sorted(seen), dtype=np.int64)
            share = float(area[head].sum()) / total
            if share < min_part_area:
                log.append(f"part {c}: neck at level {cut} leaves a head of {share:.3f} of the "
                           f"surface, under min_part_area; not cut")
            else:
                part[head] = next_id
                heads.append((c, next_id))
                log.append(f"part {c}: head cut at the neck at level {cut} ({share:.3f} of the "
                           f"surface) as part {next_id}")
                next_id += 1
        part[part == c] = body
        merged.append(c)
        log.append(f"part {c}: joined to the body (part {body}); {figures}")
    return BodyMerge(part, merged, heads, log)
