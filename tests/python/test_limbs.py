"""Limb boundaries moved up to where the limb flares into its parent (partgrasp.limbs)."""

from __future__ import annotations

import math
from pathlib import Path

import manifold3d as m3d
import numpy as np
import pytest

from conftest import fourleg_head_and_tail
from partgrasp import objects
from partgrasp.limbs import extend_limbs, hold_limbs, isoline_lengths
from partgrasp.mesh import Mesh, load_mesh
from partgrasp.metrics import read_seg
from partgrasp.segmentation import segment

SHREC = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "shrec07-dev"


def _mesh(solid) -> Mesh:
    out = solid.refine_to_length(0.04).to_mesh()
    return Mesh(np.asarray(out.vert_properties[:, :3], dtype=np.float64),
                np.asarray(out.tri_verts, dtype=np.int64))


def _bench(head: bool = False) -> Mesh:
    """A slab (z in [0, 0.6]) on two round legs (radius 0.15, z in [-1, 0]); with ``head`` a
    ball of radius 0.3 on a neck of radius 0.1 on top of it (z from 0.6 to about 1.45)."""
    solid = m3d.Manifold.cube([2.0, 1.0, 0.6], center=True).translate([0, 0, 0.3])
    for x in (-0.6, 0.6):
        solid = solid + m3d.Manifold.cylinder(1.0, 0.15, 0.15, 32).translate([x, 0, -1.0])
    if head:
        solid = solid + m3d.Manifold.cylinder(0.6, 0.1, 0.1, 24).translate([0, 0, 0.55])
        solid = solid + m3d.Manifold.sphere(0.3, 32).translate([0, 0, 1.35])
    return _mesh(solid)


def _labels(mesh: Mesh, leg_top: float, head_from: float | None = None) -> np.ndarray:
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = np.zeros(mesh.n_faces, dtype=np.int64)
    labels[(c[:, 2] < leg_top) & (c[:, 0] < 0)] = 1
    labels[(c[:, 2] < leg_top) & (c[:, 0] > 0)] = 2
    if head_from is not None:
        labels[c[:, 2] > head_from] = 3
    return labels


def test_isoline_lengths_of_a_cylinder_are_its_circumference():
    mesh = _mesh(m3d.Manifold.cylinder(2.0, 0.25, 0.25, 64))
    z = mesh.vertices[:, 2] + 0.0123  # levels off the refined mesh's vertex rows
    p = isoline_lengths(mesh.vertices, mesh.faces, z, 0.1, 19)
    circumference = 64 * 2 * 0.25 * np.sin(np.pi / 64)  # the inscribed polygon's (float32 points)
    assert np.allclose(p, circumference, rtol=1e-6, atol=0)


def test_a_leg_cut_low_grows_to_where_it_meets_the_body():
    mesh = _bench()
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels(mesh, leg_top=-0.7)
    out = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    moved = out.face_labels != labels
    for leg in (1, 2):
        mine = out.face_labels == leg
        # The legs' side walls end at z = 0 (edges 0.04 long) ...
        assert c[mine, 2].max() > -0.05, out.log
    # ... and nothing of the slab is taken, not even its underside round a leg (z = 0).
    assert not (moved & (c[:, 2] > -1e-9)).any(), out.log
    assert np.all(labels[moved] == 0) and out.moved_faces == int(moved.sum())


def test_a_parent_keeps_its_share_over_all_its_limbs():
    # Each leg's flare ring holds about 7 % of the slab. With max_take 0.1 either leg alone may
    # take it, both together may not: the budget is the slab's, so the second leg stops short.
    mesh = _bench()
    area = mesh.face_areas()
    labels = _labels(mesh, leg_top=-0.7)
    out = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2], max_take=0.1)
    before, after = area[labels == 0].sum(), area[out.face_labels == 0].sum()
    assert 0.9 * before - 1e-12 <= after < 0.93 * before, out.log
    assert "stopped short" in out.log[1] and "stopped short" not in out.log[0], out.log
    # A flare ring holding more than max_take of the parent: the parent is no body, the leg
    # keeps its boundary.
    out = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2], max_take=0.05)
    assert out.moved_faces == 0 and all("flare ring holds" in line for line in out.log), out.log


