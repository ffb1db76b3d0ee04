"""Ontology files, recognition by PATH with part attributes, tags and overrides (paper §III-A)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import partgrasp
from partgrasp.errors import InvalidInputError
from partgrasp.objects import make_object
from partgrasp.ontology import (
    OntologyError,
    default_ontology,
    load_ontology,
    load_prototype,
    on_loop,
)
from partgrasp.recognition import (
    EQUIVALENT_AREA_RATIO,
    ExemplarSet,
    PartGraph,
    builtin_exemplars,
    match_part_graphs,
    part_graph,
    recognize,
)

SHREC_CLASSES = ("human", "cup", "glasses", "airplane", "ant", "chair", "octopus", "table",
                 "teddy", "hand", "plier", "fish", "bird", "spring", "armadillo", "bust", "mech",
                 "bearing", "vase", "fourleg")


# -- ontology -------------------------------------------------------------------------------
def test_default_ontology_has_the_20_shrec_classes() -> None:
    onto = default_ontology()
    assert set(onto) == set(SHREC_CLASSES)
    table = onto["table"]
    assert sorted(set(table.part_tags)) == ["leg", "top"]
    assert table.equivalence_class("leg3") == "leg"
    assert set(table.equivalents("leg1")) == {"leg2", "leg3", "leg4"}
    assert table.adjacency.sum() == 8  # a star: the top joined to four legs
    human = onto["human"]
    assert {"upper_body", "lower_body", "arm", "leg", "head"} <= set(human.part_tags)
    assert onto["cup"].genus == 1 and onto["cup"].adjacency.max() == 2  # the handle's two junctions


GOOD = """format = "partgrasp-ontology"
version = 1
name = "stool"
description = "A stool."
tags = ["seat", "leg"]
edges = [["seat", "leg1"], ["seat", "leg2"], ["seat", "leg3"]]
[parts]
seat = { tag = "seat", area = 0.5, elongation = 1.1, mu = 0.1 }
leg1 = { tag = "leg", area = 0.17, elongation = 4, mu = 0.5 }
leg2 = { tag = "leg", area = 0.17, elongation = 4, mu = 0.5 }
leg3 = { tag = "leg", area = 0.16, elongation = 4, mu = 0.5 }
[equivalence]
leg = ["leg1", "leg2", "leg3"]
"""


def test_user_classes_extend_the_ontology(tmp_path: Path) -> None:
    (tmp_path / "stool.toml").write_text(GOOD)
    onto = load_ontology(tmp_path)
    assert "stool" in onto and "table" in onto and len(onto) == 21
    only = load_ontology(tmp_path / "stool.toml", include_default=False)
    assert list(only) == ["stool"]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (('leg3 = { tag = "leg"', 'leg3 = { tag = "foot"'), r"stool.toml: parts.leg3.tag 'foot' is not in tags"),
        (("[parts]\n", "[nothing]\n"), r"stool.toml: unknown key\(s\) nothing"),
        (('leg = ["leg1", "leg2", "leg3"]', 'leg = ["leg1", "leg9"]'),
         r"stool.toml: equivalence.leg names a missing part 'leg9'"),
        (('["seat", "leg3"]', '["seat", "leg7"]'), r"stool.toml: edges\[2\] names a missing part 'leg7'"),
        (("area = 0.5,", "area = 1.5,"), r"stool.toml: parts.seat.area: must be in \[0, 1\], got 1.5"),
        (("version = 1", "version = 9"), "version 9 is not supported"),
        (("elongation = 1.1, ", ""), r"parts.seat.elongation is missing"),
        (('leg3 = { tag = "leg",', 'leg3 = { tag = "leg", loop = true,'),
         r"stool.toml: parts.leg3 is declared loop = true but lies on no loop"),
        (('leg3 = { tag = "leg",', 'leg3 = { tag = "leg", loop = 1,'),
         r"stool.toml: parts.leg3.loop must be true or false"),
    ],
)
def test_bad_ontology_files_name_file_and_entry(tmp_path: Path, edit: tuple[str, str],
                                                message: str) -> None:
    text = GOOD.replace(*edit)
    assert text != GOOD
    (tmp_path / "stool.toml").write_text(text)
    with pytest.raises(OntologyError, match=message):
        load_prototype(tmp_path / "stool.toml")


def test_missing_prototype_and_unreadable_files(tmp_path: Path) -> None:
    lines = GOOD.split("[parts]")[0].replace(', ["seat", "leg1"], ["seat", "leg2"], ["seat", "leg3"]', "")
    (tmp_path / "empty.toml").write_text(lines.replace('edges = [["seat", "leg1"]]', "edges = []"))
    with pytest.raises(OntologyError, match="empty.toml: the prototype is missing"):
        load_prototype(tmp_path / "empty.toml")
    (tmp_path / "broken.toml").write_text("name = [unclosed")
    with pytest.raises(OntologyError, match="broken.toml: not valid TOML"):
        load_prototype(tmp_path / "broken.toml")
    with pytest.raises(OntologyError, match="cannot read"):
        load_prototype(tmp_path / "absent.toml")
    with pytest.raises(OntologyError, match="holds no"):
        load_ontology(tmp_path / "sub" if (tmp_path / "sub").mkdir() is None else tmp_path)


# -- matching with attributes ---------------------------------------------------------------
def _star(n_legs: int, centre_area: float, leg_elong: float, centre_mu: float = 0.1) -> PartGraph:
    k = n_legs + 1
    a = np.zeros((k, k))
    a[0, 1:] = a[1:, 0] = 1
    leg_area = (1 - centre_area) / n_legs
    attrs = np.array([[centre_area, 1.3, centre_mu]] + [[leg_area, leg_elong, 0.45]] * n_legs)
    return PartGraph(a, attrs, 0, "star")


def test_geometry_separates_graphs_with_the_same_structure() -> None:
    """The paper's named failure: a plier and a table share a graph (a centre, four branches)."""
    onto = default_ontology().subset(["table", "plier"])
    table_like = _star(4, centre_area=0.65, leg_elong=2.7)
    structural = recognize(table_like, onto, alpha=0.0, exemplars=None)
    assert structural.ranking[0].distance == structural.ranking[1].distance == 0.0
    with_geometry = recognize(table_like, onto, exemplars=None)
    assert with_geometry.object_class == "table"
    assert with_geometry.ranking[1].score > with_geometry.ranking[0].score
    top = with_geometry.parts[0]
    assert (top.tag, top.prototype_part) == ("top", "top")
    assert {p.tag for p in with_geometry.parts[1:]} == {"leg"}
    assert {p.equivalence for p in with_geometry.parts[1:]} == {"leg"}


