"""Experiment 2's robot scene (issue 8): objects resting on obstacles, the plier pegged in the cup.

The whole run (perception, demonstrations, grasp maps, plan) is the example's test
(tests/python/test_examples.py); these check the pieces it relies on, in well under a second each.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from partgrasp.experiments import ConfigError, builtin_config, load_config
from partgrasp.experiments.config import __file__ as _config_module

CONFIGS = Path(_config_module).parent / "configs"


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    text = (CONFIGS / "experiment2.toml").read_text()
    bad = text.replace(old, new, 1)
    assert bad != text, old
    path = tmp_path / "exp.toml"
    path.write_text(bad)
    return path


def test_the_plier_rests_on_its_stand() -> None:
    cfg = builtin_config("experiment2")
    plier = next(o for o in cfg.robot_objects if o.name == "plier")
    assert plier.on == ("stand",)
    stand = next(b for b in cfg.obstacles if b.name == "stand")
    assert stand.top == pytest.approx(0.12)
    assert all(o.on == () for o in cfg.robot_objects if o.name != "plier")
    assert cfg.to_dict()["robot_objects"][1]["on"] == ["stand"]
    assert cfg.to_dict()["obstacles"][0]["name"] == "stand"


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('on = "stand"', 'on = "shelf"',
         r"robot.objects\[1\] \(plier\).on: no obstacle named 'shelf' \(obstacles: stand\)"),
        ('on = "stand"', "on = []", r"robot.objects\[1\] \(plier\).on: must be an obstacle name"),
        ('on = "stand"', "on = 3", r"robot.objects\[1\] \(plier\).on: must be an obstacle name"),
        ('name = "stand"', 'name = "horse"',
         r"robot.obstacles\[0\].name: 'horse' is already the name of an object"),
        ('name = "stand"', 'name = "floor"', r"robot.obstacles\[0\].name: 'floor' is already"),
        ('kind = "plier"\nposition = [-0.22, -0.12]',
         'kind = "plier"\nposition = [-0.22, -0.12]\non = "stand"',
         r"demonstration.objects\[1\] \(plier\).on: the demonstration scene has no obstacles"),
    ],
)
def test_bad_supports_name_the_key(tmp_path: Path, old: str, new: str, message: str) -> None:
    with pytest.raises(ConfigError, match=rf"exp.toml: {message}"):
        load_config(_edited(tmp_path, old, new))


def test_supports_must_share_their_top(tmp_path: Path) -> None:
    path = _edited(tmp_path, 'on = "stand"', 'on = ["stand", "rail"]')
    # A second obstacle, 2 cm lower than the stand, among the robot's tables.
    path.write_text(path.read_text().replace(
        "[robot.goals.A2]", '[[robot.obstacles]]\nname = "rail"\nsize = [0.02, 0.1, 0.10]\n'
        "position = [0.3, 0.0, 0.05]\n\n[robot.goals.A2]", 1))
    with pytest.raises(ConfigError, match=r"\(plier\).on: the obstacles an object rests on must "
                                          r"have their tops at one height, got stand 0.12 m, "
                                          r"rail 0.1 m"):
        load_config(path)


def test_support_height_and_an_obstacle_not_under_the_object(tmp_path: Path) -> None:
    from partgrasp.errors import InvalidInputError
    from partgrasp.experiments.runner import REST_CLEARANCE, build_mesh, support_height

    cfg = builtin_config("experiment2")
    i = [o.name for o in cfg.robot_objects].index("plier")
    V = build_mesh(cfg.robot_objects[i]).vertices
    assert support_height(cfg, i, V) == pytest.approx(0.12 + REST_CLEARANCE)
    assert support_height(cfg, 0, build_mesh(cfg.robot_objects[0]).vertices) == 0.0
    # The stand moved 0.5 m aside: it no longer carries the plier, and the error says so.
    moved = load_config(_edited(tmp_path, "position = [0.505, -0.02, 0.06]",
                                "position = [0.505, 0.5, 0.06]"))
    with pytest.raises(InvalidInputError, match=r"robot.objects\[1\] \(plier\).on: obstacle "
                                                r"'stand' is not under the object's underside"):
        support_height(moved, i, V)


def _robot_scene(names: tuple[str, ...]):
    """Experiment 2's robot scene with the objects ``names`` and their ground-truth parts."""
    from partgrasp.experiments.runner import support_height
    from partgrasp.objects import make_object
    from partgrasp.planner.scene import Obstacle, Scene, SceneObject, pose_xyz_yaw

    cfg = builtin_config("experiment2")
    objects = {}
    for i, o in enumerate(cfg.robot_objects):
        if o.name not in names:
            continue
        b = make_object(o.kind, seed=o.seed, **dict(o.params))
        V = b.vertices * o.scale  # as runner.build_mesh makes it
        X = pose_xyz_yaw((*o.position, support_height(cfg, i, V)), o.yaw)
        objects[o.name] = SceneObject(o.name, V, b.faces, b.face_parts, tuple(b.part_tags), X,
                                      o.source)
    obstacles = [Obstacle(b.name, b.size, pose_xyz_yaw(b.position, b.yaw)) for b in cfg.obstacles]
    return Scene(objects=objects, obstacles=obstacles), cfg