def test_a_limb_on_a_smaller_piece_keeps_its_boundary():
    # The left leg cut in two by the filter: its foot (z < -0.7) hangs from its upper piece
    # (-0.7 < z < -0.4), smaller than the foot; the foot must not eat it away.
    mesh = _bench()
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels(mesh, leg_top=-0.7)
    labels[(labels == 0) & (c[:, 0] < 0) & (c[:, 2] < -0.4)] = 3
    out = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    assert np.array_equal(out.face_labels == 1, labels == 1), out.log
    assert "limb 1 of 3: kept (its parent is smaller than it)" in out.log


def test_a_parent_in_two_pieces_still_takes_its_limbs_faces():
    # A band across the slab's middle is another part, leaving the slab (part 0) in two
    # pieces, one per leg: not splitting it further is what counts, not its being whole.
    mesh = _bench()
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels(mesh, leg_top=-0.7)
    labels[(labels == 0) & (np.abs(c[:, 0]) < 0.1)] = 3
    out = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    for leg in (1, 2):
        assert c[out.face_labels == leg, 2].max() > -0.05, out.log


def test_a_limb_with_too_few_rings_is_left_alone():
    # A coarse mesh: edges as long as the limb, so fewer rings than the smoothing needs.
    solid = m3d.Manifold.cube([2.0, 1.0, 0.6], center=True).translate([0, 0, 0.3])
    for x in (-0.6, 0.6):
        solid = solid + m3d.Manifold.cylinder(1.0, 0.15, 0.15, 6).translate([x, 0, -1.0])
    out = solid.to_mesh()
    mesh = Mesh(np.asarray(out.vert_properties[:, :3], dtype=np.float64),
                np.asarray(out.tri_verts, dtype=np.int64))
    labels = _labels(mesh, leg_top=-0.9)  # the legs' end caps: one ring of edges across
    res = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    assert res.moved_faces == 0 and np.array_equal(res.face_labels, labels)
    assert len(res.log) == 2 and all("too few rings" in line for line in res.log), res.log


def test_isoline_lengths_count_a_level_along_mesh_edges_once_and_no_level_below_zero():
    mesh = _mesh(m3d.Manifold.cylinder(2.0, 0.25, 0.25, 64))
    z = mesh.vertices[:, 2]
    rows = np.unique(np.round(z, 6))
    step = float(rows[1] - rows[0])  # levels on the vertex rows, along mesh edges
    circumference = 64 * 2 * 0.25 * np.sin(np.pi / 64)
    p = isoline_lengths(mesh.vertices, mesh.faces, z, step, 3)
    assert np.allclose(p, circumference, rtol=1e-5, atol=0), p
    # Values below zero: their levels are not counted (and do not wrap to the array's end).
    p = isoline_lengths(mesh.vertices, mesh.faces, z - 1.0 + 0.0123, 0.1, 9)
    assert np.allclose(p, circumference, rtol=1e-6, atol=0), p
    with pytest.raises(ValueError, match="step"):
        isoline_lengths(mesh.vertices, mesh.faces, z, 0.0, 3)


def test_a_head_on_a_neck_keeps_its_boundary():
    # The head is cut where its ball meets the neck; beyond that the ring is the neck's, far
    # shorter than the ball's: a bulge, not a limb cut short, so it stays.
    mesh = _bench(head=True)
    labels = _labels(mesh, leg_top=-0.7, head_from=1.1)
    mu = np.abs(mesh.vertices[:, 2] - 0.3)
    out = extend_limbs(mesh.vertices, mesh.faces, labels, mu)
    assert np.array_equal(out.face_labels == 3, labels == 3), out.log
    assert any(line.startswith("limb 3") and "narrows" in line for line in out.log), out.log
    # The legs still grow.
    assert ((out.face_labels == 1) & (labels == 0)).any()


def test_a_limb_stops_before_it_would_border_a_third_part():
    mesh = _bench()
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels(mesh, leg_top=-0.7)
    # A patch of the slab's underside beside the left leg's top (half a ring round it) is part
    # 4, an island in the body: the left leg's flare ring would reach it, so the leg stops
    # just below it.
    r = np.hypot(c[:, 0] + 0.6, c[:, 1])
    labels[(np.abs(c[:, 2]) < 1e-9) & (r > 0.15) & (r < 0.3) & (c[:, 1] > 0)] = 4
    before = _pairs(mesh, labels)
    out = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    assert _pairs(mesh, out.face_labels) == before, out.log
    left = out.face_labels == 1
    assert c[left, 2].max() > -0.7 + 0.2, out.log  # it still grew
    assert c[out.face_labels == 2, 2].max() > -0.05, out.log