def test_deleting_a_big_part_costs_more_than_a_sliver() -> None:
    proto = default_ontology()["table"]
    legs3 = _star(3, 0.65, 2.7)
    sliver = PartGraph(np.pad(_star(4, 0.64, 2.7).adjacency, ((0, 1), (0, 1))),
                       np.vstack([_star(4, 0.64, 2.7).attributes, [[0.01, 1.0, 0.3]]]), 0, "s")
    sliver_adj = sliver.adjacency.copy()
    sliver_adj[0, 5] = sliver_adj[5, 0] = 1
    sliver = PartGraph(sliver_adj, sliver.attributes, 0, "s")
    m_sliver = match_part_graphs(sliver, proto)
    m_missing = match_part_graphs(legs3, proto)
    assert m_sliver.permutation[5] == -1          # the sliver is the part left out
    assert m_sliver.geometric < m_missing.geometric


def test_unmatched_parts_inherit_the_neighbours_tag() -> None:
    # A cup whose body came out as two parts (inside and outside) plus the handle.
    a = np.array([[0, 1, 2], [1, 0, 0], [2, 0, 0]], dtype=float)
    attrs = np.array([[0.55, 1.2, 0.35], [0.41, 1.2, 0.4], [0.04, 2.4, 0.5]])
    rec = recognize(PartGraph(a, attrs, 2, "cup3"), default_ontology().subset(["cup"]),
                    exemplars=None)
    assert rec.tag(2) == "handle"
    extra = [p for p in rec.parts if p.prototype_part is None]
    assert len(extra) == 1 and extra[0].tag == "body" and extra[0].inherited


def test_parts_on_a_loop() -> None:
    double = np.array([[0, 2], [2, 0]], dtype=float)
    assert on_loop(double).tolist() == [True, True]
    # A triangle with a pendant: the pendant and a tree are on no loop.
    tri = np.array([[0, 1, 1, 0], [1, 0, 1, 1], [1, 1, 0, 0], [0, 1, 0, 0]], dtype=float)
    assert on_loop(tri).tolist() == [True, True, True, False]
    path = np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], dtype=float)
    assert not on_loop(path).any()
    assert default_ontology()["cup"].loop_parts == ("handle",)
    assert all(not default_ontology()[c].loop_parts for c in default_ontology() if c != "cup")


