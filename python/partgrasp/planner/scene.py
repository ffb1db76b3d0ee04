"""Robot scenes: the WAM, the graspable objects, static obstacles, and where actions put things.

A scene file is TOML::

    [robot]
    base = [0.0, 0.0, 0.0]          # WAM base position on the floor (metres)
    start = "ready"                 # "ready", "home" or seven joint angles (radians)
    hand = [0.0, 1.571, 1.571, 1.571]  # optional: the hand's joints at the start (spread,
                                    # θ1, θ2, θ3); default: open (upright), folded at "home"

    [[objects]]
    name = "table"
    builtin = "table"               # a partgrasp.objects builder (ground-truth parts) ...
    seed = 0
    params = { height = 0.30 }      # optional: the builder's size parameters
    scale = 1.0                     # optional: uniform scale of the built mesh
    # mesh = "table.off"            # ... or a mesh file with `parts` = per-face labels file
    position = [0.55, 0.25, 0.0]    # object frame origin (the builders put z = 0 on the floor)
    yaw = 0.0                       # degrees about +z

    [[obstacles]]
    name = "pillar"
    size = [0.08, 0.08, 0.8]        # box, full side lengths
    position = [0.4, -0.1, 0.4]     # box centre

    [goals.A1]                      # where action A1 puts its object (optional)
    position = [0.55, 0.25]
    yaw = 90.0

    [planner]                       # PlanRequest fields (optional)
    time_limit = 10.0
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp import _core
from partgrasp.errors import InvalidInputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["HOME_HAND", "Goal", "Obstacle", "Scene", "SceneObject", "load_scene", "pose_xyz_yaw"]

#: The hand's joints (spread, θ1, θ2, θ3) at the start when the arm starts at "home": fingers
#: folded 2.4 rad (the BH8-280's proximal stop is 140° = 2.44 rad), which clears the shoulder.
HOME_HAND = (0.0, 2.4, 2.4, 2.4)


def pose_xyz_yaw(position: Any, yaw_deg: float = 0.0) -> np.ndarray:
    """(4, 4) pose: rotation by ``yaw_deg`` about +z, then translation."""
    p = np.asarray(position, dtype=np.float64).ravel()
    if p.size == 2:
        p = np.array([p[0], p[1], 0.0])
    X = np.eye(4)
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    X[:2, :2] = [[c, -s], [s, c]]
    X[:3, 3] = p
    return X


@dataclass(frozen=True, eq=False)
class SceneObject:
    """A graspable object: its mesh in its own frame O, part labels, and its initial pose.

    Attributes
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    face_parts : (m,) int
        Part id per face (index into ``part_tags``).
    part_tags : tuple of str
    X_WO : (4, 4) float
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    face_parts: np.ndarray
    part_tags: tuple[str, ...]
    X_WO: np.ndarray
    source: str = ""

    def parts_tagged(self, tag: str) -> list[int]:
        """Part ids whose tag is ``tag``, or ``tag`` given as ``"leg_2"`` (the 3rd leg, 0-based)."""
        ids = [i for i, t in enumerate(self.part_tags) if t == tag]
        if ids:
            return ids
        base, _, idx = tag.rpartition("_")
        if base and idx.isdigit():
            ids = [i for i, t in enumerate(self.part_tags) if t == base]
            if int(idx) < len(ids):
                return [ids[int(idx)]]
        return []

    def world_vertices(self, X_WO: np.ndarray | None = None) -> np.ndarray:
        X = self.X_WO if X_WO is None else X_WO
        return self.vertices @ X[:3, :3].T + X[:3, 3]


@dataclass(frozen=True)
class Obstacle:
    name: str
    size: tuple[float, float, float]
    X_WO: np.ndarray = field(compare=False)


@dataclass(frozen=True)
class Goal:
    """Where an action puts its object: a floor position (x, y) and a yaw (degrees)."""

    position: tuple[float, float] | None = None
    yaw: float | None = None


