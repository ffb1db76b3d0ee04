"""The ODE demonstration scene with the procedural objects: physics is real (issue 7), the hand
model, virtual grasping's hold test, task scripts."""

from __future__ import annotations

import json

import numpy as np
import pytest

from partgrasp._core import physics as P
from partgrasp.demo import HAND_JOINT_NAMES
from partgrasp.demo.hand_model import HandModel, J
from partgrasp.demo.replay import contacts_hold
from partgrasp.demo.task_script import TaskScript, experiment_script, load_task_script
from partgrasp.errors import InvalidInputError
from partgrasp.objects import make_object


def _pose(x=0.0, y=0.0, z=0.0, R=None):
    X = np.eye(4)
    if R is not None:
        X[:3, :3] = R
    X[:3, 3] = (x, y, z)
    return X


def _settle(scene, seconds=2.0):
    for _ in range(int(seconds / 0.01)):
        scene.step(0.01, 4)


@pytest.fixture(scope="module")
def cup():
    return make_object("cup", resolution=16)


@pytest.fixture(scope="module")
def table():
    return make_object("table", resolution=16)


@pytest.mark.parametrize("x, y, height", [(0.03, -0.02, 0.02), (0.03, 0.02, 0.02),
                                          (-0.08, 0.0, 0.01), (0.03, 0.02, 0.09)])
def test_released_cup_above_the_table_rests_on_its_top(cup, table, x, y, height):
    s = P.Scene()
    t = s.add_object("table", table.vertices, table.faces, 600.0, _pose())
    top = table.vertices[:, 2].max()
    c = s.add_object("cup", cup.vertices, cup.faces, 1500.0, _pose(x, y, top + height))
    _settle(s)
    assert s.object_vertices_world(c)[:, 2].min() == pytest.approx(top, abs=0.003)
    assert np.linalg.norm(s.linear_velocity(c)) < 0.01
    assert s.object_pose(c)[2, 2] > 0.99  # upright
    assert np.hypot(*(s.object_pose(c)[:2, 3] - (x, y))) < 0.01  # where it was let go
    assert s.object_vertices_world(t)[:, 2].min() == pytest.approx(0.0, abs=0.002)


def test_released_cup_over_the_floor_ends_on_the_floor(cup):
    s = P.Scene()
    c = s.add_object("cup", cup.vertices, cup.faces, 1500.0, _pose(0.4, 0.1, 0.2))
    _settle(s, 1.5)
    assert s.object_vertices_world(c)[:, 2].min() == pytest.approx(0.0, abs=0.002)
    assert s.object_pose(c)[0, 3] == pytest.approx(0.4, abs=0.005)


def test_turned_table_ends_upside_down(table):
    s = P.Scene()
    flipped = np.diag([1.0, -1.0, -1.0])
    t = s.add_object("table", table.vertices, table.faces, 600.0, _pose(0, 0, 0.25, flipped))
    _settle(s)
    X = s.object_pose(t)
    assert X[2, 2] < -0.99  # its up axis points down
    V = s.object_vertices_world(t)
    assert V[:, 2].min() == pytest.approx(0.0, abs=0.003)
    # The top lies on the floor, legs up: the highest point is a leg's end at the table height.
    assert V[:, 2].max() == pytest.approx(table.vertices[:, 2].max(), abs=0.005)


def test_mass_is_density_times_enclosed_volume(cup):
    s = P.Scene()
    c = s.add_object("cup", cup.vertices, cup.faces, 1500.0, _pose())
    vol, com, inertia = P.mesh_mass_properties(cup.vertices, cup.faces)
    assert s.volume(c) == pytest.approx(vol)
    assert s.mass(c) == pytest.approx(1500.0 * vol)
    # The cup's wall and floor: far less than the solid cylinder it fits in.
    assert 0 < vol < 0.5 * np.pi * 0.035**2 * 0.08
    assert np.all(np.linalg.eigvalsh(inertia) > 0)


def test_scene_errors_name_the_problem(cup):
    s = P.Scene()
    with pytest.raises(InvalidInputError, match="density"):
        s.add_object("cup", cup.vertices, cup.faces, 0.0, _pose())
    with pytest.raises(InvalidInputError, match="out of range"):
        bad = cup.faces.copy()
        bad[5, 0] = 10**6
        s.add_object("cup", cup.vertices, bad, 1000.0, _pose())
    with pytest.raises(InvalidInputError, match="rigid"):
        s.add_object("cup", cup.vertices, cup.faces, 1000.0, 2 * np.eye(4))
    with pytest.raises(ValueError, match="out of range"):
        s.object_pose(3)


