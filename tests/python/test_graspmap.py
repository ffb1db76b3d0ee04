"""Part-based grasp maps (Algorithm 1), the OpenRAVE-style baseline, files and the CLI."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from partgrasp.cli import main
from partgrasp.errors import GeometryError, InvalidInputError
from partgrasp.graspmap import (
    DRAWS_PER_TRIAL,
    HAND_TOP_MIN,
    BaselineOptions,
    GraspBlockLike,
    GraspMap,
    GraspMapMismatchError,
    PartBasedOptions,
    Support,
    box_approach_rays,
    compute_baseline_grasp_map,
    compute_grasp_map,
    hand_headroom,
    pregrasp_pose,
    render_grasp_map,
)
from partgrasp.hand import GraspSimulator
from partgrasp.mesh import Mesh
from partgrasp.objects import make_object

OPTS = PartBasedOptions(per_part=2, max_trials_per_part=300)


@pytest.fixture(scope="module")
def plier():
    obj = make_object("plier")
    return obj, obj.to_mesh()


@pytest.fixture(scope="module")
def plier_map(plier):
    obj, mesh = plier
    return compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags,
                             options=OPTS, seed=1)


def test_map_holds_force_closure_grasps_on_the_intended_parts(plier, plier_map):
    obj, mesh = plier
    handles = [i for i, t in enumerate(obj.part_tags) if t == "handle"]
    assert sorted(plier_map.blocks) == handles
    for pid in handles:
        b = plier_map.block(pid)
        assert isinstance(b, GraspBlockLike)
        assert len(b) == OPTS.per_part
        assert np.all(b.touched == pid)
        assert np.all(b.epsilon > 0) and np.all(np.diff(b.epsilon) <= 0)  # best first
        assert b.g.shape == (len(b), 12)
        # The pregrasp of g is X_OH moved back by the standoff along -z_H.
        P = pregrasp_pose(b.g[0])
        assert np.allclose(P[:3, 3] + b.standoff[0] * P[:3, 2], b.X_OH[0][:3, 3])
        assert np.allclose(P[:3, :3], b.X_OH[0][:3, :3])
    merged = plier_map.block("handle")
    assert len(merged) == 2 * OPTS.per_part and merged.part == "handle"


def test_map_is_deterministic(plier, plier_map):
    obj, mesh = plier
    again = compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags,
                              options=OPTS, seed=1)
    for pid, b in plier_map.blocks.items():
        assert np.array_equal(b.X_OH, again.blocks[pid].X_OH)


def test_save_load_round_trip_and_hash(tmp_path, plier, plier_map):
    obj, mesh = plier
    path = plier_map.save(tmp_path / "plier.npz")
    back = GraspMap.load(path, mesh)
    assert back.object_hash == mesh.content_hash()
    for pid, b in plier_map.blocks.items():
        assert np.array_equal(back.blocks[pid].joints, b.joints)
        assert np.array_equal(back.blocks[pid].g, b.g)
    other = make_object("plier", seed=3).to_mesh()
    with pytest.raises(GraspMapMismatchError, match="recompute"):
        GraspMap.load(path, other)
    # A tampered file with NaN in a grasp is refused with the block and row.
    with np.load(path) as data:
        arrays = {k: np.array(data[k]) for k in data.files}
    key = next(k for k in arrays if k.endswith("_joints_pre"))
    arrays[key][0, 1] = np.nan
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    with pytest.raises(InvalidInputError, match=r"joints_pre\[0\] is not finite"):
        GraspMap.load(bad)
    with pytest.raises(InvalidInputError, match="not a grasp map"):
        (tmp_path / "junk.npz").write_bytes(b"junk")
        GraspMap.load(tmp_path / "junk.npz")


def test_bad_input(plier):
    obj, mesh = plier
    with pytest.raises(InvalidInputError, match="does not exist"):
        compute_grasp_map(mesh, obj.face_parts, [42], part_tags=obj.part_tags, options=OPTS)
    with pytest.raises(InvalidInputError, match="no part is tagged"):
        compute_grasp_map(mesh, obj.face_parts, ["wheel"], part_tags=obj.part_tags, options=OPTS)
    tags = (*obj.part_tags, "spare")
    with pytest.raises(InvalidInputError, match="empty"):
        compute_grasp_map(mesh, obj.face_parts, [len(tags) - 1], part_tags=tags, options=OPTS)
    with pytest.raises(GeometryError):
        compute_grasp_map(Mesh(mesh.vertices, mesh.faces[:-3]), obj.face_parts[:-3], [0],
                          options=OPTS)
    for bad in (-0.01, float("nan"), float("inf")):
        with pytest.raises(InvalidInputError, match="junction_radius"):
            compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags,
                              options=dataclasses.replace(OPTS, junction_radius=bad))
        with pytest.raises(InvalidInputError, match="junction_reach"):
            compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags,
                              options=dataclasses.replace(OPTS, junction_reach=bad))
    with pytest.raises(InvalidInputError, match="not finite"):
        pregrasp_pose([0.0] * 11 + [np.nan])
    with pytest.raises(InvalidInputError, match="12 entries"):
        pregrasp_pose(np.zeros(6))


def test_box_rays_follow_openrave_layout(plier):
    _, mesh = plier
    o, d = box_approach_rays(mesh, 0.02, 0.01)
    lo, hi = mesh.vertices.min(axis=0) - 0.01, mesh.vertices.max(axis=0) + 0.01
    assert np.allclose(np.abs(d).sum(axis=1), 1.0)
    assert np.allclose(d[0], [0, 0, -1])  # top face first, pointing down
    assert np.allclose(o[0][2], hi[2]) and np.all(o >= lo - 1e-12) and np.all(o <= hi + 1e-12)
    # Grid spacing 2 cm, the face centre included.
    top = o[d[:, 2] < 0]
    assert np.any(np.all(np.isclose(top[:, :2], 0.5 * (lo[:2] + hi[:2])), axis=1))


def test_box_ray_grid_is_openraves():
    # computeBoxApproachRays: per face axis r_[arange(-e, -delta/4, delta), 0, arange(delta, e,
    # delta)], e the padded half extent: anchored at the padded edge, not symmetric.
    from partgrasp.graspmap import _grid_coords

    g = _grid_coords(0.07, 0.02)
    assert np.allclose(g, [-0.07, -0.05, -0.03, -0.01, 0.0, 0.02, 0.04, 0.06])
    box = make_object("box")
    mesh = box.to_mesh()
    o, d = box_approach_rays(mesh, 0.02, 0.01)
    lo, hi = mesh.vertices.min(axis=0) - 0.01, mesh.vertices.max(axis=0) + 0.01
    top = o[d[:, 2] < 0]
    ex = 0.5 * (hi[0] - lo[0])
    xs = np.unique(np.round(top[:, 0] - 0.5 * (lo[0] + hi[0]), 9))
    assert np.isclose(xs[0], -ex) and xs[-1] < ex
    assert len(top) == len(_grid_coords(ex, 0.02)) * len(_grid_coords(0.5 * (hi[1] - lo[1]), 0.02))
    # x varies fastest on the top face (numpy meshgrid flattened row-major).
    assert top[1, 0] > top[0, 0] and np.isclose(top[1, 1], top[0, 1])


def test_openrave_hand_frames():
    from partgrasp.graspmap import _openrave_frames

    rolls = np.array([0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi])
    for d in ([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.6, -0.8, 0.0],
              [0.3, 0.4, -0.866]):
        d = np.asarray(d) / np.linalg.norm(d)
        R = _openrave_frames(d, rolls)
        assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3)) and np.allclose(
            np.linalg.det(R), 1.0)
        assert np.allclose(R[:, :, 2], d)  # the palm normal is the approach
        # Roll turns the hand about the approach: x_H of roll k+1 is x_H of roll k turned by 90°.
        assert np.allclose(np.cross(R[:-1, :, 0], R[1:, :, 0]), d)
    # quatRotateDirection: the shortest turn, so a side approach keeps x_H's component along the
    # turn axis; the opposite direction turns about x_H by pi.
    R = _openrave_frames(np.array([-1.0, 0.0, 0.0]), np.zeros(1))[0]
    assert np.allclose(R[:, 1], [0.0, 1.0, 0.0])
    R = _openrave_frames(np.array([0.0, 0.0, -1.0]), np.zeros(1))[0]
    assert np.allclose(R, np.diag([1.0, -1.0, -1.0]))


def test_baseline_backs_the_start_out_of_the_object():
    # OpenRAVE's grasper puts the tool point (0.16 m along z_H) on the ray's hit and backs the
    # hand out of the object in 5 cm steps: no trial starts in collision, and on the cup (hand
    # starts that meet its body or handle) some are backed out. The stored pregrasp is on the
    # simulated approach line (free of the object), the open hand 1 cm outside the hit or closer.
    obj = make_object("cup", seed=3)
    mesh = obj.to_mesh()
    gmap = compute_baseline_grasp_map(mesh, obj.face_parts, part_tags=obj.part_tags,
                                      options=BaselineOptions(max_grasps=40))
    assert gmap.stats["start_backups"] > 0
    sim = GraspSimulator(mesh)
    b = gmap.all_grasps()
    assert np.all(b.standoff >= 0.0) and np.all(b.standoff <= 0.2)
    for i in range(len(b)):
        X = b.X_OH[i].copy()
        X[:3, 3] -= b.standoff[i] * X[:3, 2]
        assert not sim.in_collision(X, b.joints_pre[i])


def test_baseline_stops_at_its_cap():
    obj = make_object("cup")
    mesh = obj.to_mesh()
    gmap = compute_baseline_grasp_map(mesh, obj.face_parts, part_tags=obj.part_tags,
                                      options=BaselineOptions(max_grasps=4))
    assert len(gmap) == 4 and gmap.stats["reached_cap"]
    assert gmap.stats["rays"] > 0 and gmap.method == "baseline"
    assert np.all(gmap.all_grasps().epsilon > 0)


@pytest.mark.slow
def test_picture_and_cli(tmp_path, plier, plier_map):
    obj, mesh = plier
    png = render_grasp_map(mesh, obj.face_parts, plier_map, tmp_path / "map.png")
    assert png.stat().st_size > 10000
    out = tmp_path / "cli.npz"
    code = main(["graspmap", "builtin:plier", "--parts", "handle", "--per-part", "1",
                 "--out", str(out), "--png", str(tmp_path / "cli.png"), "-q"])
    assert code == 0 and out.exists() and (tmp_path / "cli.png").exists()
    assert len(GraspMap.load(out, mesh)) == 2
    assert main(["graspmap", "builtin:plier", "--parts", "wheel", "-q"]) == 2


def test_cli_tags_a_mesh_file_and_stands_it_on_the_floor(tmp_path, capsys):
    # A mesh file in millimetres with +y up (as SHREC'07's cups come): placed by --up and
    # --scale, segmented and recognised, so its handle can be named; on the floor every kept
    # grasp keeps the hand above z = 0.
    obj = make_object("cup")
    R = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # z_O -> +y of the file
    path = Mesh(obj.vertices @ R.T * 1000.0, obj.faces).save(tmp_path / "cup_mm.off")
    out = tmp_path / "cup.npz"
    assert main(["graspmap", str(path), "--up", "+y", "--scale", "0.001", "--floor",
                 "--parts", "handle", "--per-part", "2", "--out", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    assert ": cup, " in text and "handle" in text
    from partgrasp.graspmap import support_margins

    gmap = GraspMap.load(out)
    (block,) = gmap.blocks.values()
    assert len(block) == 2 and block.tag == "handle"
    margins = support_margins(block.X_OH, block.joints, block.distal,
                              [Support.floor(np.eye(4))])
    assert np.all(margins >= 0)
    # In its own frame the file is 85 m wide and lies across z = 0: the size is warned about
    # and the floor refused, naming the file.
    assert main(["graspmap", str(path), "--floor", "--parts", "handle", "-q"]) == 2
    err = capsys.readouterr().err
    assert "m across as placed" in err and "cup_mm.off" in err and "--floor" in err
    assert main(["graspmap", "builtin:cup", "--up", "+y", "--parts", "handle", "-q"]) == 2
    assert main(["graspmap", str(path), "--height", "-1", "--parts", "handle", "-q"]) == 2
    assert main(["graspmap", str(path), "--exemplars", str(tmp_path / "none.json"),
                 "--parts", "handle", "-q"]) == 2
    assert "none.json" in capsys.readouterr().err


def test_core_voter_agrees_with_part_sampler(plier):
    from partgrasp import _core
    from partgrasp.parts import PartSampler, sample_surface

    obj, mesh = plier
    labels = np.asarray(obj.face_parts)
    sampler = PartSampler(mesh, labels, n_samples=2000, seed=4)
    points, faces = sample_surface(mesh, 2000, np.random.default_rng(4))
    assert np.array_equal(points, sampler.points)  # the map draws the sampler's own sample
    voter = _core.graspmap.PartVoter(points, labels[faces])
    rng = np.random.default_rng(0)
    for _ in range(50):
        contacts = mesh.vertices[rng.integers(0, mesh.n_vertices, 4)] + rng.normal(0, 0.003, (4, 3))
        part, share = voter.vote(contacts)
        ref = sampler.vote(contacts)
        assert part == ref.part and share == pytest.approx(ref.share)


PAPER_PARTS = [("table", "leg"), ("cup", "handle"), ("chair", "back"), ("plier", "handle"),
               ("fourleg", "leg")]


def _check_full_blocks(gmap, ids, per_part=20):
    for pid in ids:
        b = gmap.block(pid)
        assert len(b) == per_part, f"part {pid}: {len(b)} grasps"
        assert np.all(b.touched == pid) and np.all(b.epsilon > 0) and np.all(b.volume > 0)
        # The intended part won the eq. (1)-(2) vote (a plurality) of every kept grasp.
        assert np.all(b.share > 0)
    stats = gmap.stats["per_part"]
    assert all(stats[str(pid)]["force_closure_on_part"] == per_part for pid in ids)


@pytest.mark.slow
@pytest.mark.parametrize("name,part", PAPER_PARTS)
def test_twenty_grasps_on_each_paper_part_ground_truth(name, part):
    obj = make_object(name)
    mesh = obj.to_mesh()
    gmap = compute_grasp_map(mesh, obj.face_parts, [part], part_tags=obj.part_tags, seed=0)
    ids = [i for i, t in enumerate(obj.part_tags) if t == part]
    _check_full_blocks(gmap, ids)


@pytest.mark.slow
@pytest.mark.parametrize("name,part", PAPER_PARTS)
def test_twenty_grasps_on_segmented_and_recognised_parts(name, part):
    # What `partgrasp run` does: labels from segment(), tags from recognize(); another instance
    # of the class (seed 3, the experiments' robot objects).
    from partgrasp.recognition import recognize
    from partgrasp.segmentation import segment

    mesh = make_object(name, seed=3).to_mesh()
    seg = segment(mesh)
    tags = [p.tag or "" for p in recognize(seg).parts]
    ids = [i for i, t in enumerate(tags) if t == part]
    assert ids, f"{name}: no part recognised as {part!r}: {tags}"
    gmap = compute_grasp_map(mesh, seg.face_labels, [part], part_tags=tags, seed=0)
    _check_full_blocks(gmap, ids)


# ---- supports: maps made where the object stands ---------------------------------------------


def _floor_check(block, X_WO, margin=0.001):
    """Independent numpy check: every box corner of the closed hand, and of the open hand at the
    grasp pose and at the pregrasp, is at least `margin` above the floor z_W = 0."""
    from partgrasp.hand import collision_boxes

    ok = []
    for i in range(len(block)):
        X = X_WO @ block.X_OH[i]
        P = X.copy()
        P[:3, 3] -= block.standoff[i] * X[:3, 2]
        low = []
        for q, d, poses in ((block.joints[i], block.distal[i], (X,)),
                            (block.joints_pre[i], None, (X, P))):
            C = np.concatenate([b.corners() for b in collision_boxes(q, d)])
            low += [float((C @ Y[:3, :3].T + Y[:3, 3])[:, 2].min()) for Y in poses]
        ok.append(min(low) >= margin - 1e-9)
    return np.array(ok)


def test_support_validation():
    from partgrasp.graspmap import Support

    with pytest.raises(InvalidInputError, match="unit vector"):
        Support((0.0, 0.0, 2.0), 0.0)
    with pytest.raises(InvalidInputError, match="finite"):
        Support((0.0, 0.0, 1.0), np.nan)
    X = np.eye(4)
    X[:3, :3] = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]  # upside down, 0.3 m up
    X[2, 3] = 0.3
    s = Support.floor(X, margin=0.001, approach=False)
    # In the object frame the floor is z_O = 0.3: the hand must keep z_O <= 0.299.
    assert s.normal == pytest.approx((0.0, 0.0, 1.0)) and s.offset == pytest.approx(0.299)
    assert not s.approach


def test_support_aware_map_on_the_cup_handle():
    # Experiment 1's robot cup (seed 3: 70 mm tall, handle 14-64 mm above the floor) standing
    # on the floor: a full handle block whose every grasp keeps the hand and the wrist off it.
    from partgrasp.graspmap import Support, support_margins

    obj = make_object("cup", seed=3)
    mesh = obj.to_mesh()
    X_WO = np.eye(4)
    X_WO[:3, 3] = [0.5, 0.0, 0.0]
    floor = [Support.floor(X_WO)]
    gmap = compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags,
                             supports=floor, seed=0)
    b = gmap.block("handle")
    assert len(b) == 20
    assert np.all(b.epsilon > 0) and np.all(b.touched == 1)
    assert _floor_check(b, X_WO).all()
    assert np.all(support_margins(b.X_OH, b.joints, b.distal, floor) >= 0)  # with the wrist
    st = gmap.stats["per_part"]["1"]
    assert st["draws"] == st["trials"] + st["rejected_support_draw"]
    assert st["rejected_support_draw"] > 0  # e.g. approaches from under the handle
    # The same map without the floor puts hands through it.
    alone = compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags, seed=0)
    assert not _floor_check(alone.block("handle"), X_WO).all()
    again = compute_grasp_map(mesh, obj.face_parts, ["handle"], part_tags=obj.part_tags,
                              supports=floor, seed=0)
    assert np.array_equal(again.block("handle").X_OH, b.X_OH)


def test_every_leg_of_the_experiment2_horse_on_the_floor():
    """Experiment 2's robot horse (scale 2): most draws at its legs start with the open hand in
    the neighbouring leg or under the body; they must not spend the trial budget (issue 5)."""
    from partgrasp.graspmap import Support, support_margins

    obj = make_object("fourleg", seed=3, leg_length=0.08)
    m = obj.to_mesh()
    mesh = Mesh(m.vertices * 2.0, m.faces)
    floor = [Support.floor(np.eye(4))]
    gmap = compute_grasp_map(mesh, obj.face_parts, ["leg"], part_tags=obj.part_tags,
                             supports=floor, seed=0)
    legs = [i for i, t in enumerate(obj.part_tags) if t == "leg"]
    assert len(legs) == 4
    for pid in legs:
        b = gmap.block(pid)
        st = gmap.stats["per_part"][str(pid)]
        assert len(b) == 20, (pid, st)
        assert np.all(b.touched == pid) and np.all(b.epsilon > 0)
        assert np.all(support_margins(b.X_OH, b.joints, b.distal, floor) >= 0)
        assert st["trials"] - st["start_in_collision"] <= PartBasedOptions().max_trials_per_part
        assert st["start_in_collision"] > 0


def test_baseline_with_the_floor():
    from partgrasp.graspmap import Support

    obj = make_object("cup", seed=3)
    mesh = obj.to_mesh()
    floor = [Support.floor(np.eye(4))]
    gmap = compute_baseline_grasp_map(mesh, obj.face_parts, part_tags=obj.part_tags,
                                      options=BaselineOptions(max_grasps=10), supports=floor)
    assert len(gmap) == 10 and gmap.stats["reached_cap"]
    assert gmap.stats["rejected_support_draw"] > 0  # rays from under the cup are not tried
    assert _floor_check(gmap.all_grasps(), np.eye(4)).all()


@pytest.mark.slow
def test_scene_grasp_maps_clear_the_floor(tmp_path):
    # The planner's experiment 1: every grasp of the maps passes the Python floor test where
    # its object stands, and the table's (A1 turns it over) also upside down.
    from partgrasp.planner import GraspMapSource, experiment1, scene_grasp_maps
    from partgrasp.planner.experiment_plan import _above_floor, _cache_path, _supports, \
        _turned_pose

    scene, tpg = experiment1()
    maps, info = scene_grasp_maps(scene, tpg, GraspMapSource(), cache_dir=tmp_path)
    for name, gmap in maps.items():
        obj = scene.object(name)
        poses = [obj.X_WO] + ([_turned_pose(obj)] if name == "table" else [])
        assert info[name]["turned_parts"] == (sorted(gmap.blocks) if name == "table" else [])
        for pid, blk in gmap.blocks.items():
            assert len(blk) >= 19, (name, pid, len(blk))
            assert _above_floor(blk, poses, (0,)).all(), (name, pid)
    # The supports are part of the cache key: the same table elsewhere is another map.
    table = scene.object("table")
    src = GraspMapSource()
    here = _cache_path(tmp_path, table, src, [1, 2], _supports(table, {1, 2}))
    import dataclasses

    moved = dataclasses.replace(table, X_WO=table.X_WO @ np.diag([1.0, 1.0, 1.0, 1.0]))
    moved.X_WO[2, 3] += 0.05
    assert _cache_path(tmp_path, moved, src, [1, 2], _supports(moved, {1, 2})) != here
    assert _cache_path(tmp_path, table, src, [1, 2], _supports(table, set())) != here


def _stool(height: float, inset: float) -> tuple[Mesh, np.ndarray]:
    """A 0.36 m square top, 3 cm thick, on one leg (radius 12 mm, `height` tall) whose axis is
    `inset` in from the top's edge; parts: 0 the top, 1 the leg (faces below the top)."""
    import manifold3d as m3d

    top = m3d.Manifold.cube([0.36, 0.36, 0.03], True).translate([0.0, 0.0, height + 0.015])
    leg = m3d.Manifold.cylinder(height + 0.005, 0.012, 0.012, 32).translate([0.18 - inset, 0, 0])
    mm = (top + leg).to_mesh()
    V = np.asarray(mm.vert_properties, dtype=np.float64)[:, :3]
    F = np.asarray(mm.tri_verts, dtype=np.int64)
    return Mesh(V, F), (V[F].mean(axis=1)[:, 2] < height - 1e-6).astype(np.int64)