@dataclass(eq=False)
class Scene:
    """Objects, obstacles, robot base and start, goals per action label, planner options."""

    objects: dict[str, SceneObject]
    obstacles: list[Obstacle] = field(default_factory=list)
    X_WB: np.ndarray = field(default_factory=lambda: np.eye(4))
    start: np.ndarray = field(default_factory=lambda: np.asarray(_core.planning.WamArm.ready()))
    goals: dict[str, Goal] = field(default_factory=dict)
    planner: dict[str, Any] = field(default_factory=dict)
    source: str = ""
    #: Hand joints (spread, θ1, θ2, θ3) at the start; the first action's preshape segment opens
    #: the hand from them along a checked path.
    start_hand: np.ndarray = field(default_factory=lambda: np.asarray(_core.planning.open_hand()))

    def object(self, name: str) -> SceneObject:
        try:
            return self.objects[name]
        except KeyError:
            raise InvalidInputError(
                f"{self.source or 'scene'}: no object named {name!r} "
                f"(have {', '.join(self.objects)})"
            ) from None

    def build_world(self, poses: Mapping[str, np.ndarray] | None = None) -> Any:
        """A :class:`partgrasp._core.planning.WamWorld` with the floor, obstacles and objects."""
        world = _core.planning.WamWorld(self.X_WB, True)
        for o in self.obstacles:
            world.add_box(o.name, np.asarray(o.size, dtype=np.float64), o.X_WO)
        for name, obj in self.objects.items():
            X = obj.X_WO if poses is None or name not in poses else poses[name]
            world.add_mesh(name, obj.vertices, obj.faces, X)
        return world