def test_a_handle_is_tagged_on_the_loop_not_on_a_large_body_piece() -> None:
    # A cup whose body came out in two pieces (upper, lower), the handle joined to both (the
    # loop is the triangle 0-1-2), and a small piece hanging off the lower body (a foot).
    # Matched as is, the deletion cost of the 35% body piece outweighs its unlike attributes and
    # PATH gives it the handle; the handle must go to a part on the loop, by attributes.
    a = np.array([[0, 1, 1, 0], [1, 0, 1, 1], [1, 1, 0, 0], [0, 1, 0, 0]], dtype=float)
    attrs = np.array([[0.55, 1.0, 0.3], [0.35, 1.2, 0.4], [0.07, 3.0, 0.6], [0.03, 1.3, 0.4]])
    rec = recognize(PartGraph(a, attrs, 1, "cup4"), default_ontology(), exemplars=None,
                    override={"class": "cup"})
    assert rec.parts_tagged("handle") == [2]
    assert [p.tag for p in rec.parts] == ["body", "body", "handle", "body"]
    assert rec.missing == ()
    # The unconstrained match (what the class is scored by) is unchanged by the tagging fix.
    cup = next(c for c in rec.ranking if c.name == "cup")
    assert cup.score == match_part_graphs(PartGraph(a, attrs, 1), default_ontology()["cup"]).score


def _two_half_table() -> PartGraph:
    # SHREC'07 table 142's part graph: an oval top cut in two halves (0: 57 %, 1: 36 %), three
    # legs under each that the segmentation kept, attributes as segmented.
    a = np.zeros((8, 8))
    for i, j in [(0, 1), (0, 2), (0, 3), (0, 4), (0, 7), (1, 5), (1, 6)]:
        a[i, j] = a[j, i] = 1
    attrs = np.array([[0.575, 1.269, 0.213], [0.359, 1.13, 0.336], [0.013, 2.697, 0.38],
                      [0.011, 2.32, 0.411], [0.011, 2.699, 0.779], [0.011, 2.546, 0.818],
                      [0.01, 2.438, 0.818], [0.01, 2.413, 0.774]])
    return PartGraph(a, attrs, 0, "table142")


def test_no_part_far_larger_than_its_equivalents_is_tagged_as_one_of_them() -> None:
    graph = _two_half_table()
    rec = recognize(graph, default_ontology(), exemplars=None, override={"class": "table"})
    legs = rec.parts_tagged("leg")
    area = graph.attributes[:, 0]
    med = float(np.median(area[legs]))
    assert all(med / EQUIVALENT_AREA_RATIO <= area[i] <= med * EQUIVALENT_AREA_RATIO
               for i in legs)
    # The second half of the top is top (inherited), not a leg: before the constraint PATH gave
    # it a leg (it hangs from the top with legs of its own, as a leg hangs from the top).
    assert rec.tag(1) == "top" and rec.tag(0) == "top"
    # Every leg-shaped leaf is a leg, the prototype's four and the two more (one more member of
    # a repeated class rather than a piece of the top they hang from).
    assert legs == [2, 3, 4, 5, 6, 7]
    extra = [p for p in rec.parts if p.tag == "leg" and p.prototype_part is None]
    assert len(extra) == 2 and all(p.inherited and p.equivalence == "leg" for p in extra)
    # Class scores come from the unconstrained match.
    table = next(c for c in rec.ranking if c.name == "table")
    assert table.score == match_part_graphs(graph, default_ontology()["table"]).score


def test_an_extra_part_unlike_the_repeated_ones_keeps_its_neighbours_tag() -> None:
    # The same table with a squat bump on the second half of the top (a leg's area, but round,
    # elongation 1.0 against the legs' 2.3-2.7, and low in μ): not a leg, a piece of the top.
    g = _two_half_table()
    a = np.pad(g.adjacency, ((0, 1), (0, 1)))
    a[1, 8] = a[8, 1] = 1
    attrs = np.vstack([g.attributes, [[0.011, 1.0, 0.1]]])
    rec = recognize(PartGraph(a, attrs, 0, "bump"), default_ontology(), exemplars=None,
                    override={"class": "table"})
    assert rec.tag(8) == "top"
    assert rec.parts_tagged("leg") == [2, 3, 4, 5, 6, 7]


def _pig_383() -> PartGraph:
    # SHREC'07 pig 383 as segmented (limb step, session 10) and resized for the grasp benchmark:
    # the body in three pieces (0: front and head, 1: hindquarters, 2: middle), hind legs 3 and 4
    # and the small curled tail 7 on 1, front legs 5 and 6 (twins: 3.4 %, elongation 2.2, the
    # fourleg prototype's tail to a hair) on 0.
    a = np.zeros((8, 8))
    for i, j in [(0, 2), (0, 5), (0, 6), (1, 2), (1, 3), (1, 4), (1, 7)]:
        a[i, j] = a[j, i] = 1
    attrs = np.array([[0.382, 1.57, 0.317], [0.227, 0.932, 0.309], [0.225, 1.054, 0.063],
                      [0.043, 1.783, 0.592], [0.041, 1.747, 0.603], [0.034, 2.225, 0.33],
                      [0.034, 2.257, 0.327], [0.013, 1.267, 0.681]])
    return PartGraph(a, attrs, 0, "pig383")