def test_a_leg_the_hand_cannot_reach_on_the_floor_reports_fewer_grasps():
    # A 6 cm leg under the middle of a 0.36 m top: from below (the object alone) the hand holds
    # it; on the floor no hand fits beside it (the hand held horizontally needs 0.101 m of
    # headroom, the top is 6 cm up everywhere within reach), so the map is short and says so in
    # its stats: a status, not an exception.
    mesh, labels = _stool(0.06, 0.15)
    opts = PartBasedOptions(max_trials_per_part=300)
    free = compute_grasp_map(mesh, labels, [1], part_tags=["top", "leg"], options=opts)
    assert len(free.block(1)) == 20 and np.all(free.block(1).touched == 1)
    room = hand_headroom(mesh, labels, 1)
    assert not room["fits"] and room["best_headroom"] < HAND_TOP_MIN
    assert room["part_z"][1] == pytest.approx(0.06, abs=2e-3)
    floor = compute_grasp_map(mesh, labels, [1], part_tags=["top", "leg"], options=opts,
                              supports=[Support.floor(np.eye(4))])
    s = floor.stats["per_part"]["1"]
    assert s["kept"] == len(floor.block(1)) < 20
    # The whole budget was spent: every draw or every trial that starts free.
    assert s["draws"] == DRAWS_PER_TRIAL * 300 or s["trials"] - s["start_in_collision"] >= 300
    # Control: a tall leg at the top's edge has room beside it.
    mesh2, labels2 = _stool(0.15, 0.03)
    tall = hand_headroom(mesh2, labels2, 1)
    assert tall["fits"] and tall["best_headroom"] >= HAND_TOP_MIN
    with pytest.raises(InvalidInputError, match="part 7"):
        hand_headroom(mesh, labels, 7)