def _vec(
    d: Mapping[str, Any], key: str, n: int | tuple[int, ...], where: str, default: Any = None
) -> np.ndarray:
    if key not in d:
        if default is None:
            raise InvalidInputError(f"{where}: missing {key!r}")
        return np.asarray(default, dtype=np.float64)
    v = d[key]
    sizes = (n,) if isinstance(n, int) else n
    if (
        not isinstance(v, list)
        or len(v) not in sizes
        or not all(isinstance(x, (int, float)) for x in v)
    ):
        raise InvalidInputError(
            f"{where}: {key!r} must be a list of {' or '.join(map(str, sizes))} numbers, got {v!r}"
        )
    a = np.asarray(v, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise InvalidInputError(f"{where}: {key!r} has non-finite values")
    return a


def _number(d: Mapping[str, Any], key: str, where: str, default: float) -> float:
    v = d.get(key, default)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        raise InvalidInputError(f"{where}: {key!r} must be a number, got {v!r}")
    return float(v)


def _check_keys(d: Mapping[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise InvalidInputError(f"{where}: unknown field(s) {', '.join(unknown)}")


def _load_object(d: Mapping[str, Any], where: str, base_dir: Path) -> SceneObject:
    _check_keys(
        d,
        {"name", "builtin", "seed", "params", "scale", "mesh", "parts", "tags", "position", "yaw"},
        where,
    )
    name = d.get("name")
    if not isinstance(name, str) or not name:
        raise InvalidInputError(f"{where}: 'name' must be a non-empty string")
    X = pose_xyz_yaw(_vec(d, "position", 3, where), _number(d, "yaw", where, 0.0))
    if ("builtin" in d) == ("mesh" in d):
        raise InvalidInputError(f"{where}: give exactly one of 'builtin' or 'mesh'")
    if "builtin" in d:
        from partgrasp.objects import make_object

        seed = d.get("seed", 0)
        if not isinstance(seed, int):
            raise InvalidInputError(f"{where}: 'seed' must be an integer")
        params = d.get("params", {})
        if not isinstance(params, Mapping) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in params.values()
        ):
            raise InvalidInputError(f"{where}: 'params' must be a table of numbers")
        scale = _number(d, "scale", where, 1.0)
        if not scale > 0:
            raise InvalidInputError(f"{where}: 'scale' must be positive, got {scale}")
        try:
            b = make_object(str(d["builtin"]), seed=seed, **{str(k): float(v) for k, v in params.items()})
        except (ValueError, TypeError) as exc:
            raise InvalidInputError(f"{where}: builtin {d['builtin']!r}: {exc}") from None
        query = "".join(f"&{k}={v}" for k, v in sorted(params.items()))
        return SceneObject(
            name,
            np.asarray(b.vertices) * scale,
            b.faces,
            b.face_parts,
            tuple(b.part_tags),
            X,
            f"builtin:{d['builtin']}?seed={seed}{query}" + (f" (x{scale:g})" if scale != 1 else ""),
        )
    from partgrasp.mesh import load_mesh

    mesh = load_mesh(base_dir / str(d["mesh"]))
    if "parts" not in d or "tags" not in d:
        raise InvalidInputError(
            f"{where}: a mesh object needs 'parts' (file of per-face labels) and 'tags'"
        )
    labels = np.loadtxt(base_dir / str(d["parts"]), dtype=np.int64).ravel()
    if labels.shape[0] != mesh.n_faces:
        raise InvalidInputError(
            f"{where}: {d['parts']} has {labels.shape[0]} labels for {mesh.n_faces} faces"
        )
    tags = tuple(str(t) for t in d["tags"])
    if labels.min() < 0 or labels.max() >= len(tags):
        raise InvalidInputError(f"{where}: part labels must index 'tags' (0..{len(tags) - 1})")
    return SceneObject(
        name, np.asarray(mesh.vertices), np.asarray(mesh.faces), labels, tags, X, str(d["mesh"])
    )


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read a scene TOML file (see the module docstring); errors name the file and field."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise InvalidInputError(f"{p}: not a readable TOML file ({exc})") from None
    return scene_from_dict(data, source=str(p), base_dir=p.parent)


def scene_from_dict(
    data: Mapping[str, Any], source: str = "scene", base_dir: Path | None = None
) -> Scene:
    """Build a :class:`Scene` from the parsed TOML tables."""
    base_dir = base_dir or Path(".")
    _check_keys(data, {"robot", "objects", "obstacles", "goals", "planner"}, source)
    robot = data.get("robot", {})
    _check_keys(robot, {"base", "start", "yaw", "hand"}, f"{source}: [robot]")
    X_WB = pose_xyz_yaw(
        _vec(robot, "base", 3, f"{source}: [robot]", [0, 0, 0]),
        _number(robot, "yaw", f"{source}: [robot]", 0.0),
    )
    start_raw = robot.get("start", "ready")
    if start_raw in ("ready", "home"):
        arm = _core.planning.WamArm
        start = np.asarray(arm.ready() if start_raw == "ready" else arm.home())
    else:
        start = _vec(robot, "start", 7, f"{source}: [robot]")
    if "hand" in robot:
        start_hand = _vec(robot, "hand", 4, f"{source}: [robot]")
        limits = np.array([_core.hand.SPREAD_MAX] + [_core.hand.PROXIMAL_MAX] * 3)
        bad = np.flatnonzero((start_hand < 0.0) | (start_hand > limits))
        if bad.size:
            i = int(bad[0])
            raise InvalidInputError(
                f"{source}: [robot] hand[{i}] = {start_hand[i]} is outside [0, {limits[i]:.3f}]"
            )
    elif start_raw == "home":
        # At the documented home posture the forearm folds back along the upper arm and the hand
        # points at the shoulder: open (fingers upright) it meets the shoulder housing, folded
        # it clears it (the arm's rest posture with the fingers closed).
        start_hand = np.asarray(HOME_HAND)
    else:
        start_hand = np.asarray(_core.planning.open_hand())
    objects: dict[str, SceneObject] = {}
    for i, od in enumerate(data.get("objects", [])):
        o = _load_object(od, f"{source}: objects[{i}]", base_dir)
        if o.name in objects:
            raise InvalidInputError(f"{source}: objects[{i}]: duplicate name {o.name!r}")
        objects[o.name] = o
    if not objects:
        raise InvalidInputError(f"{source}: no [[objects]]")
    obstacles = []
    for i, od in enumerate(data.get("obstacles", [])):
        where = f"{source}: obstacles[{i}]"
        _check_keys(od, {"name", "size", "position", "yaw"}, where)
        size = _vec(od, "size", 3, where)
        if np.any(size <= 0):
            raise InvalidInputError(f"{where}: 'size' must be positive")
        name = str(od.get("name", f"obstacle{i}"))
        if name in objects or any(o.name == name for o in obstacles):
            raise InvalidInputError(f"{where}: duplicate name {name!r}")
        obstacles.append(
            Obstacle(
                name,
                (float(size[0]), float(size[1]), float(size[2])),
                pose_xyz_yaw(_vec(od, "position", 3, where), _number(od, "yaw", where, 0.0)),
            )
        )
    goals = {}
    for label, gd in data.get("goals", {}).items():
        where = f"{source}: [goals.{label}]"
        _check_keys(gd, {"position", "yaw"}, where)
        pos = _vec(gd, "position", 2, where) if "position" in gd else None
        goals[str(label)] = Goal(
            None if pos is None else (float(pos[0]), float(pos[1])),
            _number(gd, "yaw", where, 0.0) if "yaw" in gd else None,
        )
    planner = dict(data.get("planner", {}))
    return Scene(objects, obstacles, X_WB, start, goals, planner, source, start_hand)
