"""Part segmentation: properties on the project's own objects (ground-truth parts known), SHREC'07
models where present, invariance, and bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from partgrasp.errors import GeometryError, InvalidInputError
from partgrasp.mesh import Mesh, load_mesh
from partgrasp.objects import make_object
from partgrasp.segmentation import segment

from conftest import shrec_path


def _majority(labels: np.ndarray, mask: np.ndarray, area: np.ndarray) -> tuple[int, float]:
    """Label covering most of the area under a mask, and the share of that area it covers."""
    counts = np.bincount(labels[mask], weights=area[mask])
    return int(counts.argmax()), float(counts.max() / area[mask].sum())


def _gt_parts(obj, tag):
    return [i for i, t in enumerate(obj.part_tags) if t == tag]


def test_table_is_a_top_and_four_legs():
    obj = make_object("table")
    seg = segment(obj.to_mesh())
    area = obj.to_mesh().face_areas()
    top, share = _majority(seg.face_labels, obj.face_parts == _gt_parts(obj, "top")[0], area)
    assert share > 0.75
    legs = []
    for leg in _gt_parts(obj, "leg"):
        label, share = _majority(seg.face_labels, obj.face_parts == leg, area)
        # The minimum-cut refinement moves each leg's boundary from μ's isoline, which left
        # about 10% of the leg (and a corner of the top) in the top's part, onto the crease.
        assert share > 0.99, f"leg {leg}: only {share:.0%} of its faces in one part"
        legs.append(label)
    assert len(set(legs)) == 4 and top not in legs
    assert seg.n_parts == 5
    assert seg.adjacency()[top, legs].tolist() == [1, 1, 1, 1]


def test_cup_handle_is_its_own_part_and_closes_a_loop():
    obj = make_object("cup")
    seg = segment(obj.to_mesh())
    area = obj.to_mesh().face_areas()
    handle, share = _majority(seg.face_labels, obj.face_parts == _gt_parts(obj, "handle")[0], area)
    body, _ = _majority(seg.face_labels, obj.face_parts == _gt_parts(obj, "body")[0], area)
    assert share > 0.8 and handle != body
    assert seg.cycle_rank == 1  # genus 1 survives as a loop of the part graph


# Tags whose ground-truth parts must come out as distinct parts (each covering most of its area).
_EXPECTED = {
    "table": ("top", "leg"),
    "cup": ("body", "handle"),
    "chair": ("seat", "back", "leg"),
    "plier": ("handle", "jaw"),
    "fourleg": ("body", "leg", "head", "tail"),
    "human": ("upper_body", "arm", "leg"),  # head and lower body may join the torso
}
# Seeds measured to fail with the default filter (known defects, reported; strict xfail, so a fix
# shows up). With geodesic="fast_marching_idt" and junction_test="cut" (the defaults since
# session 11) fourleg 9 failed until session 12: a hind leg's junction scored 0.25 on the
# isoline its refused cut left (PartOptions.junction_cut_refused_on_cut, see the test below).
# With fast-marching μ and the isoline test (sessions 8-10) chair 8 (a leg junction judged
# creaseless) and fourleg 1 (its tail too short for the narrowing rule, fewer levels than a
# persistent tip; narrowing_elongation now gives it its part) failed; heat failed chair 8,
# plier 2, fourlegs 1, 8. Cups 4 and 9 failed until resolve_loop_crossings (session 8).
_KNOWN_FAILURES = {
    "table": set(), "cup": set(), "chair": set(), "plier": set(),
    "fourleg": set(), "human": set(),
}


def _seed_cases():
    for name in _EXPECTED:
        for seed in range(10):
            marks = [pytest.mark.slow] if seed else []
            if seed in _KNOWN_FAILURES[name]:
                marks.append(pytest.mark.xfail(reason=f"known defect: {name} seed {seed}",
                                               strict=True))
            yield pytest.param(name, seed, marks=marks, id=f"{name}-{seed}")


@pytest.mark.parametrize(("name", "seed"), list(_seed_cases()))
def test_builtin_objects_keep_their_parts(name, seed):
    obj = make_object(name, seed=seed)
    mesh = obj.to_mesh()
    seg = segment(mesh)
    area = mesh.face_areas()
    labels = []
    for gt, tag in enumerate(obj.part_tags):
        if tag not in _EXPECTED[name]:
            continue
        label, share = _majority(seg.face_labels, obj.face_parts == gt, area)
        assert share > 0.5, f"{tag} (part {gt}): only {share:.0%} of its area in one part"
        labels.append(label)
    assert len(set(labels)) == len(labels), f"expected parts share a label: {labels}"
    if name == "table":
        assert seg.n_parts == 5
    if name == "cup":  # body + handle, and the handle's loop
        assert seg.n_parts == 2 and seg.cycle_rank == 1


@pytest.mark.parametrize("on_cut", [True, False])
def test_a_limb_whose_cut_is_refused_is_judged_on_that_cut(on_cut, monkeypatch):
    # Built-in fourleg 9: one hind leg's crease passes within a face of the border of the
    # filter's rump part (the tail's part reaches down the rump), so the cut along it would make
    # the leg adjacent to the rump; refine_boundaries refuses such a cut and the junction test,
    # which takes the cuts in turn as refine_boundaries does, read the leg's junction on the
    # isoline the refusal kept: 0.246 (threshold 0.4), and the leg joined the body. The refusal
    # is about the labels, not the crease: with junction_cut_refused_on_cut the junction is
    # also read on the refused cut (0.521) and the leg keeps its part. The same cut is refused
    # with the other hind leg's cut taken first or not at all (session 12).
    import partgrasp._core.reeb as core_reeb

    make_options = core_reeb.PartOptions

    def options():
        opts = make_options()
        opts.junction_cut_refused_on_cut = on_cut
        return opts

    monkeypatch.setattr(core_reeb, "PartOptions", options)
    obj = make_object("fourleg", seed=9)
    mesh = obj.to_mesh()
    seg = segment(mesh)
    area = mesh.face_areas()
    body, = _gt_parts(obj, "body")
    body_label, _ = _majority(seg.face_labels, obj.face_parts == body, area)
    legs = []
    for leg in _gt_parts(obj, "leg"):
        label, share = _majority(seg.face_labels, obj.face_parts == leg, area)
        assert share > 0.9
        legs.append(label)
    assert (body_label not in legs) == on_cut
    assert len(set(legs) - {body_label}) == (4 if on_cut else 3)
    assert seg.n_parts == (7 if on_cut else 6)
    merged = [line for line in seg.params["merge_log"] if "[6-23]" in line and "flat" in line]
    assert bool(merged) != on_cut  # off: the leg's junction (levels 6-23) merged as creaseless


@pytest.mark.parametrize("elongation", [True, False])
def test_a_short_tail_beside_long_legs_is_a_part_when_elongated(elongation):
    # Experiment 2's robot horse (fourleg seed 3, legs 0.08): its 0.045 m tail spans 6 of 24
    # levels above the narrowing at its base, fewer than a persistent tip (0.34 of them), because
    # the longer legs stretch μ's range; so the narrowing rule's level gate left it in the body
    # (six parts, no tail, with either μ and either junction test). The branch is longer than
    # its base is wide, which narrowing_elongation reads; without it the tail stays in the body.
    obj = make_object("fourleg", seed=3, leg_length=0.08)
    mesh = obj.to_mesh()
    seg = segment(mesh, narrowing_elongation=elongation)
    area = mesh.face_areas()
    tail, = _gt_parts(obj, "tail")
    body, = _gt_parts(obj, "body")
    tail_label, share = _majority(seg.face_labels, obj.face_parts == tail, area)
    body_label, _ = _majority(seg.face_labels, obj.face_parts == body, area)
    assert share > 0.9
    assert (tail_label != body_label) == elongation
    assert seg.n_parts == (7 if elongation else 6)


def _shared_expected_parts(obj, seg, area):
    """Pairs of expected ground-truth parts whose majority part is the same one."""
    tags = _EXPECTED[obj.name]
    major = {gt: _majority(seg.face_labels, obj.face_parts == gt, area)[0]
             for gt, tag in enumerate(obj.part_tags) if tag in tags}
    return {(a, b) for a in major for b in major if a < b and major[a] == major[b]}


@pytest.mark.slow
@pytest.mark.parametrize(("name", "seed"), [("table", 8), ("chair", 4)])
def test_intrinsic_delaunay_mu_segments_like_the_exact_mu(name, seed, monkeypatch):
    # With the isoline junction test (sessions 5-10), built-in table 8 and chair 4 kept their
    # parts with fast-marching μ but not with geodesic="fast_marching_idt" (session 9). The intrinsic Delaunay μ is not to blame:
    # μ from exact polyhedral geodesics (MMP) at the same bases segments both the same way
    # (session 10, benchmarks/bench_seg_exact_mu.py: on all 60 built-ins the iDT and exact μ
    # keep the parts of the same 56, fast marching's 58 include these two). Table 8: a 0.2%
    # piece forms at level 6 where a leg meets the top's corner, and the region it joins (that
    # corner and the leg's upper end) is kept by a crease score of 0.41 against the 0.4
    # threshold, a sixth part; chair 4: the seat/back junction scores 0.374 with exact μ, 0.375
    # with iDT μ and 0.437 with fast marching's (threshold 0.4), so only fast marching keeps the
    # back. A change that brought the iDT's μ back to fast marching's segmentation here would be
    # tuning to fast marching's error.
    pg = pytest.importorskip("pygeodesic.geodesic", reason="pygeodesic is a bench dependency")
    import partgrasp.segmentation as segmentation
    from partgrasp.geodesic import integral_geodesic, vertex_areas

    def exact_mu(mesh, **kwargs):
        ig = integral_geodesic(mesh, **kwargs)
        algo = pg.PyGeodesicAlgorithmExact(mesh.vertices, mesh.faces.astype(np.int32))
        d = np.stack([np.asarray(algo.geodesicDistances(np.array([b], dtype=np.int32), None)[0])
                      for b in ig.bases], axis=1)
        # Each base weighted by the area of its exact geodesic Voronoi cell (bench_mu_accuracy).
        weights = np.bincount(np.argmin(d, axis=1), weights=vertex_areas(mesh),
                              minlength=d.shape[1])
        raw = d @ weights
        return dataclasses.replace(ig, mu=(raw - raw.min()) / (raw.max() - raw.min()), mu_raw=raw)

    obj = make_object(name, seed=seed)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    idt = segment(mesh, geodesic="fast_marching_idt")
    monkeypatch.setattr(segmentation, "integral_geodesic", exact_mu)
    exact = segment(mesh, geodesic="fast_marching_idt")  # the iDT's bases, exact distances
    assert idt.n_parts == exact.n_parts
    assert _shared_expected_parts(obj, idt, area) == _shared_expected_parts(obj, exact, area)
    # The partitions themselves: measured 0.9997 (table 8) and 0.960 (chair 4; two legs reach
    # 2% further up with the exact μ), each part mapped to its majority part.
    assert _partition_agreement(idt.face_labels, exact.face_labels, area) > 0.9


@pytest.mark.parametrize("geodesic", ["fast_marching", "fast_marching_idt"])
def test_a_junction_judged_on_its_cut_does_not_move_with_mu(geodesic):
    # Built-in chair 4's seat/back junction scores 0.437 (fast marching) and 0.375 (iDT) on μ's
    # isoline against the 0.4 threshold, so only fast marching keeps the back (session 10). On the
    # minimum cuts (junction_test="cut"), which lie on the crease wherever the level boundary
    # fell, every kept junction scores over 1 with either μ and every merged one under 0.1, and
    # the back, the seat and the legs are distinct parts. (Each pair's own cut from the filter's
    # labels, tried in session 11, kept the seat's two halves with iDT μ at 0.50: two cuts on one
    # crease.)
    obj = make_object("chair", seed=4)
    mesh = obj.to_mesh()
    seg = segment(mesh, geodesic=geodesic, junction_test="cut")
    area = mesh.face_areas()
    labels = [_majority(seg.face_labels, obj.face_parts == gt, area)[0]
              for gt, tag in enumerate(obj.part_tags) if tag in _EXPECTED["chair"]]
    assert len(set(labels)) == len(labels)
    kept = [float(line.rsplit(" ", 1)[1]) for line in seg.params["merge_log"]
            if line.startswith("kept (crease)")]
    assert kept and min(kept) > 1.0
    flat = [float(line.rsplit(" ", 1)[1]) for line in seg.params["merge_log"]
            if line.startswith("flat junction")]
    assert all(score < 0.1 for score in flat)


def _partition_agreement(a, b, area):
    """Share of the area on which two partitions match (each part mapped to its majority part
    in the other), the smaller of the two directions."""
    def one(x, y):
        return sum(np.bincount(y[x == v], weights=area[x == v]).max() for v in np.unique(x))
    return min(one(a, b), one(b, a)) / area.sum()

def test_a_merge_follows_the_branch_it_continues():
    # With fast-marching μ the cup's handle rejoins the body through a thin region that is a side
    # branch of a wide body strip; joining every branch of that merge fused handle and body.
    obj = make_object("cup")
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    handle = obj.face_parts == _gt_parts(obj, "handle")[0]
    body = obj.face_parts == _gt_parts(obj, "body")[0]
    fused = segment(mesh, geodesic="fast_marching", merge_follows_continuations=False)
    assert fused.n_parts == 1
    seg = segment(mesh, geodesic="fast_marching")
    h, share = _majority(seg.face_labels, handle, area)
    b, _ = _majority(seg.face_labels, body, area)
    assert share > 0.8 and h != b and seg.cycle_rank == 1


def test_a_loop_closing_in_a_splitting_band_keeps_the_handle():
    # Built-in cup 4 at 24 levels: one Reeb node (level 9) is where the handle's lower arm rejoins
    # the body band and where the handle's top branches off it. Read as two events, the arm and
    # the top are one handle; otherwise the top (1.0 %) was absorbed as small and the arm merged
    # across the creaseless ring where it ends inside the handle (crease/length 0.26).
    obj = make_object("cup", seed=4)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    handle = obj.face_parts == _gt_parts(obj, "handle")[0]
    body = obj.face_parts == _gt_parts(obj, "body")[0]
    # The defect, as measured: fast-marching μ and the isoline junction test (the defaults). The
    # cut test (session 11) keeps the handle there even without the rule.
    off = segment(mesh, resolve_loop_crossings=False, geodesic="fast_marching",
                  junction_test="isoline")
    assert off.n_parts == 1 and off.cycle_rank == 0
    seg = segment(mesh)
    assert seg.params["resolve_loop_crossings"] is True
    assert any(line.startswith("loop crossing at level 9") for line in seg.params["merge_log"])
    h, share = _majority(seg.face_labels, handle, area)
    b, _ = _majority(seg.face_labels, body, area)
    # The node's own faces (the handle's inner side there, a quarter of it) stay with the body.
    assert share > 0.6 and h != b
    assert seg.n_parts == 2 and seg.cycle_rank == 1  # the two edges at the node are one junction


@pytest.mark.parametrize("seed", [2, 3])
def test_loop_crossings_leave_genus_zero_shapes_alone(seed):
    # Built-in tables 2 and 3 have a Reeb node with two lower and two upper neighbours, but a
    # table has no loop, so no edge lies on a Reeb cycle and the rule must not fire.
    mesh = make_object("table", seed=seed).to_mesh()
    on, off = segment(mesh), segment(mesh, resolve_loop_crossings=False)
    assert np.array_equal(on.face_labels, off.face_labels)
    assert not any(line.startswith("loop crossing") for line in on.params["merge_log"])


def test_creaseless_merges_keep_two_tips_apart():
    # With fast-marching μ the built-in human's hip creases lie along the isoline above the
    # crotch, not along the legs' own junctions, so the concavity criterion merged both legs into
    # the crotch region: one part holding two maxima of μ. flat_merge_keeps_tips_apart forbids it.
    obj = make_object("human", seed=0)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    legs = _gt_parts(obj, "leg")

    def leg_labels(seg):
        return [_majority(seg.face_labels, obj.face_parts == g, area)[0] for g in legs]

    # Creases go to the nearest junction here (concavity_girth_exponent=0): scaled by girth, the
    # hip creases go to the legs' own junctions and the legs stay apart without the tip rule too.
    # So does merge_one_level_parts (the one-band crotch region then joins the part below, and
    # the legs' junctions move), so it is off here too, to isolate the tip rule.
    fused = segment(mesh, geodesic="fast_marching", flat_merge_keeps_tips_apart=False,
                    concavity_girth_exponent=0.0, merge_one_level_parts=False)
    assert len(set(leg_labels(fused))) == 1
    assert len(set(leg_labels(segment(mesh, geodesic="fast_marching",
                                      flat_merge_keeps_tips_apart=False,
                                      concavity_girth_exponent=0.0)))) == 2
    seg = segment(mesh, geodesic="fast_marching", concavity_girth_exponent=0.0,
                  merge_one_level_parts=False)
    assert len(set(leg_labels(seg))) == 2
    by_girth = segment(mesh, geodesic="fast_marching", flat_merge_keeps_tips_apart=False)
    assert len(set(leg_labels(by_girth))) == 2
    assert seg.params["flat_merge_keeps_tips_apart"] is True
    assert seg.params["merged_flat_junctions"] < fused.params["merged_flat_junctions"]
    # The merge log has one line per merge, and names the junction the tip rule kept.
    log = seg.params["merge_log"]
    assert sum(line.startswith("flat junction") for line in log) == seg.params[
        "merged_flat_junctions"]
    assert any(line.startswith("kept (tips)") for line in log)


def test_a_narrowing_continuation_starts_a_part():
    # Built-in fourleg seed 3: the tail leaves the rump without a split of the level set (one
    # component in, one out), so without the narrowing rule it stays in the body's part.
    obj = make_object("fourleg", seed=3)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    tail = obj.face_parts == _gt_parts(obj, "tail")[0]
    body = obj.face_parts == _gt_parts(obj, "body")[0]

    def apart(seg):
        return _majority(seg.face_labels, tail, area)[0] != _majority(seg.face_labels, body,
                                                                       area)[0]

    assert not apart(segment(mesh, narrowing_ratio=0.0))
    seg = segment(mesh)
    assert apart(seg) and seg.params["narrowing_ratio"] == pytest.approx(2.0)
    with pytest.raises(InvalidInputError, match="narrowing_ratio"):
        segment(mesh, narrowing_ratio=0.5)


def test_only_persistent_maxima_are_tips():
    # A table top's corners are maxima of μ of 1-3 levels' persistence; counted as tips they
    # keep the halves of the top apart (fast-marching μ, table seed 2: nine parts).
    mesh = make_object("table", seed=2).to_mesh()
    every = segment(mesh, geodesic="fast_marching", tip_persistence=0.0)
    seg = segment(mesh, geodesic="fast_marching")
    assert every.n_parts > 5
    assert seg.n_parts == 5 and seg.params["tip_persistence"] == pytest.approx(0.34)


def test_cup_inside_and_outside_are_one_part():
    obj = make_object("cup")
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    body = obj.face_parts == _gt_parts(obj, "body")[0]
    # Without the thin-wall rule μ's level sets split the body at the rim into inside and outside.
    split = segment(mesh, thin_wall_share=0.0)
    assert _majority(split.face_labels, body, area)[1] < 0.9
    seg = segment(mesh)
    assert _majority(seg.face_labels, body, area)[1] > 0.99
    assert seg.params["merged_thin_walls"] >= 1


def test_cpu_timings_per_stage():
    seg = segment(make_object("torus").to_mesh())
    assert set(seg.cpu_timings) == set(seg.timings)
    assert all(v >= 0.0 for v in seg.cpu_timings.values())
    assert seg.cpu_timings["total"] >= seg.cpu_timings["mu"]


def test_sphere_is_one_part():
    obj = make_object("sphere")
    seg = segment(obj.to_mesh())
    assert seg.n_parts == 1 and seg.params["flat_mu"]
    assert (seg.face_labels == 0).all()


@pytest.mark.parametrize("name", ["cup", "table", "chair", "plier", "fourleg", "human", "torus"])
def test_labels_and_attributes_are_consistent(name):
    mesh = make_object(name).to_mesh()
    seg = segment(mesh)
    assert seg.face_labels.shape == (mesh.n_faces,) and seg.vertex_labels.shape == (mesh.n_vertices,)
    assert set(np.unique(seg.face_labels)) <= set(range(seg.n_parts))
    assert sum(p.relative_area for p in seg.parts) == pytest.approx(1.0)
    assert all(p.relative_area >= 0.01 - 1e-9 for p in seg.parts)  # tiny regions do not survive
    assert [p.area for p in seg.parts] == sorted((p.area for p in seg.parts), reverse=True)
    assert seg.mu.min() == 0.0 and seg.mu.max() == pytest.approx(1.0)
    assert seg.reeb.node_area.sum() == pytest.approx(mesh.area)
    for key in ("validate", "decimate", "mu", "transfer", "reeb", "merge", "total"):
        assert seg.timings[key] >= 0.0


def test_rotation_and_scale_invariance():
    mesh = make_object("table").to_mesh()
    a = segment(mesh)
    c, s = np.cos(0.7), np.sin(0.7)
    X = np.array([[c, -s, 0, 0.3], [s, c, 0, -1.0], [0, 0, 1, 2.0], [0, 0, 0, 1]])
    X[:3, :3] = X[:3, :3] @ np.array([[1, 0, 0], [0, np.cos(1.1), -np.sin(1.1)],
                                      [0, np.sin(1.1), np.cos(1.1)]]) * 7.5
    b = segment(mesh.transformed(X))
    np.testing.assert_allclose(a.mu, b.mu, atol=0.02)  # μ itself is invariant
    assert a.n_parts == b.n_parts
    # Same partition up to relabelling: every part of a maps onto one part of b.
    area = mesh.face_areas()
    agree = sum(
        np.bincount(b.face_labels[a.face_labels == p], weights=area[a.face_labels == p]).max()
        for p in range(a.n_parts)
    )
    assert agree / area.sum() > 0.97


def test_deterministic():
    mesh = make_object("chair").to_mesh()
    np.testing.assert_array_equal(segment(mesh).face_labels, segment(mesh).face_labels)


def test_progress_messages():
    seen = []
    segment(make_object("torus").to_mesh(), progress=seen.append)
    assert seen[0] == "validate" and any("Reeb" in m for m in seen)


@pytest.mark.parametrize("model_id", [1, 2])
def test_shrec_human_limbs_are_parts(model_id):
    mesh = load_mesh(shrec_path(model_id))
    seg = segment(mesh)
    assert 4 <= seg.n_parts <= 9
    # Extremities (feet, hands) lie in parts other than the one holding the body's centre.
    centre = int(np.argmin(seg.mu))
    core = seg.vertex_labels[centre]
    far = seg.mu > 0.95
    assert (seg.vertex_labels[far] != core).mean() > 0.9


def test_a_split_survives_the_absorption_of_a_small_branch():
    # Built-in table seed 1: a leg starts a part at a split beside a small cap of the top's
    # corner; once the cap was absorbed as too small, the leg became a continuation of the top
    # (without the narrowing rule, which now separates it by the girth drop alone).
    obj = make_object("table", seed=1)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    # With heat μ (the default before session 8): fast-marching μ forms no such cap here. And
    # with the isoline junction test, as measured then (the cut test keeps the leg anyway).
    old = {"geodesic": "heat", "junction_test": "isoline"}
    lost = segment(mesh, narrowing_ratio=0.0, **old)
    seg = segment(mesh, splits_count_absorbed=True, narrowing_ratio=0.0, **old)
    assert lost.n_parts == 4 and seg.n_parts == 5 and segment(mesh, **old).n_parts == 5
    assert segment(mesh).n_parts == 5
    assert seg.params["splits_count_absorbed"] is True
    legs = [_majority(seg.face_labels, obj.face_parts == g, area) for g in _gt_parts(obj, "leg")]
    assert len({label for label, _ in legs}) == 4 and min(share for _, share in legs) > 0.8


def test_absorbing_a_corner_cap_keeps_the_leg_beside_it():
    # SHREC'07 table 145 with fast-marching μ: a leg starts a part at a split beside a small cap of
    # the top's corner; once the cap was absorbed the leg became a continuation of the top.
    mesh = load_mesh(shrec_path(145))
    # The narrowing rule (default) separates that leg by the girth drop alone.
    lost = segment(mesh, geodesic="fast_marching", narrowing_ratio=0.0)
    seg = segment(mesh, geodesic="fast_marching", splits_count_absorbed=True, narrowing_ratio=0.0)
    assert lost.n_parts == 4
    assert seg.n_parts == 5 and sorted(p.relative_area for p in seg.parts)[0] > 0.04
    narrowed = segment(mesh, geodesic="fast_marching")
    assert narrowed.n_parts == 5 and sorted(p.relative_area for p in narrowed.parts)[0] > 0.04


def test_a_one_level_part_joins_the_part_below():
    # SHREC'07 human 4 with fast-marching μ: the saddle where head and arms leave the shoulders
    # lies just below a band boundary, so the shoulders split one band early and leave one-band
    # pieces (μ range 5/24-6/24) as parts of their own; with exact μ the saddle lies above it.
    # The merge filter's own parts (μ ranges of whole Reeb nodes), before the limb step and the
    # boundary refinement move faces across band boundaries.
    mesh = load_mesh(shrec_path(4))
    band = 1.0 / 24
    off = segment(mesh, geodesic="fast_marching", merge_one_level_parts=False,
                  refine_boundaries=False, extend_limbs=False)
    one_band = [p for p in off.parts if p.mu_range[1] - p.mu_range[0] <= band + 1e-9
                and p.mu_range[0] > 0]
    assert len(one_band) >= 2 and min(p.relative_area for p in one_band) > 0.01
    seg = segment(mesh, geodesic="fast_marching", refine_boundaries=False, extend_limbs=False)
    assert seg.params["merge_one_level_parts"] is True
    assert seg.n_parts == off.n_parts - len(one_band)
    assert not [p for p in seg.parts if p.mu_range[1] - p.mu_range[0] <= band + 1e-9
                and p.mu_range[0] > 0]


@pytest.mark.parametrize("geodesic", ["heat", "fast_marching"])
def test_a_rim_band_does_not_keep_a_cups_inside_from_its_outside(geodesic):
    # SHREC'07 cup 21: the band round its rounded rim is a part of its own, so the inside and
    # outside (across the wall from each other) are not adjacent and the thin-wall rule alone
    # leaves the body in three parts.
    # (The filter's parts: the boundary refinement moves the rim band's boundaries.)
    mesh = load_mesh(shrec_path(21))
    off = segment(mesh, geodesic=geodesic, thin_wall_bridge_thickness=0.0,
                  refine_boundaries=False)
    assert max(p.relative_area for p in off.parts) < 0.5
    seg = segment(mesh, geodesic=geodesic)
    assert any("via band" in line for line in seg.params["merge_log"])
    assert seg.n_parts == 2 and seg.parts[0].relative_area > 0.9 and seg.cycle_rank >= 1


@pytest.mark.parametrize("model_id", [21, 22])
def test_shrec_cups_keep_their_loop(model_id):
    seg = segment(load_mesh(shrec_path(model_id)))
    assert seg.cycle_rank >= 1


def test_open_mesh_is_a_clear_error():
    obj = make_object("cup")
    mesh = Mesh(obj.vertices, obj.faces[1:], source="builtin:cup (cut)")
    with pytest.raises(GeometryError, match=r"(?s)builtin:cup \(cut\).*boundary"):
        segment(mesh)


def test_one_triangle_is_a_clear_error():
    tri = Mesh(np.eye(3), [[0, 1, 2]], source="one.off")
    with pytest.raises(GeometryError, match="one.off"):
        segment(tri)


def test_two_components_are_a_clear_error():
    obj = make_object("box")
    v = np.vstack([obj.vertices, obj.vertices + 1.0])
    f = np.vstack([obj.faces, obj.faces + len(obj.vertices)])
    with pytest.raises(GeometryError, match="components"):
        segment(Mesh(v, f))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"levels": 0}, "levels must be an integer >= 1"),
        ({"n_bases": 1.5}, "n_bases must be an integer"),
        ({"analysis_vertices": 2}, "analysis_vertices must be 0 or at least 4"),
        ({"min_part_area": 2.0}, "min_part_area"),
        ({"dominance_ratio": 0.5}, "dominance_ratio"),
        ({"thin_wall_share": 2.0}, "thin_wall_share"),
        ({"thin_wall_bridge_thickness": -0.1}, "thin_wall_bridge_thickness"),
        ({"tip_persistence": -0.1}, "tip_persistence"),
        ({"junction_test": "both"}, "junction_test must be 'isoline' or 'cut'"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        segment(make_object("box").to_mesh(), **kwargs)


def test_not_a_mesh():
    with pytest.raises(InvalidInputError, match="expected a partgrasp Mesh"):
        segment(np.zeros((3, 3)))  # type: ignore[arg-type]
