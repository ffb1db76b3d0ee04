"""The part-based manipulation planner: TPGs, scenes, goal poses, and experiment 1."""

from __future__ import annotations

import json

import numpy as np
import pytest
from partgrasp import InvalidInputError
from partgrasp.demo.actions import AugmentedAction
from partgrasp.planner import (
    GraspBlock,
    PlanRequest,
    TaskGraph,
    experiment1,
    goal_poses,
    load_scene,
    load_tpg,
    plan_task,
    recheck,
    stand_in_block,
    stand_in_grasp_maps,
)
from partgrasp.planner.grasps import PALM_Z


def _act(label: str, obj: str = "cup", **kw) -> AugmentedAction:
    return AugmentedAction(
        object=obj,
        part=kw.pop("part", "handle"),
        relation=kw.pop("relation", "on_ground"),
        label=label,
        **kw,
    )


def test_linear_extensions_respect_edges():
    tpg = TaskGraph(
        (_act("A1", "table"), _act("B1", "cup"), _act("C1", "chair")), frozenset({("A1", "B1")})
    )
    orders = list(tpg.linear_extensions())
    assert len(orders) == 3
    assert orders[0] == ("A1", "B1", "C1")
    for o in orders:
        assert o.index("A1") < o.index("B1")
    assert set(orders) == {("A1", "B1", "C1"), ("A1", "C1", "B1"), ("C1", "A1", "B1")}


def test_tpg_json_round_trip_and_errors(tmp_path):
    tpg = TaskGraph((_act("A1", "table"), _act("B1", "cup")), frozenset({("A1", "B1")}))
    p = tmp_path / "tpg.json"
    p.write_text(json.dumps(tpg.to_dict()))
    back = load_tpg(p)
    assert back.labels == tpg.labels
    assert back.edges == tpg.edges
    with pytest.raises(InvalidInputError, match="cycle"):
        TaskGraph((_act("A1", "table"), _act("B1", "cup")), frozenset({("A1", "B1"), ("B1", "A1")}))
    with pytest.raises(InvalidInputError, match="no action labelled 'Z9'"):
        TaskGraph((_act("A1", "table"),), frozenset({("A1", "Z9")}))
    bad = tmp_path / "bad.json"
    bad.write_text(
        json.dumps({"actions": [{"object": "cup", "part": "handle", "relation": "flying"}]})
    )
    with pytest.raises(InvalidInputError, match=r"bad.json: actions\[0\].*relation"):
        load_tpg(bad)


