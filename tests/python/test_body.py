"""The body step (``partgrasp.body.merge_body``): a belt minimum's chains joined, heads cut off.

On hand-built Reeb graphs (every figure known) and on a project-built fourleg whose trunk has
shoulders and hips, the shape that leaves SHREC'07 cows and pigs with a body in three pieces.
"""

from __future__ import annotations


import numpy as np
import pytest

from conftest import fourleg_head_and_tail
from partgrasp import objects
from partgrasp.body import merge_body
from partgrasp.segmentation import segment


def _belt_graph(third_chain=False, one_limb=False, narrow_b=False):
    """A belt minimum (node 0, part 0) and two chains: A (part 1, a neck and a head at its far
    end, legs 3 and 4) and B (part 2, tapering, legs 5 and 6). Every node has area 1."""
    level = {0: 0}
    part = {0: 0}
    edges: list[tuple[int, int, float]] = []
    # Chain A: nodes 1..8 at levels 1..8; its rings: 1.0 at the belt, then the profile below
    # (level 2 .. 8): chest, chest, chest, neck, neck, head, head's end.
    a_rings = [1.0, 0.9, 0.8, 0.45, 0.42, 0.6, 0.3]
    for i in range(1, 9):
        level[i], part[i] = i, 1
    edges.append((0, 1, 1.0))
    for i, ring in zip(range(1, 8), a_rings):
        edges.append((i, i + 1, ring))
    # Chain B: nodes 9..14 at levels 1..6, narrowing steadily to its end (no neck).
    for k, i in enumerate(range(9, 15), 1):
        level[i], part[i] = k, 2
    edges.append((0, 9, 0.3 if narrow_b else 1.0))
    for i, ring in zip(range(9, 14), [1.0, 0.9, 0.8, 0.7, 0.3]):
        edges.append((i, i + 1, ring))
    # Two legs on each chain, two nodes each, leaving at the chain's level-2 node.
    n = 15
    for base, parts in ((2, (3, 4)), (10, (5,) if one_limb else (5, 6))):
        for p in parts:
            level[n], part[n] = level[base] + 1, p
            level[n + 1], part[n + 1] = level[base] + 2, p
            edges += [(base, n, 0.2), (n, n + 1, 0.2)]
            n += 2
    if third_chain:
        level[n], part[n] = 1, 8
        edges.append((0, n, 0.5))
        n += 1
    k = n
    node_level = np.array([level[i] for i in range(k)])
    node_part = np.array([part[i] for i in range(k)])
    e = np.array([(a, b) for a, b, _ in edges])
    ln = np.array([x for _, _, x in edges])
    return node_level, node_level / 10.0, np.ones(k), e, ln, node_part


def test_a_belt_joins_its_two_chains_and_cuts_the_head_at_the_base_of_its_neck():
    level, mu, area, e, ln, part = _belt_graph()
    out = merge_body(level, mu, area, e, ln, part)
    new = out.node_part
    assert sorted(out.merged) == [1, 2]
    # The head: A's nodes from the neck's base (level 5: the profile's narrowest ring is at
    # level 6, the ring at level 5 is within 10 % of it, the one at level 4 is not) to its tip.
    head = [i for i in range(1, 9) if level[i] >= 5]
    assert out.heads == [(1, 7)], "a new id, one past the largest"
    assert set(new[head]) == {7}
    rest = [i for i in range(1, 15) if i not in head]
    assert set(new[rest]) == {0}, "the chests and the belt are one part"
    legs = np.flatnonzero(part >= 3)
    assert np.array_equal(new[legs], part[legs]), "the legs stay what they were"


def test_no_belt_where_the_minimum_meets_three_parts():
    # A human's minimum: the pelvis junction, where two legs and the torso start.
    level, mu, area, e, ln, part = _belt_graph(third_chain=True)
    out = merge_body(level, mu, area, e, ln, part)
    assert np.array_equal(out.node_part, part)
    assert out.merged == [] and "meets 3 parts" in out.log[0]


def test_no_belt_where_a_chain_carries_one_limb():
    # A bust's halves carry none, a pair of glasses' lenses one temple each.
    level, mu, area, e, ln, part = _belt_graph(one_limb=True)
    out = merge_body(level, mu, area, e, ln, part)
    assert np.array_equal(out.node_part, part)
    assert "carries 1 limb" in out.log[0]


def test_a_chain_that_widens_beyond_a_narrow_junction_is_kept():
    level, mu, area, e, ln, part = _belt_graph(narrow_b=True)
    out = merge_body(level, mu, area, e, ln, part)
    assert out.merged == [1]
    assert set(out.node_part[part == 2]) == {2}
    assert any("part 2: kept (narrowing" in line for line in out.log)