def test_twins_share_their_tag_and_the_odd_one_out_takes_the_single_part() -> None:
    from partgrasp.recognition import _twins_agree

    graph = _pig_383()
    proto = default_ontology()["fourleg"]
    # The match the grasp benchmark's recognition made: a front leg as the tail, the tail a leg.
    perm = ["head", None, "body", "leg1", "leg2", "tail", "leg4", "leg3"]
    fixed = _twins_agree(graph, proto, perm)
    assert fixed[5] == "leg3" and fixed[7] == "tail"
    assert sorted(p for p in fixed if p) == sorted(p for p in perm if p)  # a swap, nothing lost
    # Twins already alike, or parts that are no twins, are left as they are.
    assert _twins_agree(graph, proto, fixed) == fixed
    apart = graph.attributes.copy()
    apart[5, 1] = 3.0  # elongation 3.0 against 2.26: no longer twins
    assert _twins_agree(PartGraph(graph.adjacency, apart, 0, "x"), proto, perm) == perm


def _on_one_part(attrs: list[list[float]], label: str) -> PartGraph:
    # A star: part 0 (a trunk, a palm) with every other part a leaf on it.
    k = len(attrs)
    a = np.zeros((k, k))
    a[0, 1:] = a[1:, 0] = 1
    return PartGraph(a, np.array(attrs), 0, label)


# SHREC'07 fourlegs 381-384 as the grasp benchmark perceives them (upright, 0.35 m long) with
# segment(merge_body=True) (and so limb_hold): the trunk is part 0, every other part a leaf on
# it; attributes as segmented, rounded. Legs: the four parts that reach the floor standing
# upright (to 2.4 cm; every other part stops 5 cm or more above it); the tail, where there is a
# tail part, read off pictures. (attributes, legs, head, tail or None)
_MERGED_FOURLEGS = {
    # Cow, no tail part: legs 2 and 3 are twins (TWIN_TOLERANCE), 4 and 5 too.
    "381": ([[0.79, 1.906, 0.174], [0.107, 0.833, 0.647], [0.028, 2.937, 0.652],
             [0.027, 2.913, 0.663], [0.024, 3.233, 0.423], [0.024, 3.185, 0.41]],
            [2, 3, 4, 5], 1, None),
    # Horse, no tail part: no two legs within TWIN_TOLERANCE of each other.
    "382": ([[0.561, 2.186, 0.107], [0.201, 1.585, 0.375], [0.084, 3.045, 0.498],
             [0.065, 3.566, 0.468], [0.048, 4.127, 0.378], [0.041, 3.141, 0.383]],
            [2, 3, 4, 5], 1, None),
    # Pig: front legs 4 and 5 apart by 0.37 units in elongation, 5 the prototype's tail to a
    # hair; hind legs 2 and 3 apart by 0.5 units in μ (2 held its thigh); the small curled tail 6.
    "383": ([[0.657, 2.259, 0.176], [0.148, 1.031, 0.538], [0.067, 1.541, 0.495],
             [0.041, 1.747, 0.602], [0.04, 2.915, 0.29], [0.034, 2.257, 0.334],
             [0.013, 1.267, 0.679]],
            [2, 3, 4, 5], 1, 6),
    # Wolf as segmented before limb_hold (main 8798288), hind legs 3 and 6 without their thighs:
    # the bushy tail 1 (9 % of the surface, elongation 3.4) as leg-like as they are. (With
    # limb_hold the hind legs are twins and PATH tags the wolf right.) A thin margin: 3 and 6
    # are 0.283 apart, the prototype's tail 0.286 from 3.
    "384-no-hold": ([[0.594, 2.06, 0.142], [0.092, 3.394, 0.581], [0.09, 1.109, 0.542],
                     [0.069, 2.485, 0.465], [0.053, 3.565, 0.406], [0.051, 3.623, 0.411],
                     [0.05, 2.317, 0.576]],
                    [3, 4, 5, 6], 2, 1),
}