def _pairs(mesh: Mesh, labels: np.ndarray) -> set[tuple[int, int]]:
    from partgrasp.boundaries import edge_faces

    fa, fb, _ = edge_faces(mesh.faces)
    la, lb = labels[fa], labels[fb]
    cut = la != lb
    return set(zip(np.minimum(la, lb)[cut].tolist(), np.maximum(la, lb)[cut].tolist()))


@pytest.mark.parametrize(("kwargs", "name"), [({"flare": 0.0}, "flare"),
                                             ({"narrowing": 1.5}, "narrowing"),
                                             ({"max_take": 0.0}, "max_take"),
                                             ({"min_part_area": 1.0}, "min_part_area")])
def test_bad_parameters_name_themselves(kwargs, name):
    mesh = _bench()
    with pytest.raises(ValueError, match=name):
        extend_limbs(mesh.vertices, mesh.faces, _labels(mesh, -0.7), -mesh.vertices[:, 2],
                     **kwargs)


def test_segment_without_the_step_is_unchanged_by_it():
    mesh = _bench()
    on = segment(mesh)
    off = segment(mesh, extend_limbs=False)
    assert on.params["extend_limbs"] and not off.params["extend_limbs"]
    assert off.params["limb_faces"] == 0 and off.params["limb_log"] == []
    assert on.n_parts == off.n_parts
    # The part graph from the labels themselves (part_edges carry the filter's pairs over).
    filt = segment(mesh, extend_limbs=False, refine_boundaries=False)
    mine = segment(mesh, refine_boundaries=False)
    assert mine.params["limb_faces"] > 0

    # Parts are re-sorted by area afterwards, so compare the graphs up to their ids: the
    # number of adjacent pairs and the degree sequence.
    deg = [sorted(np.bincount(np.array(sorted(_pairs(mesh, s.face_labels))).ravel(),
                              minlength=s.n_parts).tolist()) for s in (filt, mine)]
    assert deg[0] == deg[1]
    assert len(_pairs(mesh, filt.face_labels)) == len(_pairs(mesh, mine.face_labels))


@pytest.mark.skipif(not (SHREC / "off" / "381.off").exists(),
                    reason="SHREC'07 dev data not found beside the project")
def test_shrec_cow_legs_are_whole_legs():
    # SHREC'07 381 (a cow with short legs): the filter cut each leg at its hoof (1 % of the
    # area), since the rump and the shoulders reach the legs' μ. In three people's
    # segmentations every leg has most of its area in one of our leaf parts, four distinct
    # ones, only with the limb step (without it, 381_3's and 381_6's front legs fall in body
    # parts).
    mesh = load_mesh(SHREC / "off" / "381.off")
    area = mesh.face_areas()
    seg = segment(mesh)
    labels = np.asarray(seg.face_labels)
    degree = np.zeros(seg.n_parts, dtype=np.int64)
    for e in seg.part_edges:
        degree[e.a] += 1
        degree[e.b] += 1
    legs = {"381_0": (5, 6, 7, 8), "381_3": (1, 2, 3, 4), "381_6": (1, 4, 5, 6)}
    for name, segments in legs.items():
        human = read_seg(SHREC / "seg" / "381" / f"{name}.seg", n_faces=mesh.n_faces)
        ours = []
        for s in segments:
            inside = human == s
            w = np.bincount(labels[inside], weights=area[inside], minlength=seg.n_parts)
            best = int(np.argmax(w))
            assert degree[best] == 1 and w[best] > 0.6 * area[inside].sum(), (name, s)
            ours.append(best)
        assert len(set(ours)) == 4, (name, ours)


