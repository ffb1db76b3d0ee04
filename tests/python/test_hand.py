"""BarrettHand model, closing and grasp quality through the Python API."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

from partgrasp import _core
from partgrasp.errors import GeometryError, InvalidInputError
from partgrasp.hand import (
    LINK_NAMES,
    PALM_Z,
    PROXIMAL_MAX,
    GraspSimulator,
    collision_boxes,
    coupled_distal,
    hand_mesh,
    urdf_path,
    urdf_text,
)
from partgrasp.mesh import Mesh


def _bar(radius: float = 0.03, length: float = 0.2) -> Mesh:
    """A closed cylinder across the palm (axis along y), 2 mm above the palm surface."""
    tm = trimesh.creation.cylinder(radius=radius, height=length, sections=48)
    tm.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    tm.apply_translation([0.0, 0.0, PALM_Z + radius + 0.002])
    return Mesh.from_trimesh(tm)


def test_boxes_follow_the_joints():
    boxes = collision_boxes(np.zeros(4))
    assert [b.name for b in boxes] == list(LINK_NAMES)
    assert boxes[0].top_z == pytest.approx(PALM_Z)
    closed = collision_boxes([0.0, PROXIMAL_MAX, PROXIMAL_MAX, PROXIMAL_MAX])
    # Closing moves every finger box and never the palm.
    assert np.allclose(closed[0].X_HB, boxes[0].X_HB)
    for a, b in zip(boxes[1:], closed[1:]):
        assert not np.allclose(a.X_HB, b.X_HB)
    assert coupled_distal([0, 0.3, 0.6, 0.9]) == pytest.approx(np.array([0.1, 0.2, 0.3])
                                                               + np.radians(42))


def test_shipped_urdf_is_the_model():
    text = urdf_path().read_text()
    assert text == urdf_text()
    root = ET.fromstring(text)
    links = {link.get("name") for link in root.iter("link")}
    assert set(LINK_NAMES[1:]) <= links
    mimics = [j for j in root.iter("joint") if j.find("mimic") is not None]
    assert len(mimics) == 4  # three distal couplings and F2's spread


def test_power_grasp_on_bar_is_force_closure():
    sim = GraspSimulator(_bar())
    r = sim.close(np.eye(4), np.zeros(4))
    assert r.status == _core.hand.ClosingStatus.closed
    # Every finger touches (links 1-2 are F1, 3-4 F2, 5-6 F3; 0 is the palm).
    fingers = {(int(link) - 1) // 2 for link in r.contact_links if link > 0}
    assert fingers == {0, 1, 2}
    assert r.quality.force_closure and r.quality.epsilon > 0 and r.quality.volume > 0
    # Contact normals point into the bar, toward its axis.
    axis_point = np.array([0.0, 0.0, PALM_Z + 0.032])
    radial = r.contact_points - axis_point
    radial[:, 1] = 0.0
    side = np.abs(np.abs(r.contact_points[:, 1]) - 0.1) > 1e-6
    cos = np.sum(r.contact_normals * radial, axis=1) / np.linalg.norm(radial, axis=1)
    assert np.all(cos[side] < -0.95)


def test_same_grasp_without_friction_is_not_closure():
    sim = GraspSimulator(_bar(), friction=0.0)
    r = sim.close(np.eye(4), np.zeros(4))
    assert r.status == _core.hand.ClosingStatus.closed
    assert not r.quality.force_closure


def test_hand_mesh_places_boxes_in_object_frame():
    X = np.eye(4)
    X[:3, 3] = [1.0, 2.0, 3.0]
    m, links = hand_mesh(X, np.zeros(4))
    assert m.n_faces == 7 * 12 and links.shape == (84,)
    assert m.vertices[:, 2].min() == pytest.approx(3.0)


def test_rejects_bad_input():
    tm = trimesh.creation.box(extents=(0.1, 0.1, 0.1))
    closed = Mesh.from_trimesh(tm)
    with pytest.raises(GeometryError, match="watertight"):
        GraspSimulator(Mesh(closed.vertices, closed.faces[:-1]))
    sim = GraspSimulator(closed)
    with pytest.raises(InvalidInputError, match="theta1"):
        sim.simulate(np.eye(4), [0.0, np.nan, 0.0, 0.0])
    with pytest.raises(InvalidInputError, match="rotation"):
        sim.simulate(np.diag([2.0, 1.0, 1.0, 1.0]), np.zeros(4))
    with pytest.raises(InvalidInputError, match="shape"):
        sim.simulate(np.eye(4), np.zeros(3))
    with pytest.raises(InvalidInputError, match="friction"):
        GraspSimulator(closed, friction=-1.0)


def test_quality_known_answers():
    a = np.radians([0.0, 120.0, 240.0])
    P = np.column_stack([np.cos(a), np.sin(a), np.zeros(3)])
    good = _core.grasp.evaluate_contacts(P, -P)
    assert good.force_closure and good.rank == 6
    assert not _core.grasp.evaluate_contacts(P, -P, friction=0.0).force_closure
    a2 = np.radians([0.0, 120.0, 170.0])
    P2 = np.column_stack([np.cos(a2), np.sin(a2), np.zeros(3)])
    worse = _core.grasp.evaluate_contacts(P2, -P2)
    assert worse.epsilon < good.epsilon


def test_wrench_hull_quality_own_hull_matches_qhull():
    # The default 6-D hull is partgrasp's verified beneath-beyond hull (Quality.hull 1); qhull=True
    # forces qhull (3). Same decision, ε and volume up to the two joggles.
    a = np.radians([0.0, 120.0, 240.0])
    P = np.column_stack([np.cos(a), np.sin(a), np.zeros(3)])
    W = _core.grasp.primitive_wrenches(P, -P)
    ours = _core.grasp.wrench_hull_quality(W)
    ref = _core.grasp.wrench_hull_quality(W, qhull=True)
    assert ours.force_closure and ref.force_closure
    assert (ours.hull, ref.hull) == (1, 3)
    assert ours.stage == ref.stage == 0
    assert ours.epsilon == pytest.approx(ref.epsilon, rel=1e-7)
    assert ours.volume == pytest.approx(ref.volume, rel=1e-6)
    # A set decided before the 6-D hull (every contact pushing down on one face) names none.
    P1 = np.array([[0.2, 0.2, 0.5], [-0.2, 0.2, 0.5], [-0.2, -0.2, 0.5], [0.2, -0.2, 0.5]])
    N1 = np.tile([0.0, 0.0, -1.0], (4, 1))
    flat = _core.grasp.evaluate_contacts(P1, N1)
    assert not flat.force_closure and flat.hull == 0 and flat.stage > 0