@pytest.mark.parametrize("model", sorted(_MERGED_FOURLEGS))
def test_a_fourleg_with_its_trunk_in_one_part_gets_its_legs_in_mirror_pairs(model: str) -> None:
    # Before the mirror-pair rule: 381 and 382 had a leg tagged "tail" (three legs), 383 a
    # front leg "tail" and its tail a leg, 384 without limb_hold a hind leg "tail" and its
    # tail a leg.
    attrs, legs, head, tail = _MERGED_FOURLEGS[model]
    graph = _on_one_part(attrs, f"fourleg{model}")
    proto = default_ontology()["fourleg"]
    rec = recognize(graph, default_ontology(), exemplars=None, override={"class": "fourleg"})
    assert rec.parts_tagged("leg") == legs
    assert rec.parts_tagged("head") == [head] and rec.tag(0) == "body"
    assert rec.parts_tagged("tail") == ([] if tail is None else [tail])
    # A missing tail is a part deleted, not a leg renamed: the result says so.
    assert rec.missing == (("tail",) if tail is None else ())
    assert not any(p.inherited for p in rec.parts)
    # Tagging only: the class score is the unconstrained match's.
    fourleg = next(c for c in rec.ranking if c.name == "fourleg")
    assert fourleg.score == match_part_graphs(graph, proto).score


def test_mirrors_are_mutual_nearest_leaves_on_the_same_parts() -> None:
    from partgrasp.recognition import ATTRIBUTE_SCALES, TWIN_TOLERANCE, _mirrors

    # Pig 383's front legs and its hind legs differ by more than TWIN_TOLERANCE, but each leg is
    # the likest part the other leg of its pair has.
    graph = _on_one_part(_MERGED_FOURLEGS["383"][0], "pig383")
    x = graph.attributes
    assert abs(np.log(x[4, 1] / x[5, 1])) / ATTRIBUTE_SCALES[1] > TWIN_TOLERANCE
    assert abs(x[2, 2] - x[3, 2]) / ATTRIBUTE_SCALES[2] > TWIN_TOLERANCE  # the hind legs' μ
    assert _mirrors(graph) == {2: 3, 3: 2, 4: 5, 5: 4}  # the head and the tail have none
    # Two leaves that only share a parent are no mirrors when one has a likelier partner on
    # another part: body pieces 0 and 1 joined, leaves 2 and 3 on 0, leaf 4 on 1 like 3.
    a = np.zeros((5, 5))
    for i, j in [(0, 1), (0, 2), (0, 3), (1, 4)]:
        a[i, j] = a[j, i] = 1
    attrs = [[0.4, 1.5, 0.1], [0.4, 1.5, 0.1], [0.05, 1.2, 0.6], [0.05, 3.0, 0.4],
             [0.05, 3.0, 0.4]]
    assert _mirrors(PartGraph(a, np.array(attrs), 0, "x")) == {}
    # Alike leaves on different parts are no mirrors either: mirror images hang side by side.
    a[1, 4] = a[4, 1] = 0
    a[0, 4] = a[4, 0] = 1
    assert _mirrors(PartGraph(a, np.array(attrs), 0, "x")) == {3: 4, 4: 3}


def test_a_bird_s_wings_are_the_mirror_pair() -> None:
    # SHREC'07 bird 241 as loaded (segment defaults): the body 1 with four leaves. From
    # pictures: 0 and 3 are the wings, spread to either side (their centroids mirror images
    # across the body), 2 the tail, opposite the head 4. PATH gave the tail to wing 3 and a wing
    # to the tail; wings 0 and 3 (0.09 units apart) are mirrors, the tail is alone.
    a = np.zeros((5, 5))
    for j in (0, 2, 3, 4):
        a[1, j] = a[j, 1] = 1
    attrs = np.array([[0.236, 3.366, 0.359], [0.227, 1.131, 0.052], [0.227, 2.68, 0.261],
                      [0.222, 3.245, 0.373], [0.087, 1.803, 0.225]])
    rec = recognize(PartGraph(a, attrs, 0, "bird241"), default_ontology(), exemplars=None,
                    override={"class": "bird"})
    assert [p.tag for p in rec.parts] == ["wing", "body", "tail", "wing", "head"]