# -- the refinement does not take back what the limb step measured (hold_limbs) ----------------
def test_hold_limbs_gives_back_what_the_refinement_took_and_keeps_what_it_added():
    mesh = _bench()
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels(mesh, leg_top=-0.7)
    ext = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    assert [e[:2] for e in ext.extended] == [(1, 0), (2, 0)], ext.log
    # Each leg's loop: its circumference (0.94) before, a ring just above the slab's underside
    # after (1.11).
    for _, _, before, after in ext.extended:
        assert 0.9 < before < 1.0 and 1.05 * before < after < 1.3 * before
    # A "refinement" that moved the left leg's boundary back below where the filter had it
    # (z = -0.8, a cheap loop: the leg is a cylinder) and the right leg's a little further up
    # onto the slab's underside.
    refined = ext.face_labels.copy()
    refined[(refined == 1) & (c[:, 2] > -0.8)] = 0
    r = np.hypot(c[:, 0] - 0.6, c[:, 1])
    up = (refined == 0) & (np.abs(c[:, 2]) < 1e-9) & (r < 0.25)
    refined[up] = 2
    held, log = hold_limbs(mesh.faces, ext, refined, widening=1.0)
    assert np.array_equal(held == 1, ext.face_labels == 1), log
    assert np.array_equal(held == 2, refined == 2), "what the cut added stays"
    n_back = int(((ext.face_labels == 1) & (refined == 0)).sum())
    assert len(log) == 1 and log[0].startswith(
        f"limb 1 of 0: held, {n_back} faces the refinement moved back to its parent"), log
    # Nothing to hold: the labels come back as they were.
    same, log = hold_limbs(mesh.faces, ext, ext.face_labels, widening=1.0)
    assert np.array_equal(same, ext.face_labels) and log == []
    # At the default widening (1.3) these legs are of even girth up to the slab, the step
    # lengthened their loops by a sixth only: the band reached no knee, the cut is kept.
    kept, log = hold_limbs(mesh.faces, ext, refined)
    assert np.array_equal(kept, refined) and log == []
    with pytest.raises(ValueError, match="widening"):
        hold_limbs(mesh.faces, ext, refined, widening=0.0)


def test_hold_limbs_does_not_let_a_limb_touch_a_third_part():
    mesh = _bench()
    c = mesh.vertices[mesh.faces].mean(axis=1)
    labels = _labels(mesh, leg_top=-0.7)
    ext = extend_limbs(mesh.vertices, mesh.faces, labels, -mesh.vertices[:, 2])
    refined = ext.face_labels.copy()
    # The refinement took the left leg's top back, and a third part (a refinement of the slab's
    # boundary with it) now holds the slab's faces right above it: giving the leg back its top
    # would make it border that part.
    top = (ext.face_labels == 1) & (c[:, 2] > -0.2)
    refined[top] = 0
    r = np.hypot(c[:, 0] + 0.6, c[:, 1])
    refined[(refined == 0) & (c[:, 2] > -1e-9) & (c[:, 2] < 0.05) & (r < 0.4)] = 3
    held, log = hold_limbs(mesh.faces, ext, refined, widening=1.0)
    assert np.array_equal(held, refined)
    assert log == ["limb 1 of 0: not held (would touch another part)"]
    with pytest.raises(ValueError, match="refined labels"):
        hold_limbs(mesh.faces, ext, refined[:-1])


#: A fourleg whose legs are a thin shin below a knee and a ham above it, wider than the shin and
#: meeting the trunk's underside: the built-in fourleg's proportions otherwise.
_HAM = dict(body_length=0.12, body_width=0.05, body_height=0.055, leg_length=0.065,
            leg_radius=0.006, ham_radius=0.016, knee=0.55, neck_length=0.05, neck_radius=0.01,
            head_length=0.045, head_radius=0.011, tail_length=0.045, tail_radius=0.005)


def _build_ham_fourleg(p, ctx):
    parts = objects._Parts()
    a, b, c = p["body_length"] / 2, p["body_width"] / 2, p["body_height"] / 2
    zb = p["leg_length"] + c
    solids = parts.add("body", objects._ellipsoid((0, 0, zb), (a, b, c), ctx))
    zk = p["knee"] * p["leg_length"]
    for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        x, y = sx * 0.62 * a, sy * 0.56 * b
        solids += parts.add("shin", objects._rod((x, y, 0.0), (x, y, zk), 0.7 * p["leg_radius"],
                                                 p["leg_radius"], ctx))
        # The ham: an ellipsoid from just above the knee into the trunk's underside.
        zt = 0.5 * (zk + zb - 0.6 * c) + 0.25 * (zb - zk)
        solids += parts.add("ham", objects._ellipsoid(
            (x, y, zt), (p["ham_radius"], 0.8 * p["ham_radius"], 0.62 * (zb - zk)), ctx))
    nose = math.radians(30.0)
    solids += fourleg_head_and_tail(parts, ctx, p, (0.76 * a, 0.0, zb + 0.2 * c), 50.0,
                                    (math.cos(nose), 0.0, -math.sin(nose)), 30.0,
                                    (-0.8 * a, 0.0, zb + 0.3 * c), 45.0)
    return objects._union(solids), parts