def test_bad_lengths_do_not_crash_and_empty_graphs_pass_through():
    out = merge_body(np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros((0, 2), int),
                     np.zeros(0), np.zeros(0, int))
    assert len(out.node_part) == 0 and out.merged == []


# -- a project-built fourleg whose trunk has shoulders and hips --------------------------------
_TRUNK = dict(body_length=0.16, body_radius=0.03, leg_length=0.06, leg_radius=0.009,
              neck_length=0.04, neck_radius=0.012, head_length=0.05, head_radius=0.016,
              tail_length=0.05, tail_radius=0.005)


def _build_trunk_fourleg(p, ctx):
    """A capsule belly between two wider ellipsoids (shoulders, hips): concave creases round the
    trunk on both sides of μ's minimum, as on a cow or a pig, which the merge filter keeps as
    part boundaries (the body in three pieces)."""
    parts = objects._Parts()
    length, r = p["body_length"], p["body_radius"]
    zb = p["leg_length"] + r
    solids = parts.add(
        "body",
        objects._rod((-length / 2, 0, zb), (length / 2, 0, zb), 0.85 * r, 0.85 * r, ctx,
                     rounded=True),
        objects._ellipsoid((0.36 * length, 0, zb), (0.2 * length, 1.05 * r, 1.1 * r), ctx),
        objects._ellipsoid((-0.36 * length, 0, zb), (0.2 * length, 1.05 * r, 1.1 * r), ctx))
    for sx in (1, -1):
        for sy in (1, -1):
            x, y = sx * 0.42 * length, sy * 0.55 * r
            solids += parts.add("leg", objects._rod((x, y, 0.0), (x, y, zb),
                                                    0.6 * p["leg_radius"], p["leg_radius"], ctx))
    solids += fourleg_head_and_tail(parts, ctx, p, (0.5 * length, 0.0, zb + 0.3 * r), 40.0,
                                    (1.0, 0.0, -0.3), 20.0,
                                    (-0.55 * length, 0.0, zb + 0.4 * r), 60.0)
    return objects._union(solids), parts


@pytest.fixture
def trunk_fourleg(monkeypatch):
    monkeypatch.setitem(objects._REGISTRY, "trunk_fourleg",
                        (_build_trunk_fourleg, "fourleg", 0, _TRUNK))
    return lambda seed: objects.make_object("trunk_fourleg", seed=seed)


def _shares(obj, labels, area):
    """Per ground-truth part: (our majority part, its share of the part's area)."""
    out = []
    for gt, tag in enumerate(obj.part_tags):
        mask = obj.face_parts == gt
        ids, inv = np.unique(labels[mask], return_inverse=True)
        w = np.bincount(inv, weights=area[mask])
        out.append((tag, int(ids[np.argmax(w)]), float(w.max() / w.sum())))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_a_trunk_with_shoulders_and_hips_is_one_body_part(trunk_fourleg, seed):
    obj = trunk_fourleg(seed)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    without = _shares(obj, np.asarray(segment(mesh, merge_body=False).face_labels), area)
    seg = segment(mesh, merge_body=True)
    shares = _shares(obj, np.asarray(seg.face_labels), area)
    body_without = dict((t, s) for t, _, s in without)["body"]
    assert body_without < 0.5, f"the filter alone now keeps the trunk ({body_without:.2f})"
    # The step's business: the trunk in one part, the head apart from it (its majority part is
    # its own), the legs untouched. Whether the thin tail is a part is the filter's (it is not
    # on every seed: under min_part_area of the surface at some).
    by_tag: dict[str, list[tuple[int, float]]] = {}
    for tag, p, share in shares:
        by_tag.setdefault(tag, []).append((p, share))
    (body, body_share), = by_tag["body"]
    assert body_share > 0.9, f"body: {body_share:.0%} in one part; {seg.params['body_log']}"
    (head, head_share), = by_tag["head"]
    assert head != body and head_share > 0.5, (head_share, seg.params["body_log"])
    legs = [p for p, share in by_tag["leg"] if share > 0.9]
    assert len(legs) == 4 and len(set(legs) | {body, head}) == 6
    # The part graph is rebuilt from the Reeb edges: a genus-0 shape's is a tree, and every part
    # edge joins parts that touch.
    assert seg.cycle_rank == 0
    labels = np.asarray(seg.face_labels)
    for e in seg.part_edges:
        assert e.boundary_length > 0, (e, "parts joined by an edge share a boundary")
    assert len(np.unique(labels)) == seg.n_parts