def test_no_mirror_rule_where_pairs_cannot_tell_the_parts_apart() -> None:
    # Where a mirror pair says nothing of which class its parts are, the tagging is PATH's.
    onto = default_ontology()
    # A hand: the prototype's thumb is 0.11 units from its fingers. SHREC'07 hand 185 as loaded:
    # thumb 7 and little finger 6 are mirrors 0.21 units apart, no evidence that 7 is a finger.
    a = np.zeros((8, 8))
    for i, j in [(0, 1), (0, 2), (0, 5), (0, 6), (0, 7), (2, 3), (2, 4)]:
        a[i, j] = a[j, i] = 1
    hand = PartGraph(a, np.array([[0.382, 1.065, 0.167], [0.117, 1.325, 0.546],
                                  [0.108, 1.18, 0.054], [0.095, 3.211, 0.462],
                                  [0.094, 3.817, 0.49], [0.088, 4.01, 0.406],
                                  [0.059, 3.019, 0.409], [0.056, 2.255, 0.445]]), 0, "hand185")
    rec = recognize(hand, onto, exemplars=None, override={"class": "hand"})
    assert rec.parts_tagged("thumb") == [7]
    # Two repeated classes side by side (an armadillo's arms and legs on its body): a mirror
    # pair may be an arm and a leg. SHREC'07 armadillo 282 as loaded: leg 2 and arm 3 are
    # mirrors, and 3 keeps the tail PATH gave it (4 is the tail, read off pictures: PATH's
    # error, which no pairing of arms and legs can tell).
    armadillo = _on_one_part([[0.517, 1.207, 0.197], [0.191, 2.121, 0.437],
                              [0.123, 1.869, 0.503], [0.072, 2.012, 0.517],
                              [0.072, 2.11, 0.393], [0.024, 2.183, 0.227]], "armadillo282")
    from partgrasp.recognition import _mirrors

    assert _mirrors(armadillo)[2] == 3
    rec = recognize(armadillo, onto, exemplars=None, override={"class": "armadillo"})
    assert [p.tag for p in rec.parts] == ["body", "leg", "leg", "tail", "arm", "arm"]
    # Mirrors unlike each other: the built-in chair of seed 9 with segment(merge_body=True), the
    # seat 1 with the back 0, a squat piece 2 (a leg with some of the seat, by the generator's
    # ground truth a leg) and legs 3-5. 0 and 2 are each other's nearest leaves, being both
    # large, but 0.84 apart, farther than the prototype's back is from 2: the back stays.
    a = np.zeros((6, 6))
    for i, j in [(0, 1), (1, 2), (1, 3), (1, 4), (1, 5)]:
        a[i, j] = a[j, i] = 1
    chair = PartGraph(a, np.array([[0.357, 1.24, 0.223], [0.298, 1.316, 0.072],
                                   [0.163, 1.219, 0.334], [0.061, 7.055, 0.383],
                                   [0.061, 7.055, 0.382], [0.061, 6.956, 0.598]]), 0, "chair9")
    assert _mirrors(chair)[0] == 2
    rec = recognize(chair, onto, exemplars=None, override={"class": "chair"})
    assert [p.tag for p in rec.parts] == ["back", "seat", "leg", "leg", "leg", "leg"]


def _horse_like(head: tuple[float, float, float] = (0.16, 1.6, 0.43),
                hind_leg: tuple[float, float, float] = (0.06, 3.4, 0.6),
                edges: tuple[tuple[int, int], ...] = ((0, 3), (0, 4), (0, 5), (3, 2), (2, 1),
                                                      (2, 6), (2, 7))) -> PartGraph:
    # Horse 382's shape, in round numbers: the body in three pieces (0 hindquarters, 3 middle,
    # 2 front), the head and neck 1 on the front, hind legs 4 and 5 on the hindquarters (5 higher
    # in μ than every front leg, so no extra-member match for the others), front legs 6 and 7.
    a = np.zeros((8, 8))
    for i, j in edges:
        a[i, j] = a[j, i] = 1
    attrs = np.array([[0.2, 1.0, 0.2], head, [0.2, 1.5, 0.1], [0.2, 1.0, 0.03],
                      [0.06, 3.5, 0.46], hind_leg, [0.05, 3.5, 0.4], [0.05, 3.5, 0.4]])
    return PartGraph(a, attrs, 0, "horse-like")


# The match horse 382 got as the grasp benchmark perceives it: the head and neck a leg, a hind
# leg left out (it inherits "head" from the hindquarters, which hold the prototype's head).
_HORSE_PERM = ["head", "leg1", "body", "tail", "leg2", None, "leg3", "leg4"]


def test_a_member_and_a_left_out_part_that_would_exchange_tags_are_exchanged() -> None:
    from partgrasp.recognition import _annotate, _exchange_outliers, _tagging_match

    proto = default_ontology()["fourleg"]
    graph = _horse_like()
    before = [a.tag for a in _annotate(proto, _HORSE_PERM, graph)]
    assert before[1] == "leg" and before[5] == "head"
    # The head-like member and the leg-like hind leg form a blocking pair: the member is an
    # outlier of the legs.
    assert _exchange_outliers(graph, proto, _HORSE_PERM) == [(1, "leg")]
    # The tagging match, made again with the legs forbidden to it, gives the legs to the four
    # legs and the head to the head.
    perm = _tagging_match(graph, proto, list(_HORSE_PERM), 0.5)
    tags = [a.tag for a in _annotate(proto, perm, graph)]
    assert [i for i, t in enumerate(tags) if t == "leg"] == [4, 5, 6, 7]
    assert tags[1] == "head"


@pytest.mark.parametrize("case", ["leg-like member", "squat left-out part",
                                  "left-out part like the member", "hangs where no leg hangs"])