def _same_maps(a, b):
    assert sorted(a.blocks) == sorted(b.blocks)
    for pid in a.blocks:
        for name in ("X_OH", "standoff", "joints_pre", "joints", "distal", "epsilon", "volume",
                     "share", "n_contacts"):
            assert np.array_equal(getattr(a.blocks[pid], name), getattr(b.blocks[pid], name)), \
                (pid, name)


@pytest.mark.parametrize("name,part", [("table", "leg"), ("cup", "handle")])
def test_vote_stop_keeps_the_grasps_of_the_full_closing(name, part):
    # Ending a closing once the intended part has lost the eq. (1)-(2) vote (vote_stop, the
    # default) keeps exactly the grasps, trials and outcomes of closing every trial fully (the
    # paper's reading); only the stopped trials are counted apart, within closed_off_part.
    obj = make_object(name)
    mesh = obj.to_mesh()
    opts = PartBasedOptions(per_part=6, max_trials_per_part=1500)
    full = compute_grasp_map(mesh, obj.face_parts, [part], part_tags=obj.part_tags, seed=3,
                             options=dataclasses.replace(opts, vote_stop=False))
    fast = compute_grasp_map(mesh, obj.face_parts, [part], part_tags=obj.part_tags, seed=3,
                             options=opts)
    _same_maps(full, fast)
    stopped = 0
    for pid, a in full.stats["per_part"].items():
        b = fast.stats["per_part"][pid]
        assert a["stopped_off_part"] == 0
        assert b["stopped_off_part"] <= b["closed_off_part"]
        stopped += b["stopped_off_part"]
        for key in ("draws", "trials", "start_in_collision", "no_contact", "closed_off_part",
                    "rejected_rank", "rejected_projection", "rejected_hull", "force_closure"):
            assert a[key] == b[key], (pid, key)
    if name == "cup":
        assert stopped > 0
