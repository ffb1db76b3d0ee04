"""The grasp-map support check models the WAM wrist with its own copy of the planner's shapes."""

from __future__ import annotations

import numpy as np

from partgrasp import _core


def test_graspmap_wrist_matches_the_planners_wam_links():
    # Algorithm 1 rejects grasps whose wrist would cross the floor with constants of its own (the
    # graspmap area does not link the planning area); if the arm model changes, they must follow,
    # or grasp maps would keep grasps the planner then rejects (or drop ones it could use).
    shapes = _core.planning.wam_link_shapes()
    (sphere,) = shapes[6]
    (cylinder,) = shapes[7]
    assert sphere.kind == _core.collision.Shape.Kind.sphere
    assert cylinder.kind == _core.collision.Shape.Kind.cylinder
    gm = _core.graspmap
    assert np.isclose(sphere.size[0], gm.WRIST_SPHERE_RADIUS)
    assert np.isclose(cylinder.size[0], gm.WRIST_CYLINDER_RADIUS)
    # The link-7 cylinder spans the wrist centre to the mounting face: d7 of the DH table.
    assert np.isclose(cylinder.size[1], gm.WRIST_OFFSET)
    assert np.allclose(sphere.X_LS, np.eye(4))
    assert np.isclose(cylinder.X_LS[2, 3], -gm.WRIST_OFFSET / 2)