def test_no_exchange_without_a_blocking_pair(case: str) -> None:
    from partgrasp.recognition import _exchange_outliers, _tagging_match

    proto = default_ontology()["fourleg"]
    graph = {
        # The member is a leg: it prefers "leg" to the left-out part's "head".
        "leg-like member": lambda: _horse_like(head=(0.06, 3.5, 0.45)),
        # The left-out part is a bump, small and round: it prefers "head" to "leg".
        "squat left-out part": lambda: _horse_like(hind_leg=(0.01, 1.0, 0.2)),
        # With equal attributes the two preferences are opposite: never both.
        "left-out part like the member": lambda: _horse_like(hind_leg=(0.16, 1.6, 0.43)),
        # Leg-like, but hanging from the middle piece, where no leg hangs.
        "hangs where no leg hangs": lambda: _horse_like(
            edges=((0, 3), (0, 4), (3, 5), (3, 2), (2, 1), (2, 6), (2, 7))),
    }[case]()
    assert _exchange_outliers(graph, proto, _HORSE_PERM) == []
    # Nothing else constrains this match, so the tagging keeps it as it is.
    assert _tagging_match(graph, proto, list(_HORSE_PERM), 0.5) == _HORSE_PERM


def _bench_graspmap():
    import importlib.util

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_graspmap.py"
    spec = importlib.util.spec_from_file_location("bench_graspmap", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# Wolf 384's bushy tail (9 % of the area, elongation 3.4, 11.5 cm above the floor), as leg-like as
# its legs to the prototype, was a fifth leg with session 11's segmentation (three body pieces);
# with the trunk one part (segment's merge_body, session 12) it is tagged "tail".
@pytest.mark.parametrize("model", [381, 382, 383, 384, 385])
def test_the_shrec_fourlegs_legs_are_the_parts_that_reach_the_floor(model: int) -> None:
    # As the grasp benchmark perceives a fourleg (upright, 0.35 m long, segment + recognize
    # with the class given). Checked independently of the tags: standing upright, the legs are
    # the four parts that reach lowest (to 2.4 cm of the floor, wolf 384's lifted hind paws;
    # every other part of these five models stops 5 cm or more above it). On horse 382 the
    # head and neck (20 % of the surface) was a leg and a hind leg "head" until the exchange
    # test of the tagging.
    from conftest import shrec_path

    bench = _bench_graspmap()
    path = shrec_path(model)
    mesh = bench.shrec_mesh(str(path), bench.SHREC_MODELS["fourleg"][2][model], "fourleg")
    labels, tags = bench.shrec_parts(mesh, "fourleg")
    v, f = mesh.vertices, mesh.faces
    lowest = np.array([v[np.unique(f[labels == k])][:, 2].min() for k in range(len(tags))])
    legs = sorted(np.argsort(lowest)[:4].tolist())
    assert lowest[legs].max() < 0.03 and np.delete(lowest, legs).min() > 0.05
    assert [k for k, t in enumerate(tags) if t == "leg"] == legs, (tags, lowest.round(3))


@pytest.mark.parametrize("model", [381, 382, 383, 384, 385])
def test_with_the_trunk_in_one_part_the_shrec_fourlegs_legs_reach_the_floor(model: int) -> None:
    # The same check with segment(merge_body=True) (the trunk one part, the head cut at its neck;
    # 385 is left as it is). Before the mirror-pair rule 381 and 382 (no tail part) had a leg
    # tagged "tail", 383 a front leg "tail" and its tail a leg (384 too, before limb_hold).
    from conftest import shrec_path

    bench = _bench_graspmap()
    path = shrec_path(model)
    mesh = bench.shrec_mesh(str(path), bench.SHREC_MODELS["fourleg"][2][model], "fourleg")
    seg = partgrasp.segment(mesh, merge_body=True)
    rec = recognize(seg, override={"class": "fourleg"})
    tags = [rec.tag(k) for k in range(seg.n_parts)]
    labels = np.asarray(seg.face_labels)
    v, f = mesh.vertices, mesh.faces
    lowest = np.array([v[np.unique(f[labels == k])][:, 2].min() for k in range(seg.n_parts)])
    legs = sorted(np.argsort(lowest)[:4].tolist())
    assert lowest[legs].max() < 0.03 and np.delete(lowest, legs).min() > 0.05
    assert [k for k, t in enumerate(tags) if t == "leg"] == legs, (tags, lowest.round(3))


def test_a_cup_without_a_loop_gets_no_handle() -> None:
    # A tumbler: wall, inside and bottom, a tree of parts. No part closes a loop, so none is the
    # handle, whatever its attributes; the result says the prototype's handle is missing.
    a = np.array([[0, 0, 1], [0, 0, 1], [1, 1, 0]], dtype=float)
    attrs = np.array([[0.45, 1.5, 0.35], [0.40, 1.6, 0.45], [0.15, 1.0, 0.05]])
    rec = recognize(PartGraph(a, attrs, 0, "tumbler"), default_ontology(), exemplars=None,
                    override={"class": "cup"})
    assert rec.parts_tagged("handle") == []
    assert [p.tag for p in rec.parts] == ["body", "body", "body"]
    assert rec.missing == ("handle",) and rec.to_dict()["missing"] == ["handle"]
    assert rec.part_of("handle") is None


def test_override_resolves_symmetry_and_is_recorded() -> None:
    onto = default_ontology().subset(["table", "plier"])
    star = _star(4, 0.65, 2.7)
    rec = recognize(star, onto, exemplars=None)
    holder = rec.part_of("leg1")
    target = next(p.part for p in rec.parts if p.prototype_part == "leg3")
    forced = recognize(star, onto, exemplars=None, override={"parts": {"leg1": target}})
    assert forced.part_of("leg1") == target
    assert forced.parts[holder].prototype_part == "leg3"  # swapped, not duplicated
    assert forced.override == {"parts": {"leg1": target}}
    assert recognize(star, onto, exemplars=None, override={"class": "plier"}).object_class == "plier"
    with pytest.raises(InvalidInputError, match="no part 'arm1'"):
        recognize(star, onto, exemplars=None, override={"parts": {"arm1": 0}})
    with pytest.raises(InvalidInputError, match="not a part of the object"):
        recognize(star, onto, exemplars=None, override={"parts": {"leg1": 17}})
    with pytest.raises(InvalidInputError, match="no class 'boat'"):
        recognize(star, onto, exemplars=None, override={"class": "boat"})


def test_bad_part_graphs() -> None:
    with pytest.raises(InvalidInputError, match="non-empty square"):
        PartGraph(np.zeros((0, 0)), np.zeros((0, 3)))
    with pytest.raises(InvalidInputError, match="attributes must have shape"):
        PartGraph(np.zeros((2, 2)), np.zeros((3, 3)))
    one = PartGraph(np.zeros((1, 1)), [[1.0, 3.0, 0.5]], 0, "rod")
    assert recognize(one, exemplars=None).object_class in SHREC_CLASSES  # one node: handled


def test_exemplar_files_round_trip(tmp_path: Path) -> None:
    ex = ExemplarSet((_star(4, 0.65, 2.7),), ("table",))
    path = ex.save(tmp_path / "ex.json")
    back = ExemplarSet.load(path)
    assert back.classes == ("table",)
    np.testing.assert_array_equal(back.graphs[0].adjacency, ex.graphs[0].adjacency)
    (tmp_path / "bad.json").write_text('{"format": "partgrasp-exemplars", "exemplars": [{"class": "t"}]}')
    with pytest.raises(InvalidInputError, match=r"bad.json: exemplars\[0\]: missing field 'adjacency'"):
        ExemplarSet.load(tmp_path / "bad.json")


# -- the project's own objects (seeds the built-in exemplars were not built from) -------------
@pytest.mark.parametrize(("name", "seed", "tag"),
                         [("plier", 7, "handle"), ("fourleg", 7, "leg"), ("table", 8, "leg"),
                          ("cup", 7, "handle"), ("human", 7, "arm")])
def test_builtin_objects_are_recognised_and_tagged(name: str, seed: int, tag: str) -> None:
    obj = make_object(name, seed=seed)
    seg = partgrasp.segment(obj.to_mesh())
    rec = recognize(seg)
    assert rec.object_class == obj.object_class
    tagged = rec.parts_tagged(tag)
    assert tagged
    # Each part given the tag is, by the generator's ground truth, mostly that part.
    gt = np.asarray(obj.face_parts)
    for part in tagged:
        truth = obj.part_tags[np.bincount(gt[seg.face_labels == part]).argmax()]
        assert truth == tag, (part, truth)
    assert builtin_exemplars().classes.count(obj.object_class) == 5


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(10))
def test_builtin_cups_tag_their_handle_when_the_class_is_given(seed) -> None:
    # How ``partgrasp run`` perceives a config's cup (class given). Seeds 6 and 9 are recognised
    # as pliers on their own; forced to "cup", their handle was tagged on a body piece.
    obj = make_object("cup", seed=seed)
    seg = partgrasp.segment(obj.to_mesh())
    rec = recognize(seg, override={"class": "cup"})
    tagged = rec.parts_tagged("handle")
    assert tagged, seed
    gt = np.asarray(obj.face_parts)
    for part in tagged:
        truth = obj.part_tags[np.bincount(gt[seg.face_labels == part]).argmax()]
        assert truth == "handle", (seed, part, truth)
