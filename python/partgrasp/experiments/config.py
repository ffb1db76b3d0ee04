"""Experiment configurations (paper §V): what `partgrasp run CONFIG` reads.

A config describes the two environments that share one ontology — the **demonstration** scene
(the virtual hand's) and the **robot** scene (the WAM's, with different but similarly shaped
objects and optional static obstacles) — the demonstrated task, and the budgets of the robot
side. TOML, one file::

    format = "partgrasp-experiment"
    version = 1
    name = "experiment-1"
    description = "Table by a leg turned over, cup by the handle onto it, chair by the back."
    seed = 0                                  # every random choice derives from it

    [[demonstration.objects]]                 # the demonstrator's scene, on the floor (z = 0)
    name = "table"                            # scene name, used by the steps
    kind = "table"                            # a built-in object (partgrasp objects) ...
    # mesh = "meshes/table.off"               # ... or a mesh file (relative to the config;
                                              # "{data}/off/143.off" names the --data folder)
    # up = "+y"                               # mesh files: the mesh axis that points up
    # height = 0.16                           # mesh files: scaled to this height (metres)
    # class = "table"                         # optional recognition override (recorded)
    seed = 0                                  # built-in proportions (0 = canonical)
    scale = 1.0                               # uniform scale of the object
    params = { height = 0.16 }                # built-in size parameters (optional)
    position = [0.0, 0.16]                    # metres on the floor
    yaw = 0.0                                 # degrees about +z
    # on = "stand"                            # robot objects: resting on these obstacles'
                                              # tops instead of the floor (a name or a list)

    [[steps]]                                 # the task, one pick-and-place each (A1, B1, ...)
    label = "A1"
    object = "table"
    part = "leg"                              # a part tag of the object's class
    relation = "on_ground"                    # on_ground | on_top_of | right_of | left_of | inside
    turned = true
    goal = [0.0, 0.18]                        # optional (x, y) for on_ground

    [[demonstrations]]                        # each demonstration performs the steps in an order
    order = ["A1", "B1", "C1"]                # or: recording = "demo1.pgrec"
    seed = 1                                  # optional: the synthetic demonstrator's seed
                                              # (default: the config's seed + the demo's number)

    [[robot.objects]]                         # the robot's scene: same names, other shapes
    name = "table" ...                        # same keys as demonstration.objects
    [[robot.obstacles]]                       # static boxes
    name = "pillar"                           # optional (default obstacle<i>), for `on`
    size = [0.1, 0.1, 0.5]
    position = [0.3, 0.4, 0.25]               # centre (x, y, z)
    yaw = 0.0
    [robot.goals.A1]                          # optional robot-side goal positions (x, y) by label
    position = [0.55, 0.25]

    [grasps]
    per_part = 20                             # part-based grasps per part of interest
    baseline = [90, 270]                      # OpenRAVE-style grasps per object, 0 entries skip it
    [planning]
    time_limit = 10.0                         # seconds per motion query
    [segmentation]                            # optional keyword overrides of partgrasp.segment

Every error names the file and the key (``exp.toml: robot.objects[2] (chair): unknown key
'colour'``). The built-in configs (`builtin_config`) are ``experiment1``,
``experiment1_obstacles``, ``experiment2`` and, with robot objects from SHREC'07 (``--data``),
``experiment1_shrec`` and ``experiment2_shrec``.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from partgrasp.demo.actions import RELATIONS
from partgrasp.errors import InvalidInputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = [
    "BUILTIN_CONFIGS",
    "ConfigError",
    "DemonstrationSpec",
    "ExperimentConfig",
    "ObjectSpec",
    "ObstacleSpec",
    "StepSpec",
    "builtin_config",
    "load_config",
]

BUILTIN_CONFIGS: tuple[str, ...] = ("experiment1", "experiment1_obstacles", "experiment2",
                                     "experiment1_shrec", "experiment2_shrec")
FORMAT = "partgrasp-experiment"


class ConfigError(InvalidInputError):
    """A malformed experiment config; the message names the file and the key."""


@dataclass(frozen=True)
class ObjectSpec:
    """One object of a scene: a built-in kind or a mesh file, and where it stands."""

    name: str
    kind: str | None
    mesh: Path | None
    seed: int = 0
    scale: float = 1.0
    params: Mapping[str, float] = field(default_factory=dict)
    position: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    up: str = "+z"
    height: float | None = None
    object_class: str | None = None
    on: tuple[str, ...] = ()

    @property
    def source(self) -> str:
        """The mesh spec the CLI understands (``builtin:table?seed=3`` or a path)."""
        return str(self.mesh) if self.mesh is not None else f"builtin:{self.kind}?seed={self.seed}"


@dataclass(frozen=True)
class ObstacleSpec:
    """A static box obstacle of the robot scene (an object can rest on its top: ``on``)."""

    size: tuple[float, float, float]
    position: tuple[float, float, float]
    yaw: float = 0.0
    name: str = ""

    @property
    def top(self) -> float:
        """Height of the box's top face (metres)."""
        return self.position[2] + 0.5 * self.size[2]

    def covers(self, xy: tuple[float, float]) -> bool:
        """Whether the point (x, y) lies over the box's top face."""
        c, s = math.cos(math.radians(self.yaw)), math.sin(math.radians(self.yaw))
        dx, dy = xy[0] - self.position[0], xy[1] - self.position[1]
        u, v = c * dx + s * dy, -s * dx + c * dy
        return abs(u) <= 0.5 * self.size[0] and abs(v) <= 0.5 * self.size[1]


