"""Virtual grasping (issue 7): the onset test is 6-D force closure of the hand's contact set with
a grasp-wrench-space metric, a grasp neither flickers nor outlives the open hand, and a replay
draws its key moments (PNG frames, animated GIF)."""

from __future__ import annotations

import io

import numpy as np
import pytest

from partgrasp.demo.hand_model import HandModel
from partgrasp.demo.replay import ReplayOptions, contacts_hold, hold_quality, replay
from partgrasp.demo.scene import DemoScene
from partgrasp.demo.synth import SynthOptions, Synthesizer
from partgrasp.demo.task_script import TaskScript

HAND = HandModel()
FOL = HAND.finger_of_link()
L = HAND.link_index
THUMB, INDEX, MIDDLE, PALM = L["thumb_2"], L["index_2"], L["middle_2"], L["palm"]

# A 4 x 3 x 2 cm box centred on the origin; normals point out of the object (ODE's convention).
HALF = np.array([0.02, 0.015, 0.01])


def _q(links, points, normals, **kw):
    return hold_quality(np.array(links), np.array(points, float), np.array(normals, float), FOL,
                        center=np.zeros(3), torque_scale=0.03, **kw)


def test_pinch_with_two_opposing_contacts_on_a_box_is_force_closure():
    # Thumb on the -y face, index on the +y face: a pinch.
    p = [[0.0, -HALF[1], 0.0], [0.0, HALF[1], 0.0]]
    n = [[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]
    q = _q([THUMB, INDEX], p, n)
    assert q.force_closure and q.epsilon > 0 and q.volume > 0
    assert q.n_digits == 2
    # The soft-finger torsion is what resists a twist about the line joining the fingertips: two
    # hard point contacts are never 6-D force closure.
    assert not _q([THUMB, INDEX], p, n, torsion_radius=0.0).force_closure
    # Friction matters: 50° off the line of action with μ = 0.8 (cone 38.7°) slips, 30° holds.
    for deg, ok in ((30.0, True), (50.0, False)):
        a = np.radians(deg)
        tilted = [[0.0, -np.cos(a), np.sin(a)], [0.0, 1.0, 0.0]]
        assert _q([THUMB, INDEX], p, tilted, friction=0.8).force_closure is ok


def test_three_finger_grasp_is_force_closure_with_a_larger_epsilon():
    # Thumb on -y, index and middle on +y spread along x: the tripod grasp of a small box.
    p = [[0.0, -HALF[1], 0.0], [0.012, HALF[1], 0.0], [-0.012, HALF[1], 0.0]]
    n = [[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
    three = _q([THUMB, INDEX, MIDDLE], p, n)
    pinch = _q([THUMB, INDEX], p[:2], n[:2])
    assert three.force_closure
    assert three.epsilon > pinch.epsilon
    assert contacts_hold(np.array([THUMB, INDEX, MIDDLE]), np.array(p), np.array(n), FOL,
                         center=np.zeros(3), torque_scale=0.03)


def test_contacts_on_one_face_only_never_hold():
    # Palm and three fingertips all on the top face: they push, nothing pushes back.
    p = [[0.0, 0.0, HALF[2]], [0.015, 0.01, HALF[2]], [-0.015, 0.01, HALF[2]],
         [0.0, -0.012, HALF[2]]]
    n = [[0.0, 0.0, 1.0]] * 4
    q = _q([PALM, THUMB, INDEX, MIDDLE], p, n)
    assert not q.force_closure and q.epsilon == 0 and q.volume == 0
    # Opposing contacts of one digit (a finger lying across an edge) do not hold either.
    opp = [[0.0, -HALF[1], 0.0], [0.0, HALF[1], 0.0]]
    assert not _q([INDEX, L["index_1"]], opp, [[0, -1, 0], [0, 1, 0]]).force_closure
    assert not _q([INDEX], opp[:1], [[0, -1, 0]]).force_closure
    # Palm and thumb alone, even opposing, are no grasp: a finger must take part.
    assert not _q([PALM, THUMB], opp, [[0, -1, 0], [0, 1, 0]]).force_closure
    assert _q([PALM, INDEX], opp, [[0, -1, 0], [0, 1, 0]]).force_closure


def test_replay_options_are_validated():
    with pytest.raises(ValueError, match="onset_epsilon"):
        ReplayOptions(onset_epsilon=-1.0)
    with pytest.raises(ValueError, match="cone_edges"):
        ReplayOptions(cone_edges=2)


TASK = {
    "name": "one-step",
    "objects": [{"name": "cup", "kind": "cup", "position": [0.0, 0.05]}],
    "steps": [{"label": "P", "object": "cup", "part": "handle", "relation": "on_ground",
               "goal": [0.15, 0.12]}],
}


@pytest.fixture(scope="module")
def one_step():
    script = TaskScript.from_dict(TASK)
    syn = Synthesizer(script, SynthOptions(seed=7))
    stream = syn.run()
    result = replay(stream, DemoScene.from_script(script), ReplayOptions(record_every=5))
    return stream, result


@pytest.mark.slow
def test_grasp_begins_in_force_closure_and_ends_when_the_hand_opens(one_step):
    stream, result = one_step
    # One grasp for one step: no flicker (a second onset would be a second grasp).
    assert len(result.grasps) == 1
    g = result.grasps[0]
    opts = ReplayOptions()
    assert g.quality.force_closure and g.epsilon >= opts.onset_epsilon and g.volume > 0
    assert g.object == "cup" and result.scene["cup"].part_tags[g.part] == "handle"
    # The release comes as the fingers extend: mean MCP+PIP flexion is lower at the release
    # than at the onset by at least the opening margin.
    from partgrasp.demo.replay import _flexion_columns

    cols = _flexion_columns()
    flex = stream.joints[:, cols].mean(axis=1)
    assert g.end > g.start
    assert flex[g.end] < flex[g.start] - opts.open_by
    # ... and not before: the hand was still closed through the carry.
    mid = (g.start + g.end) // 2
    assert flex[mid] > flex[g.start] - opts.open_by
    assert g.settled


@pytest.mark.slow
def test_replay_writes_key_frames_and_an_animation(one_step, tmp_path):
    from PIL import Image

    from partgrasp.demo.frames import key_frames, render_replay

    _, result = one_step
    keys = key_frames(result, per_action=3, labels=["P"])
    assert [c.split(":")[1].split()[0] for _, c, _ in keys] == ["grasp", "carry", "release"]
    assert keys[0][2] is not None and len(keys[0][2]) == len(result.grasps[0].links)
    pics = render_replay(result, tmp_path / "frames", tmp_path / "replay.gif", per_action=3,
                         labels=["P"], gif_frames=4, size=2.0, dpi=50)
    assert [p.name for p in pics.frames] == ["frame_000.png", "frame_001.png", "frame_002.png"]
    images = [np.asarray(Image.open(p).convert("RGB"), dtype=np.int64) for p in pics.frames]
    assert all(im.shape == images[0].shape for im in images)
    # Consecutive frames show different moments: the hand and the cup moved.
    for a, b in zip(images, images[1:]):
        assert np.abs(a - b).sum(axis=2).astype(bool).mean() > 0.002
    gif = Image.open(io.BytesIO(pics.gif.read_bytes()))
    assert gif.format == "GIF" and gif.n_frames >= 4
    with pytest.raises(ValueError, match="frames_dir or gif"):
        render_replay(result)