def test_scene_errors_name_file_and_field(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('[[objects]]\nname = "cup"\nbuiltin = "cup"\nposition = [0.4, 0.0]\n')
    with pytest.raises(InvalidInputError, match=r"s.toml: objects\[0\]: 'position'"):
        load_scene(p)
    p.write_text('[[objects]]\nname = "cup"\nbuiltin = "cup"\nposition = [0.4, 0, 0]\ncolour = 1\n')
    with pytest.raises(InvalidInputError, match=r"unknown field.*colour"):
        load_scene(p)


def test_goal_poses_turned_table_rests_upside_down_on_the_floor():
    scene, tpg = experiment1()
    poses = {n: o.X_WO for n, o in scene.objects.items()}
    a1 = tpg.action("A1")
    X = goal_poses(scene, a1, poses, (0.0,), clearance=0.003)[0]
    V = scene.objects["table"].world_vertices(X)
    assert V[:, 2].min() == pytest.approx(0.003, abs=1e-9)
    assert X[2, 2] == pytest.approx(-1.0)  # the table's up axis points down
    centre = 0.5 * (V[:, :2].min(0) + V[:, :2].max(0))
    np.testing.assert_allclose(centre, scene.goals["A1"].position, atol=1e-9)
    # The cup goes onto the upturned table: on the underside of its top, between the legs.
    poses["table"] = X
    Xc = goal_poses(scene, tpg.action("B1"), poses, (0.0,), clearance=0.003)[0]
    Vc = scene.objects["cup"].world_vertices(Xc)
    table = scene.objects["table"]
    top = table.vertices[np.unique(table.faces[table.face_parts == table.part_tags.index("top")])]
    top_thickness = float(np.ptp(top[:, 2]))
    assert 0.003 < Vc[:, 2].min() < 0.05
    assert Vc[:, 2].min() > top_thickness - 0.01


def test_stand_in_block_palms_face_the_part():
    scene, _ = experiment1()
    table = scene.objects["table"]
    leg = table.parts_tagged("leg")[0]
    blk = stand_in_block(table.vertices, table.faces, table.face_parts, leg, n=20, seed=1)
    assert isinstance(blk, GraspBlock)
    assert blk.X_OH.shape == (20, 4, 4)
    assert blk.joints.shape == (20, 4)
    P = table.vertices[np.unique(table.faces[table.face_parts == leg])]
    c = P.mean(0)
    for X in blk.X_OH:
        np.testing.assert_allclose(X[:3, :3].T @ X[:3, :3], np.eye(3), atol=1e-9)
        to_part = c - X[:3, 3]
        # +z of the hand points at the leg, the leg axis (z) lies across the fingers' plane.
        assert to_part @ X[:3, 2] > PALM_Z
        assert abs(X[:3, 2] @ np.array([0, 0, 1.0])) < 1e-9


@pytest.mark.slow
def test_experiment1_plans_by_the_demonstrated_parts():
    scene, tpg = experiment1()
    maps = stand_in_grasp_maps(scene, per_part=20)
    res = plan_task(scene, tpg, maps, PlanRequest(time_limit=60.0, seed=0))
    assert res.status == "success", (res.message, res.failures[-3:])
    assert res.sequence.index("A1") < res.sequence.index("B1")
    by = {s.label: s for s in res.steps}
    assert by["A1"].part_tag == "leg"
    assert by["B1"].part_tag == "handle"
    assert by["C1"].part_tag == "back"
    # The table ends upside down on the floor; the cup rests on it above the floor.
    assert by["A1"].X_WO_goal[2, 2] == pytest.approx(-1.0, abs=1e-6)
    cup = scene.objects["cup"].world_vertices(by["B1"].X_WO_goal)
    assert cup[:, 2].min() > 0.01
    assert res.dense_check_ok
    assert recheck(scene, res, 0.005)
    for s in res.steps:
        names = [g.primitive for g in s.segments]
        # The hand takes the grasp's preshape along a checked path: where the arm is, after
        # rising straight up from there, or at the pregrasp.
        assert names.count("preshape") <= 1 and names.count("raise") <= 1
        assert names.index("approach") <= 3
        if "preshape" in names:
            pre = s.segments[names.index("preshape")]
            np.testing.assert_allclose(pre.hand_end, s.segments[names.index("approach")].hand)
        if "raise" in names:
            assert names.index("raise") == 0 and names[1] == "preshape"
        names = [n for n in names if n not in ("preshape", "raise")]
        assert names == [
            "move_to_pregrasp",
            "approach",
            "close",
            "lift",
            "transfer",
            "place",
            "open",
            "retreat",
        ]
    assert set(res.timings) >= {"ik", "rrt", "cartesian", "total"}
    # The animation's states: the held object follows the hand, each ends at its goal pose.
    from partgrasp.planner.render import frames

    states = frames(scene, res, per_segment=2)
    assert states[0]["primitive"] == "start"
    for name, step in (("table", by["A1"]), ("cup", by["B1"]), ("chair", by["C1"])):
        np.testing.assert_allclose(states[-1]["poses"][name], step.X_WO_goal, atol=1e-9)
    transfer = [s for s in states if s["label"] == "B1" and s["primitive"] == "transfer"]
    moved = [
        np.linalg.norm(s["poses"]["cup"][:3, 3] - scene.objects["cup"].X_WO[:3, 3])
        for s in transfer
    ]
    assert max(moved) > 0.05
    # Replayed by forward kinematics, the held cup ends the place motion where the collision
    # world released it.
    placed = [s for s in states if s["label"] == "B1" and s["primitive"] == "place"][-1]
    np.testing.assert_allclose(placed["poses"]["cup"], by["B1"].X_WO_goal, atol=1e-6)


def test_no_grasp_on_the_legs_reports_action_a1():
    scene, tpg = experiment1()
    maps = stand_in_grasp_maps(scene, per_part=20)

    class NoLegs:
        def block(self, part):
            if part == "leg" or (
                isinstance(part, int) and scene.objects["table"].part_tags[part] == "leg"
            ):
                raise KeyError(part)
            return maps["table"].block(part)

    maps["table"] = NoLegs()
    res = plan_task(scene, tpg, maps, PlanRequest(time_limit=20.0))
    assert res.status == "infeasible"
    assert "A1" in res.message
    assert {f["label"] for f in res.failures} >= {"A1"}
    assert all(f["primitive"] == "grasp_map" for f in res.failures if f["label"] == "A1")
    # Every linear extension was tried (A1 fails in each of the three).
    assert res.sequences_tried == 3


def test_tpg_learned_from_the_two_demonstrations_is_planned(tmp_path):
    # The paper's demonstrations A1 B1 C1 and C1 A1 B1 give {(A1, B1)}; the learner's graph and its
    # file are both accepted.
    from partgrasp.task import learn_tpg

    scene, tpg = experiment1()
    a1, b1, c1 = (tpg.action(x) for x in ("A1", "B1", "C1"))
    learned = learn_tpg([[a1, b1, c1], [c1, a1, b1]])
    assert learned.named_edges() == {("A1", "B1")}
    learned.save(tmp_path / "tpg.json")
    back = load_tpg(tmp_path / "tpg.json")
    assert back.edges == frozenset({("A1", "B1")})
    assert set(back.labels) == {"A1", "B1", "C1"}
    res = plan_task(scene, learned, stand_in_grasp_maps(scene), PlanRequest(seed=1))
    assert res.status == "success", res.message
    assert res.sequence.index("A1") < res.sequence.index("B1")


def test_goal_inside_rests_on_the_cavity_floor():
    from partgrasp.planner import scene_from_dict

    scene = scene_from_dict(
        {
            "objects": [
                {"name": "cup", "builtin": "cup", "position": [0.5, 0.0, 0.0]},
                {"name": "plier", "builtin": "plier", "position": [0.5, 0.3, 0.0]},
            ]
        }
    )
    poses = {n: o.X_WO for n, o in scene.objects.items()}
    act = AugmentedAction(
        object="plier", part="handle", relation="inside", target="cup", label="B2"
    )
    X = goal_poses(scene, act, poses, (0.0,), clearance=0.002)[0]
    V = scene.objects["plier"].world_vertices(X)
    # On the cup's inner floor (the cup's bottom is 6 mm thick), centred on the cup's axis.
    assert V[:, 2].min() == pytest.approx(0.006 + 0.002, abs=2e-3)
    centre = 0.5 * (V[:, :2].min(0) + V[:, :2].max(0))
    np.testing.assert_allclose(centre, [0.5, 0.0], atol=0.02)


def test_plan_cli_writes_json_and_picture(tmp_path, capsys):
    from partgrasp.cli import main

    out = tmp_path / "plan.json"
    png = tmp_path / "plan.png"
    assert main(["plan", "experiment1", "--json", str(out), "--png", str(png), "-q"]) == 0
    doc = json.loads(out.read_text())
    assert doc["status"] == "success"
    assert doc["dense_check_ok"]
    # Each action by its demonstrated part, in any order the TPG allows (A1 before B1).
    assert {s["label"]: s["part_tag"] for s in doc["steps"]} == {
        "A1": "leg",
        "B1": "handle",
        "C1": "back",
    }
    labels = [s["label"] for s in doc["steps"]]
    assert labels.index("A1") < labels.index("B1")
    assert png.stat().st_size > 10_000
    assert "success" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text("[[objects]]\nname = 3\n")
    assert main(["plan", str(bad), str(tmp_path / "plan.json")]) == 2
    assert "objects[0]" in capsys.readouterr().err


def test_object_level_map_without_leg_grasps_fails_at_a1_then_succeeds_with_them():
    # The paper's baseline failure (Table I, 90 grasps per object): no grasp touches a table leg,
    # so A1 cannot be planned; the same grasps plus some on a leg succeed.
    from partgrasp.planner import GraspBlockArrays, ObjectGraspMap

    scene, tpg = experiment1()
    table = scene.objects["table"]
    maps = stand_in_grasp_maps(scene, per_part=20)
    blocks = [maps["table"].block(p) for p in range(len(table.part_tags))]
    top = table.part_tags.index("top")

    def merged(parts):
        sel = [b for b in blocks if b.part in parts]
        cat = {
            k: np.concatenate([getattr(b, k) for b in sel])
            for k in ("X_OH", "standoff", "joints_pre", "joints", "epsilon", "volume")
        }
        touched = np.concatenate([np.full(len(b), b.part) for b in sel])
        return ObjectGraspMap(GraspBlockArrays(**cat), touched, table.part_tags)

    maps["table"] = merged({top})
    res = plan_task(scene, tpg, maps, PlanRequest(time_limit=20.0))
    assert res.status == "infeasible"
    assert "A1" in res.message
    legs = set(table.parts_tagged("leg"))
    maps["table"] = merged({top} | legs)
    assert maps["table"].counts()[top] == 20
    res = plan_task(scene, tpg, maps, PlanRequest(time_limit=20.0))
    assert res.status == "success", res.message
    assert {s.label: s.part_tag for s in res.steps}["A1"] == "leg"


def test_same_seed_same_plan_and_time_limit_gives_timeout():
    scene, tpg = experiment1()
    maps = stand_in_grasp_maps(scene, per_part=20, seed=2)
    a = plan_task(scene, tpg, maps, PlanRequest(seed=5))
    b = plan_task(scene, tpg, maps, PlanRequest(seed=5))
    assert a.status == b.status == "success"
    assert [(s.label, s.part, s.grasp_index) for s in a.steps] == [
        (s.label, s.part, s.grasp_index) for s in b.steps
    ]
    for sa, sb in zip(a.steps, b.steps, strict=True):
        for ga, gb in zip(sa.segments, sb.segments, strict=True):
            np.testing.assert_array_equal(ga.path, gb.path)
    # The RRT budgets are configuration checks, not seconds: the same work on any machine.
    assert a.counters == b.counters
    assert a.counters["rrt_queries"] >= 3 and a.counters["rrt_checks"] > 0
    assert 0 < a.timings["cpu"]
    short = plan_task(scene, tpg, maps, PlanRequest(time_limit=0.01))
    assert short.status == "timeout"
    assert any(f["status"] == "timeout" for f in short.failures)
    for bad in ({"rrt_checks": 0}, {"rrt_checks_retry": -1}, {"rrt_checks": 1.5}):
        with pytest.raises(InvalidInputError, match=next(iter(bad))):
            PlanRequest(**bad)


def _lift(dz: float) -> np.ndarray:
    X = np.eye(4)
    X[2, 3] = dz
    return X


def test_hand_free_probes_the_lone_hand_against_the_scene():
    from partgrasp import _core

    scene, _ = experiment1()
    world = scene.build_world()
    col = world.collision
    table = col.object_id("table")
    hand = np.asarray(_core.planning.open_hand())
    X = np.eye(4)
    X[:3, 3] = [0.0, -0.8, 0.4]  # in the air, away from everything
    assert world.hand_free(X, hand)
    X[2, 3] = -0.02  # the hand's body reaches through the floor plane
    assert not world.hand_free(X, hand)
    X[:3, 3] = scene.objects["table"].X_WO[:3, 3] + [0.0, 0.0, 0.28]  # through the table top
    assert not world.hand_free(X, hand)
    assert world.hand_free(X, hand, [table])
    # The table where it stands touches only the floor; upside down over the chair (its top
    # 5 mm above the floor) it cuts the chair's legs.
    floor = col.object_id("floor")
    assert col.object_collides_at(table, scene.objects["table"].X_WO)
    assert not col.object_collides_at(table, scene.objects["table"].X_WO, [floor])
    height = float(scene.objects["table"].vertices[:, 2].max())
    over = scene.objects["chair"].X_WO @ _lift(height + 0.005) @ np.diag([1.0, -1, -1, 1])
    assert col.object_collides_at(table, over)
    assert not col.object_collides_at(table, over, [col.object_id("chair")])


def test_grasps_under_the_floor_are_screened_out_before_any_search():
    # Every leg grasp moved 5 cm down: the closed hand meets the floor at the pick; the planner
    # says so for every grasp, without one IK with collisions or one RRT query.
    scene, tpg = experiment1()
    maps = stand_in_grasp_maps(scene, per_part=5)
    legs = scene.objects["table"].parts_tagged("leg")
    original = maps["table"]

    class Sunk:
        def block(self, part):
            b = original.block(part)
            X = b.X_OH.copy()
            X[:, 2, 3] = -0.03  # object frame: z = 0 is the floor
            return type(b)(X, b.standoff, b.joints_pre, b.joints, b.epsilon, b.volume, b.part)

    maps["table"] = Sunk()
    only_a1 = TaskGraph((tpg.action("A1"),))
    res = plan_task(scene, only_a1, maps, PlanRequest(time_limit=20.0))
    assert res.status == "no_ik"
    assert len(res.failures) == 5 * len(legs)
    assert all("hits floor" in f["message"] for f in res.failures), res.failures[:2]
    assert res.timings["rrt"] == 0.0


def test_plan_experiment_reports_the_failing_action_and_why():
    from partgrasp.planner import GraspMapSource, plan_experiment

    scene, tpg = experiment1()
    maps = stand_in_grasp_maps(scene, per_part=20)
    ok = plan_experiment(scene, tpg, GraspMapSource(), PlanRequest(seed=0), maps=maps)
    assert ok.status == "success" and ok.failed_action is None
    d = ok.to_dict()
    assert d["dense_check_ok"]
    assert {"grasp_maps", "planning", "planning.rrt", "planning.ik"} <= set(d["timings"])
    assert d["steps"]["A1"]["part_tag"] == "leg"

    original = maps["table"]

    class NoLegs:
        def block(self, part):
            if part == "leg" or scene.objects["table"].part_tags[part] == "leg":
                raise KeyError(part)
            return original.block(part)

    maps["table"] = NoLegs()
    bad = plan_experiment(scene, tpg, GraspMapSource("baseline", cap=90), maps=maps)
    assert bad.status == "infeasible"
    assert bad.failed_action == "A1"
    assert "no grasps on table part" in bad.reason and "(leg)" in bad.reason
    assert bad.to_dict()["grasp_maps"] == "baseline, 90 grasps per object"
    with pytest.raises(InvalidInputError, match="kind"):
        GraspMapSource("random")


@pytest.mark.slow
def test_experiment1_with_real_part_based_grasp_maps(tmp_path):
    # The maps are support-aware (every grasp's hand clears the floor): the cup's handle block
    # is full and B1 is planned with the handle toward the chair too.
    # Algorithm 1's maps (20 grasps per part at most) on the scene's objects; the table is
    # grasped by a leg and turned over, the cup by its handle onto it, the chair by its back.
    from partgrasp.planner import GraspMapSource, plan_experiment

    scene, tpg = experiment1()
    row = plan_experiment(
        scene, tpg, GraspMapSource("part_based", per_part=20), PlanRequest(seed=0),
        cache_dir=tmp_path,
    )
    res = row.result
    assert res.status == "success", (row.reason, res.failures[-3:])
    by = {s.label: s for s in res.steps}
    assert (by["A1"].part_tag, by["B1"].part_tag, by["C1"].part_tag) == ("leg", "handle", "back")
    assert by["A1"].X_WO_goal[2, 2] == pytest.approx(-1.0, abs=1e-6)
    assert res.dense_check_ok
    assert recheck(scene, res, 0.0025)
    assert all(m["grasps_on_parts_of_interest"] <= 80 for m in row.maps.values())
    # The cache gives the same maps back.
    again = plan_experiment(scene, tpg, GraspMapSource("part_based"), PlanRequest(seed=0),
                            cache_dir=tmp_path)
    assert all(m["cached"] for m in again.maps.values())
    assert again.status == "success"


def test_retreat_goes_straight_up_when_the_approach_line_leaves_the_reach():
    # A hand placed low and far out, pointing back at the base with the wrist at joint 6's limit
    # (baseline-270 leg grasps of experiment 1): the straight line back along -z_H is not
    # trackable, straight up is, and it is checked against the placed object all along.
    import partgrasp.planner.manipulation as M
    from types import SimpleNamespace

    scene, tpg = experiment1()
    p = M._Planner(scene, tpg, stand_in_grasp_maps(scene), PlanRequest(), None)
    world = scene.build_world()
    col = world.collision
    away = np.eye(4)
    away[0, 3] = -2.0
    for n in ("table", "chair"):
        col.set_object_pose(col.object_id(n), away @ np.asarray(col.object_pose(col.object_id(n))))
    q_p = np.array([-1.605, -1.76, 1.856, 1.412, 0.142, 1.549, -1.263])
    assert abs(q_p[5]) > 1.5  # joint 6 near its 1.6 rad limit
    X_p = np.asarray(world.arm.fk(q_p))
    blk = SimpleNamespace(
        joints_pre=np.array([[0.0, 0.5, 0.5, 0.5]]),
        joints=np.array([[0.0, 1.2, 1.2, 1.2]]),
        standoff=np.array([0.0]),
    )
    world.set_hand_joints(blk.joints_pre[0])
    assert world.is_valid(q_p)
    with pytest.raises(M._Fail, match="reach"):
        p.line(world, q_p, X_p @ M._tz(-0.05), "retreat")
    oid = col.object_id("cup")
    opened, retreat = p.release(world, q_p, oid, blk, 0)
    moved = np.asarray(world.arm.fk(retreat[-1]))[:3, 3] - X_p[:3, 3]
    np.testing.assert_allclose(moved, [0.0, 0.0, 0.05], atol=2e-3)
    world.set_hand_joints(opened)
    assert all(world.is_valid(q) for q in retreat)
    # A lid just above the hand blocks the way up: the failure reported is the one along the
    # approach line.
    lid = np.eye(4)
    lid[:3, 3] = X_p[:3, 3] + [0.0, 0.0, 0.16]
    world.add_box("lid", [0.4, 0.4, 0.02], lid)
    world.set_hand_joints(opened)
    assert world.is_valid(q_p) and not all(world.is_valid(q) for q in retreat)
    with pytest.raises(M._Fail, match="reach") as err:
        p.release(world, q_p, oid, blk, 0)
    assert err.value.primitive == "retreat"


def test_pregrasp_failures_say_whether_the_arm_reaches_the_pose():
    # The table 1.6 m out: no posture of the arm reaches a leg's pregrasp, collisions or not,
    # and the failure says so (Table I's reasons distinguish reach from collision).
    import dataclasses

    scene, tpg = experiment1()
    table = scene.objects["table"]
    X = table.X_WO.copy()
    X[:2, 3] *= 1.6 / np.linalg.norm(X[:2, 3])
    scene.objects["table"] = dataclasses.replace(table, X_WO=X)
    maps = stand_in_grasp_maps(scene, per_part=2)
    res = plan_task(scene, TaskGraph((tpg.action("A1"),)), maps, PlanRequest(time_limit=20.0))
    assert res.status == "no_ik"
    pre = [f for f in res.failures if f["primitive"] == "pregrasp"]
    assert pre and all("out of the arm's reach" in f["message"] for f in pre), res.failures[:2]


def test_hand_takes_its_preshape_along_a_checked_path_from_home():
    # At the WAM's documented home posture the hand points at the shoulder: open (fingers
    # upright) it meets the shoulder housing, folded it clears it. A grasp whose preshape is the
    # open hand cannot unfold there: the arm moves to the pregrasp with the hand folded and the
    # hand takes its preshape there, each hand motion checked along its joint path.
    import dataclasses

    from partgrasp import _core
    from partgrasp.planner.manipulation import hand_motion_free
    from partgrasp.planner.scene import HOME_HAND

    pl = _core.planning
    scene, tpg = experiment1()
    home = dataclasses.replace(scene, start=np.asarray(pl.WamArm.home()),
                               start_hand=np.asarray(HOME_HAND))
    upright = np.asarray(pl.open_hand())
    world = home.build_world()
    world.set_hand_joints(upright)
    assert not world.is_valid(home.start)
    world.set_hand_joints(np.asarray(HOME_HAND))
    assert world.is_valid(home.start)
    assert not hand_motion_free(world, home.start, np.asarray(HOME_HAND), upright)
    back = home.objects["chair"].parts_tagged("back")[0]
    blk = stand_in_grasp_maps(home)["chair"].block(back)
    blk = dataclasses.replace(blk, joints_pre=np.tile(upright, (len(blk), 1)))
    one = TaskGraph([tpg.action("C1")], [])
    res = plan_task(home, one, {"chair": {back: blk}}, PlanRequest(seed=0))
    assert res.status == "success", (res.message, res.failures[-3:])
    segs = res.steps[0].segments
    assert [g.primitive for g in segs][:3] == ["move_to_pregrasp", "preshape", "approach"]
    np.testing.assert_allclose(segs[0].hand, HOME_HAND)
    np.testing.assert_allclose(segs[1].hand_end, upright)
    np.testing.assert_allclose(segs[1].path[0], segs[0].path[-1])
    assert res.dense_check_ok and recheck(home, res, 0.005)
    # The same plan replayed as if the hand had unfolded at home fails the re-check.
    unfolded = dataclasses.replace(home, start_hand=upright)
    assert not recheck(unfolded, res, 0.005)
    bad = plan_task(unfolded, one, {"chair": {back: blk}}, PlanRequest(seed=0))
    assert bad.status == "infeasible" and "start configuration is invalid" in bad.message


def test_scene_start_hand(tmp_path):
    from partgrasp.planner.scene import HOME_HAND

    text = """
[robot]
start = "{start}"
{hand}
[[objects]]
name = "cup"
builtin = "cup"
position = [0.5, 0.0, 0.0]
"""
    p = tmp_path / "s.toml"
    p.write_text(text.format(start="home", hand=""))
    np.testing.assert_allclose(load_scene(p).start_hand, HOME_HAND)
    p.write_text(text.format(start="ready", hand=""))
    np.testing.assert_allclose(load_scene(p).start_hand, [0.0] + [np.pi / 2] * 3)
    p.write_text(text.format(start="home", hand="hand = [0.0, 1.0, 1.0, 1.0]"))
    np.testing.assert_allclose(load_scene(p).start_hand, [0.0, 1.0, 1.0, 1.0])
    p.write_text(text.format(start="home", hand="hand = [0.0, 1.0, 3.0, 1.0]"))
    with pytest.raises(InvalidInputError, match=r"s.toml: \[robot\] hand\[2\]"):
        load_scene(p)



def test_hand_rises_before_its_preshape_when_it_cannot_open_where_it_is():
    # A slab 17 cm below the mounting face of the hand at the start posture (palm down): the
    # folded fingers clear it, fingers unfolding to upright would sweep into it. The hand first
    # rises 10 cm straight up as it is, takes its preshape there, then moves on.
    import dataclasses

    from partgrasp import _core
    from partgrasp.planner.manipulation import hand_motion_free
    from partgrasp.planner.scene import Obstacle, pose_xyz_yaw

    pl = _core.planning
    scene, tpg = experiment1()
    q0 = np.asarray(scene.start)
    arm = pl.WamArm(scene.X_WB)
    X = np.asarray(arm.fk(q0))
    folded, upright = np.array([0.0, 2.4, 2.4, 2.4]), np.asarray(pl.open_hand())
    slab = Obstacle("slab", (0.10, 0.10, 0.01), pose_xyz_yaw(X[:3, 3] + 0.17 * X[:3, 2], 0.0))
    sc = dataclasses.replace(scene, obstacles=[slab], start_hand=folded)
    world = sc.build_world()
    world.set_hand_joints(folded)
    assert world.is_valid(q0) and not hand_motion_free(world, q0, folded, upright)
    back = sc.objects["chair"].parts_tagged("back")[0]
    blk = stand_in_grasp_maps(sc)["chair"].block(back)
    blk = dataclasses.replace(blk, joints_pre=np.tile(upright, (len(blk), 1)))
    res = plan_task(sc, TaskGraph([tpg.action("C1")], []), {"chair": {back: blk}},
                    PlanRequest(seed=0))
    assert res.status == "success", (res.message, res.failures[-3:])
    segs = res.steps[0].segments
    assert [g.primitive for g in segs][:4] == ["raise", "preshape", "move_to_pregrasp",
                                               "approach"]
    rise = np.asarray(arm.fk(segs[0].path[-1]))[:3, 3] - X[:3, 3]
    np.testing.assert_allclose(rise, [0.0, 0.0, 0.10], atol=2e-3)
    np.testing.assert_allclose(segs[0].hand, folded)
    np.testing.assert_allclose(segs[1].hand_end, upright)
    assert res.dense_check_ok and recheck(sc, res, 0.005)


def test_no_path_when_the_search_cannot_get_past_a_wall_within_its_budget():
    # A wall between the arm and the chair, open below 0.45 m: with 50 configuration checks per
    # RRTConnect query (no deeper pass) the arm's way under it is not found for any grasp whose
    # pregrasp it reaches, and the task's status is the action's "no_path" (never an
    # exception); with 500 checks the same task is planned.
    import dataclasses

    from partgrasp.planner.manipulation import STATUSES
    from partgrasp.planner.scene import Obstacle, pose_xyz_yaw

    scene, tpg = experiment1()
    wall = Obstacle("wall", (0.04, 1.2, 0.6), pose_xyz_yaw([0.40, 0.0, 0.75], 0.0))
    sc = dataclasses.replace(scene, obstacles=[wall])
    one = TaskGraph([tpg.action("C1")], [])
    maps = stand_in_grasp_maps(sc, per_part=20)
    res = plan_task(sc, one, maps, PlanRequest(seed=0, rrt_checks=50, rrt_checks_retry=0))
    assert res.status == "no_path" and not res.steps, res.message
    assert "action C1 failed (no_path)" in res.message
    assert all(f["status"] in STATUSES for f in res.failures)
    assert any(f["primitive"] == "move_to_pregrasp" and f["status"] == "no_path"
               for f in res.failures)
    ok = plan_task(sc, one, maps, PlanRequest(seed=0, rrt_checks=500, rrt_checks_retry=0))
    assert ok.status == "success" and ok.dense_check_ok