def test_the_plier_goes_into_the_cup_jaws_first() -> None:
    from partgrasp.demo.actions import AugmentedAction
    from partgrasp.planner.manipulation import goal_poses

    scene, _ = _robot_scene(("cup", "plier"))
    plier, cup = scene.object("plier"), scene.object("cup")
    action = AugmentedAction(label="B2", object="plier", part="handle", part_class="handle",
                             relation="inside", target="cup")
    poses = {n: o.X_WO.copy() for n, o in scene.objects.items()}
    goals = goal_poses(scene, action, poses, (0.0, 90.0, 180.0, 270.0), 0.003)
    assert len(goals) == 4
    world = scene.build_world()
    oid = world.collision.object_id("plier")
    Vc = cup.world_vertices()
    rim = float(Vc[:, 2].max())
    handles = np.isin(np.arange(len(plier.part_tags)), plier.parts_tagged("handle"))
    jaws = np.isin(np.arange(len(plier.part_tags)), plier.parts_tagged("jaw"))
    for X in goals:
        assert np.allclose(X[:3, :3] @ X[:3, :3].T, np.eye(3))
        V = plier.world_vertices(X)
        # Upright (the plier's length along z), the held handles up, the jaws in the cup.
        ext = np.ptp(V, axis=0)
        assert ext[2] > 2.0 * max(ext[0], ext[1])
        handle_v = V[np.unique(plier.faces[handles[plier.face_parts]])]
        jaw_v = V[np.unique(plier.faces[jaws[plier.face_parts]])]
        assert handle_v[:, 2].max() > rim + 0.1
        assert jaw_v[:, 2].max() < rim
        # Resting 3 mm above the cavity's floor (the x1.4 cup's bottom is 8 mm thick) ...
        assert V[:, 2].min() == pytest.approx(0.0078 + 0.003, abs=0.002)
        # ... inside the cup's wall, touching nothing.
        assert not world.collision.object_collides_at(oid, X)


def test_shrec_variant_rests_the_plier_on_its_stand() -> None:
    from conftest import shrec_path
    from partgrasp.experiments.runner import REST_CLEARANCE, build_mesh, support_height

    data = shrec_path(201).parents[1]
    cfg = builtin_config("experiment2_shrec", data)
    names = [o.name for o in cfg.robot_objects]
    i = names.index("plier")
    plier = cfg.robot_objects[i]
    assert plier.object_class == "plier" and plier.on == ("stand",)
    V = build_mesh(plier).vertices
    assert np.ptp(V[:, 2]) == pytest.approx(0.025)
    assert support_height(cfg, i, V) == pytest.approx(0.12 + REST_CLEARANCE)