@dataclass(frozen=True)
class StepSpec:
    """One step of the task (an augmented action to demonstrate)."""

    label: str
    object: str
    part: str
    relation: str
    target: str | None = None
    turned: bool = False
    goal: tuple[float, float] | None = None


@dataclass(frozen=True)
class DemonstrationSpec:
    """A demonstration: the steps in an order, or a recording file."""

    order: tuple[str, ...] | None
    recording: Path | None
    seed: int | None = None


@dataclass(frozen=True)
class ExperimentConfig:
    """A validated experiment config (see the module docstring for the file format)."""

    name: str
    description: str
    seed: int
    demo_objects: tuple[ObjectSpec, ...]
    steps: tuple[StepSpec, ...]
    demonstrations: tuple[DemonstrationSpec, ...]
    robot_objects: tuple[ObjectSpec, ...]
    obstacles: tuple[ObstacleSpec, ...]
    robot_goals: Mapping[str, tuple[float, float]]
    grasps_per_part: int
    baseline_sizes: tuple[int, ...]
    time_limit: float
    segmentation: Mapping[str, Any]
    source: str

    def step(self, label: str) -> StepSpec:
        for s in self.steps:
            if s.label == label:
                return s
        raise KeyError(label)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (for the report)."""
        def obj(o: ObjectSpec) -> dict[str, Any]:
            return {"name": o.name, "source": o.source, "scale": o.scale, "params": dict(o.params),
                    "position": list(o.position), "yaw": o.yaw, "up": o.up, "height": o.height,
                    "class": o.object_class, "on": list(o.on)}

        return {
            "name": self.name, "description": self.description, "seed": self.seed,
            "demonstration_objects": [obj(o) for o in self.demo_objects],
            "steps": [s.__dict__ | {"goal": None if s.goal is None else list(s.goal)}
                      for s in self.steps],
            "demonstrations": [{"order": None if d.order is None else list(d.order),
                                "recording": None if d.recording is None else str(d.recording),
                                "seed": d.seed}
                               for d in self.demonstrations],
            "robot_objects": [obj(o) for o in self.robot_objects],
            "obstacles": [{"name": b.name, "size": list(b.size), "position": list(b.position),
                           "yaw": b.yaw} for b in self.obstacles],
            "robot_goals": {k: list(v) for k, v in self.robot_goals.items()},
            "grasps_per_part": self.grasps_per_part, "baseline_sizes": list(self.baseline_sizes),
            "time_limit": self.time_limit, "segmentation": dict(self.segmentation),
            "source": self.source,
        }


# -- parsing helpers ---------------------------------------------------------------------------
class _Where:
    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, key: str, message: str) -> ConfigError:
        return ConfigError(f"{self.file}: {key}: {message}" if key else f"{self.file}: {message}")


def _table(v: Any, key: str, w: _Where) -> Mapping[str, Any]:
    if not isinstance(v, Mapping):
        raise w.fail(key, f"must be a table, got {type(v).__name__}")
    return v


def _only(d: Mapping[str, Any], allowed: set[str], key: str, w: _Where) -> None:
    bad = sorted(set(d) - allowed)
    if bad:
        raise w.fail(key, f"unknown key{'s' if len(bad) > 1 else ''} "
                          f"{', '.join(repr(b) for b in bad)} (allowed: {', '.join(sorted(allowed))})")


def _num(v: Any, key: str, w: _Where, *, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise w.fail(key, f"must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise w.fail(key, f"must be positive, got {v!r}")
    return float(v)


def _int(v: Any, key: str, w: _Where, *, minimum: int = 0) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise w.fail(key, f"must be an integer >= {minimum}, got {v!r}")
    return int(v)


def _str(v: Any, key: str, w: _Where) -> str:
    if not isinstance(v, str) or not v:
        raise w.fail(key, f"must be a non-empty string, got {v!r}")
    return v


def _vec(v: Any, n: int, key: str, w: _Where) -> tuple[float, ...]:
    if not isinstance(v, Sequence) or isinstance(v, str) or len(v) != n:
        raise w.fail(key, f"must be a list of {n} numbers, got {v!r}")
    return tuple(_num(x, f"{key}[{i}]", w) for i, x in enumerate(v))


_UP_AXES = ("+x", "-x", "+y", "-y", "+z", "-z")


def _objects(items: Any, key: str, w: _Where, base: Path | None,
             data: Path | None = None) -> tuple[ObjectSpec, ...]:
    from partgrasp.objects import available_objects

    if not isinstance(items, list) or not items:
        raise w.fail(key, "must be a non-empty list of [[...]] tables")
    out: list[ObjectSpec] = []
    for i, d in enumerate(items):
        k = f"{key}[{i}]"
        d = _table(d, k, w)
        name = _str(d.get("name"), f"{k}.name", w)
        k = f"{k} ({name})"
        _only(d, {"name", "kind", "mesh", "seed", "scale", "params", "position", "yaw", "up",
                  "height", "class", "on"}, k, w)
        if ("kind" in d) == ("mesh" in d):
            raise w.fail(k, "give exactly one of 'kind' (a built-in object) or 'mesh' (a file)")
        kind = mesh = None
        if "kind" in d:
            kind = _str(d["kind"], f"{k}.kind", w)
            if kind not in available_objects():
                raise w.fail(f"{k}.kind", f"unknown object {kind!r}; available: "
                                          f"{', '.join(available_objects())}")
        else:
            text = _str(d["mesh"], f"{k}.mesh", w)
            if "{data}" in text:
                if data is None:
                    raise w.fail(f"{k}.mesh", "names the data folder ({data}); give it with "
                                              "--data DIR (a folder laid out like SHREC'07's: "
                                              "off/<id>.off)")
                text = text.replace("{data}", str(data))
            mesh = Path(text)
            if not mesh.is_absolute() and base is not None:
                mesh = base / mesh
            if not mesh.is_file():
                raise w.fail(f"{k}.mesh", f"no such file {str(mesh)!r}")
        params = dict(_table(d.get("params", {}), f"{k}.params", w))
        for p, v in params.items():
            params[p] = _num(v, f"{k}.params.{p}", w, positive=True)
        if params and kind is None:
            raise w.fail(f"{k}.params", "only built-in objects take size parameters")
        up = _str(d.get("up", "+z"), f"{k}.up", w)
        if up not in _UP_AXES:
            raise w.fail(f"{k}.up", f"must be one of {', '.join(_UP_AXES)} (the mesh axis that "
                                    f"points up), got {up!r}")
        height = None
        if "height" in d:
            height = _num(d["height"], f"{k}.height", w, positive=True)
            if "scale" in d:
                raise w.fail(k, "give at most one of 'scale' and 'height'")
        forced = None
        if "class" in d:
            forced = _str(d["class"], f"{k}.class", w)
        on: tuple[str, ...] = ()
        if "on" in d:
            raw_on = d["on"]
            if isinstance(raw_on, str):
                raw_on = [raw_on]
            if not isinstance(raw_on, list) or not raw_on:
                raise w.fail(f"{k}.on", "must be an obstacle name or a non-empty list of them, "
                                        f"got {d['on']!r}")
            on = tuple(_str(x, f"{k}.on[{j}]", w) for j, x in enumerate(raw_on))
        out.append(ObjectSpec(
            name, kind, mesh, _int(d.get("seed", 0), f"{k}.seed", w),
            _num(d.get("scale", 1.0), f"{k}.scale", w, positive=True), params,
            _vec(d.get("position", [0.0, 0.0]), 2, f"{k}.position", w),  # type: ignore[arg-type]
            _num(d.get("yaw", 0.0), f"{k}.yaw", w), up, height, forced, on))
    names = [o.name for o in out]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise w.fail(key, f"duplicate object name(s) {', '.join(dup)}")
    return tuple(out)


def _parse(data: Mapping[str, Any], w: _Where, base: Path | None,
           data_dir: Path | None = None) -> ExperimentConfig:
    _only(data, {"format", "version", "name", "description", "seed", "demonstration", "steps",
                 "demonstrations", "robot", "grasps", "planning", "segmentation"}, "", w)
    if data.get("format") != FORMAT:
        raise w.fail("format", f"must be {FORMAT!r}, got {data.get('format')!r}")
    if data.get("version") != 1:
        raise w.fail("version", f"{data.get('version')!r} is not supported (expected 1)")
    name = _str(data.get("name"), "name", w)
    demo = _table(data.get("demonstration", {}), "demonstration", w)
    _only(demo, {"objects"}, "demonstration", w)
    demo_objects = _objects(demo.get("objects"), "demonstration.objects", w, base, data_dir)
    demo_names = {o.name for o in demo_objects}

    steps: list[StepSpec] = []
    raw_steps = data.get("steps")
    if not isinstance(raw_steps, list) or not raw_steps:
        raise w.fail("steps", "must be a non-empty list of [[steps]] tables")
    for i, d in enumerate(raw_steps):
        k = f"steps[{i}]"
        d = _table(d, k, w)
        label = _str(d.get("label"), f"{k}.label", w)
        k = f"{k} ({label})"
        _only(d, {"label", "object", "part", "relation", "target", "turned", "goal"}, k, w)
        obj = _str(d.get("object"), f"{k}.object", w)
        if obj not in demo_names:
            raise w.fail(f"{k}.object", f"unknown object {obj!r} (scene: {', '.join(sorted(demo_names))})")
        relation = _str(d.get("relation"), f"{k}.relation", w)
        if relation not in RELATIONS:
            raise w.fail(f"{k}.relation", f"{relation!r} is not one of {', '.join(RELATIONS)}")
        target = d.get("target")
        if (relation == "on_ground") != (target is None):
            raise w.fail(f"{k}.target", "must be absent for 'on_ground'" if target is not None
                         else f"is needed for {relation!r}")
        if target is not None:
            target = _str(target, f"{k}.target", w)
            if target not in demo_names or target == obj:
                raise w.fail(f"{k}.target", f"must be another object of the scene, got {target!r}")
        turned = d.get("turned", False)
        if not isinstance(turned, bool):
            raise w.fail(f"{k}.turned", f"must be true or false, got {turned!r}")
        goal = d.get("goal")
        steps.append(StepSpec(label, obj, _str(d.get("part"), f"{k}.part", w), relation, target,
                              turned, None if goal is None else _vec(goal, 2, f"{k}.goal", w)))  # type: ignore[arg-type]
    labels = [s.label for s in steps]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise w.fail("steps", f"duplicate label(s) {', '.join(dup)}")

    demos: list[DemonstrationSpec] = []
    raw_demos = data.get("demonstrations")
    if not isinstance(raw_demos, list) or not raw_demos:
        raise w.fail("demonstrations", "must be a non-empty list of [[demonstrations]] tables")
    for i, d in enumerate(raw_demos):
        k = f"demonstrations[{i}]"
        d = _table(d, k, w)
        _only(d, {"order", "recording", "seed"}, k, w)
        demo_seed = None if "seed" not in d else _int(d["seed"], f"{k}.seed", w)
        if ("order" in d) == ("recording" in d):
            raise w.fail(k, "give exactly one of 'order' (step labels) or 'recording' (a file)")
        if "order" in d:
            order = d["order"]
            if not isinstance(order, list) or not all(isinstance(x, str) for x in order):
                raise w.fail(f"{k}.order", "must be a list of step labels")
            unknown = [x for x in order if x not in labels]
            if unknown:
                raise w.fail(f"{k}.order", f"unknown step label(s) {', '.join(unknown)}")
            demos.append(DemonstrationSpec(tuple(order), None, demo_seed))
        else:
            rec = Path(_str(d["recording"], f"{k}.recording", w))
            if not rec.is_absolute() and base is not None:
                rec = base / rec
            if not rec.is_file():
                raise w.fail(f"{k}.recording", f"no such file {str(rec)!r}")
            demos.append(DemonstrationSpec(None, rec, demo_seed))

    robot = _table(data.get("robot", {}), "robot", w)
    _only(robot, {"objects", "obstacles", "goals"}, "robot", w)
    robot_objects = _objects(robot.get("objects"), "robot.objects", w, base, data_dir)
    missing = sorted(demo_names - {o.name for o in robot_objects})
    if missing:
        raise w.fail("robot.objects", f"the robot scene lacks the demonstrated object(s) "
                                      f"{', '.join(missing)}")
    obstacles: list[ObstacleSpec] = []
    raw_obstacles = robot.get("obstacles", [])
    if not isinstance(raw_obstacles, list):
        raise w.fail("robot.obstacles", "must be a list of [[robot.obstacles]] tables")
    for i, d in enumerate(raw_obstacles):
        k = f"robot.obstacles[{i}]"
        d = _table(d, k, w)
        _only(d, {"name", "size", "position", "yaw"}, k, w)
        oname = _str(d.get("name", f"obstacle{i}"), f"{k}.name", w)
        if oname in {o.name for o in robot_objects} | {"floor"} | {b.name for b in obstacles}:
            raise w.fail(f"{k}.name", f"{oname!r} is already the name of an object, an "
                                      "obstacle or the floor")
        size = _vec(d.get("size"), 3, f"{k}.size", w)
        if min(size) <= 0:
            raise w.fail(f"{k}.size", f"must be positive, got {list(size)}")
        obstacles.append(ObstacleSpec(size, _vec(d.get("position"), 3, f"{k}.position", w),  # type: ignore[arg-type]
                                      _num(d.get("yaw", 0.0), f"{k}.yaw", w), oname))
    by_name = {b.name: b for b in obstacles}
    for i, o in enumerate(robot_objects):
        k = f"robot.objects[{i}] ({o.name}).on"
        for support in o.on:
            if support not in by_name:
                raise w.fail(k, f"no obstacle named {support!r} (obstacles: "
                                f"{', '.join(by_name) or 'none'})")
        tops = {s: by_name[s].top for s in o.on}
        if o.on and max(tops.values()) - min(tops.values()) > 1e-9:
            raise w.fail(k, "the obstacles an object rests on must have their tops at one "
                            "height, got " + ", ".join(f"{s} {t:.4g} m" for s, t in tops.items()))
    for i, o in enumerate(demo_objects):
        if o.on:
            # The demonstration scene (ODE) has a floor and the objects only.
            raise w.fail(f"demonstration.objects[{i}] ({o.name}).on", "the demonstration scene "
                         "has no obstacles: its objects stand on the floor")
    goals = {}
    for label, d in _table(robot.get("goals", {}), "robot.goals", w).items():
        k = f"robot.goals.{label}"
        if label not in labels:
            raise w.fail(k, f"no step labelled {label!r}")
        d = _table(d, k, w)
        _only(d, {"position"}, k, w)
        goals[label] = _vec(d.get("position"), 2, f"{k}.position", w)

    grasps = _table(data.get("grasps", {}), "grasps", w)
    _only(grasps, {"per_part", "baseline"}, "grasps", w)
    baseline = grasps.get("baseline", [90, 270])
    if not isinstance(baseline, list):
        raise w.fail("grasps.baseline", "must be a list of grasp counts per object")
    planning = _table(data.get("planning", {}), "planning", w)
    _only(planning, {"time_limit"}, "planning", w)
    seg = dict(_table(data.get("segmentation", {}), "segmentation", w))
    _only(seg, {"levels", "n_bases", "analysis_vertices", "geodesic", "min_part_area",
                "concavity_threshold", "seed"}, "segmentation", w)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise w.fail("description", "must be a string")
    return ExperimentConfig(
        name=name, description=description, seed=_int(data.get("seed", 0), "seed", w),
        demo_objects=demo_objects, steps=tuple(steps), demonstrations=tuple(demos),
        robot_objects=robot_objects, obstacles=tuple(obstacles), robot_goals=goals,
        grasps_per_part=_int(grasps.get("per_part", 20), "grasps.per_part", w, minimum=1),
        baseline_sizes=tuple(_int(b, f"grasps.baseline[{i}]", w) for i, b in enumerate(baseline)),
        time_limit=_num(planning.get("time_limit", 10.0), "planning.time_limit", w, positive=True),
        segmentation=seg, source=w.file)


def load_config(path: str | Path, data: str | Path | None = None) -> ExperimentConfig:
    """Read and validate an experiment config file (TOML).

    ``data`` is the folder a mesh path's ``{data}`` stands for (the SHREC'07 variants:
    ``mesh = "{data}/off/143.off"``); a config that names it needs it.

    Raises
    ------
    ConfigError
        For an unreadable file, bad TOML or any bad key; the message names the file and key.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config: {exc.strerror}") from None
    try:
        parsed = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return _parse(parsed, _Where(str(path)), path.parent,
                  None if data is None else Path(data).resolve())


def builtin_config(name: str, data: str | Path | None = None) -> ExperimentConfig:
    """One of :data:`BUILTIN_CONFIGS`: on the project's procedural objects, or (``*_shrec``)
    with robot objects from a folder laid out like SHREC'07's, given as ``data``."""
    if name not in BUILTIN_CONFIGS:
        raise ConfigError(f"no built-in config {name!r}; available: {', '.join(BUILTIN_CONFIGS)}")
    res = resources.files("partgrasp.experiments") / "configs" / f"{name}.toml"
    return load_config(Path(str(res)), data)