def test_hand_model_kinematics():
    hand = HandModel()
    assert hand.n_links == 16
    q = np.zeros(len(HAND_JOINT_NAMES))
    X = hand.link_poses(q, np.eye(4))
    assert X.shape == (16, 4, 4)
    # Flat hand: every finger link lies in the palm plane (y = 0) beyond the palm, along +z.
    idx = [hand.link_index[f"index_{k}"] for k in range(3)]
    assert np.allclose(X[idx, 1, 3], 0.0)
    assert np.all(np.diff(X[idx, 2, 3]) > 0)
    # Flexion closes towards the palm side (-y).
    q[J["index_mcp"]] = q[J["index_pip"]] = 1.2
    Xc = hand.link_poses(q, np.eye(4))
    assert Xc[idx[2], 1, 3] < -0.03
    # Vectorised over samples, and the wrist pose carries everything rigidly.
    T = np.eye(4)
    T[:3, 3] = (0.1, 0.2, 0.3)
    many = hand.link_poses(np.stack([q, q]), np.stack([np.eye(4), T]))
    assert many.shape == (2, 16, 4, 4)
    assert np.allclose(many[1][:, :3, 3] - many[0][:, :3, 3], (0.1, 0.2, 0.3))
    with pytest.raises(InvalidInputError):
        hand.link_poses(np.zeros(21), np.eye(4))


def test_hand_links_sense_an_object_without_moving_it(cup):
    s = P.Scene()
    c = s.add_object("cup", cup.vertices, cup.faces, 1500.0, _pose())
    hand = HandModel()
    hand.add_to_scene(s)
    q = np.zeros(len(HAND_JOINT_NAMES))
    # Palm vertical (hand frame = world frame: back of the hand +y, fingers up), its inner face
    # 2 mm into the cup's +y side.
    X = _pose(0.0, 0.035 + hand.palm_half_thickness - 0.002, -0.02)
    s.set_hand_poses(hand.link_poses(q, X), 0.01)
    _settle(s, 0.3)
    con = s.hand_contacts()
    assert len(con["link"]) > 0
    assert set(con["link"].tolist()) == {0}  # only the palm touches
    assert np.all(con["normal"][:, 1] > 0.7)  # out of the cup's +y side
    assert s.object_pose(c)[1, 3] == pytest.approx(0.0, abs=1e-3)


def test_contacts_hold_needs_two_digits_in_opposition_inside_their_cones():
    # contacts_hold is the 6-D wrench-space test (more in test_demo_grasping.py); with two
    # contacts it reduces to Nguyen's condition: the segment inside both friction cones.
    fol = HandModel().finger_of_link()
    thumb, index = 3, 6  # thumb_2 and index_2 are links of different digits
    p = np.array([[0.0, 0.0, 0.0], [0.0, 0.02, 0.0]])
    opposing = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
    assert contacts_hold(np.array([thumb, index]), p, opposing, fol)
    # Same digit: a finger lying on both sides of an edge does not hold.
    assert not contacts_hold(np.array([index, index]), p, opposing, fol)
    # Normals on the same side: nothing squeezes.
    same = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    assert not contacts_hold(np.array([thumb, index]), p, same, fol)
    # 50° off the line of action with μ = 0.8 (cone 38.7°) slips; 30° holds.
    for deg, ok in ((30.0, True), (50.0, False)):
        a = np.radians(deg)
        n = np.array([[0.0, -np.cos(a), np.sin(a)], [0.0, 1.0, 0.0]])
        assert contacts_hold(np.array([thumb, index]), p, n, fol, friction=0.8) is ok


def test_task_scripts_round_trip_and_errors(tmp_path):
    s = experiment_script(1, "C1A1B1")
    assert [st.label for st in s.steps] == ["C1", "A1", "B1"]
    again = TaskScript.from_dict(json.loads(json.dumps(s.to_dict())))
    assert again.to_dict() == s.to_dict()
    toml = tmp_path / "task.toml"
    toml.write_text(
        'name = "t"\n[[objects]]\nname = "cup"\nposition = [0.1, 0.2]\n'
        '[[steps]]\nlabel = "X"\nobject = "cup"\npart = "handle"\nrelation = "on_top_of"\n')
    with pytest.raises(InvalidInputError, match=r"step 1 \(X\): field 'target'"):
        load_task_script(toml)
    toml.write_text(
        'name = "t"\n[[objects]]\nname = "cup"\n'
        '[[steps]]\nobject = "cup"\npart = "handle"\nrelation = "on_ground"\nturned = "yes"\n')
    with pytest.raises(InvalidInputError, match=r"task.toml.*step 1: field 'turned'"):
        load_task_script(toml)
    js = tmp_path / "task.json"
    js.write_text(json.dumps({"objects": [{"name": "mug", "kind": "cupp"}]}))
    with pytest.raises(InvalidInputError, match=r"objects\[0\] \(mug\): field 'kind'"):
        load_task_script(js)
    ok = tmp_path / "ok.json"
    ok.write_text(json.dumps(s.to_dict()))
    assert load_task_script(ok).to_dict() == s.to_dict()