@pytest.fixture
def ham_fourleg(monkeypatch):
    monkeypatch.setitem(objects._REGISTRY, "ham_fourleg",
                        (_build_ham_fourleg, "fourleg", 0, _HAM))
    return lambda seed: objects.make_object("ham_fourleg", seed=seed)


def _ham_shares(obj, labels, area):
    """Per leg: the share of its ham's area in the part holding most of its shin."""
    out = []
    for gt, tag in enumerate(obj.part_tags):
        if tag != "shin":
            continue
        shin, ham = obj.face_parts == gt, obj.face_parts == gt + 1
        leg = int(np.argmax(np.bincount(labels[shin], weights=area[shin])))
        out.append(float(area[ham & (labels == leg)].sum() / area[ham].sum()))
    return np.array(out)


_HAM_AT_THE_KNEE = pytest.mark.xfail(strict=True, reason=(
    "the filter cuts these hams above the knee, and the refinement cuts them off below its cut, "
    "at the knee; the limb step's loop is 0.79-0.94 of the filter's, not the 1.3 that "
    "hold_limbs asks (holding every extended limb keeps these hams, and cost table 141 "
    "0.110 -> 0.168 1-RI)"))


@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=_HAM_AT_THE_KNEE),
                                  pytest.param(2, marks=_HAM_AT_THE_KNEE), 3])
def test_the_refinement_does_not_cut_a_ham_off_at_the_knee(ham_fourleg, seed):
    # The refinement's band reaches down to the knee, where a loop round the shin is the
    # cheapest cut (seeds 1 and 2: every hind ham, or all four, 0 % in its leg; seeds 0 and 3:
    # the cut goes up instead, onto the crease at the trunk). Each ham should keep at least
    # the share the limb step gave it, and a quarter of it in any case.
    obj = ham_fourleg(seed)
    mesh = obj.to_mesh()
    area = mesh.face_areas()
    unrefined = _ham_shares(obj, np.asarray(segment(mesh, refine_boundaries=False).face_labels),
                            area)
    seg = segment(mesh, limb_hold=True)
    shares = _ham_shares(obj, np.asarray(seg.face_labels), area)
    assert seg.params["limb_hold"]
    assert np.all(shares >= unrefined - 1e-9), (shares, unrefined, seg.params["limb_log"])
    assert shares.min() > 0.25, (shares, seg.params["limb_log"])


@pytest.mark.skipif(not (SHREC / "off" / "384.off").exists(),
                    reason="SHREC'07 dev data not found beside the project")
def test_shrec_cat_legs_keep_their_thighs():
    # SHREC'07 384 (a cat): people's hind-leg segments take in the thigh (8-13 % of the area);
    # the limb step carries the legs up to it (4.8 -> 8.1 % of the area), the refinement took
    # it back to the knee (5.0 %) and the segments had their majority in our body. With the
    # body one part (merge_body), more than half of the 13 segmentations now pass the issue's
    # check (benchmarks/bench_seg_parts.py): 12, against 4 without the hold.
    import importlib.util

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("bench_seg_parts",
                                                  root / "benchmarks" / "bench_seg_parts.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    off = SHREC / "off" / "384.off"
    segs = sorted((SHREC / "seg" / "384").glob("*.seg"))
    mesh = load_mesh(off)
    held = np.asarray(segment(mesh, merge_body=True).face_labels)
    result = bench.check_model(off, segs, "fourleg", labels=held)
    assert result["passed"] and result["n_passed"] >= 10, result["n_passed"]
    unheld = np.asarray(segment(mesh, merge_body=True, limb_hold=False).face_labels)
    assert not segment(mesh, merge_body=False).params["limb_hold"], "it follows merge_body"
    assert bench.check_model(off, segs, "fourleg", labels=unheld)["n_passed"] < result["n_passed"]
