"""Grasp maps for a scene's task and one call that plans an experiment (the paper's Tables I-II).

:func:`scene_grasp_maps` computes, for every object a TPG's actions grasp, either the
part-based map of Algorithm 1 (§IV-B: the parts of interest, each action's part with its
equivalent parts, ``per_part`` force-closure grasps each) or the OpenRAVE-style baseline
(bounding-box rays, ``cap`` grasps per object, grouped by the part each grasp touches). Maps can
be cached as ``.npz`` files keyed by the mesh, its part labels, the method and its parameters.

:func:`plan_experiment` runs both stages and the manipulation planner (§IV-C) and returns an
:class:`ExperimentPlan` whose ``to_dict()`` is one row of Table I: status, the failing action and
why, seconds per phase.

>>> from partgrasp.planner import experiment1, plan_experiment, GraspMapSource
>>> scene, tpg = experiment1()
>>> row = plan_experiment(scene, tpg, GraspMapSource("baseline", cap=90))  # doctest: +SKIP
>>> row.status, row.failed_action, row.reason                              # doctest: +SKIP
('infeasible', 'A1', 'no grasp on table part 1 (leg) ...')
"""

from __future__ import annotations

import hashlib
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp.errors import InvalidInputError
from partgrasp.planner.manipulation import PlanRequest, PlanResult, plan_task
from partgrasp.planner.scene import Scene, SceneObject
from partgrasp.planner.tpg import as_task_graph

__all__ = ["ExperimentPlan", "GraspMapSource", "plan_experiment", "scene_grasp_maps"]

KINDS = ("part_based", "baseline")


@dataclass(frozen=True)
class GraspMapSource:
    """Which grasp maps the planner gets.

    Attributes
    ----------
    kind : str
        ``"part_based"`` (Algorithm 1 on the parts of interest) or ``"baseline"`` (OpenRAVE's
        bounding-box generator on the whole object).
    per_part : int
        Force-closure grasps per part of interest (part-based; the paper: 20).
    cap : int
        Grasps per object (baseline; the paper's Table I: 90 and 270).
    max_trials_per_part : int or None
        Algorithm 1's trial budget per part (None: the grasp-map module's default).
    seed : int
        Seed of the grasp sampling.
    support_aware : bool
        Make the maps in the robot's environment, as OpenRAVE's grasp generator works with the
        floor present: the hand must clear the floor where the object stands (open at the
        pregrasp and on the approach, and closed) and, for the parts an action turns the object
        over by, also the floor where it rests upside down (closed). Both generators get the
        supports (:class:`partgrasp.graspmap.Support`) and keep sampling until they have their
        number of grasps that clear them.
    """

    kind: str = "part_based"
    per_part: int = 20
    cap: int = 90
    max_trials_per_part: int | None = None
    seed: int = 0
    support_aware: bool = True

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidInputError(
                f"GraspMapSource.kind must be one of {', '.join(KINDS)}, got {self.kind!r}"
            )
        for name in ("per_part", "cap"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                raise InvalidInputError(f"GraspMapSource.{name} must be a positive integer")

    def describe(self) -> str:
        if self.kind == "part_based":
            return f"part-based, {self.per_part} grasps per part"
        return f"baseline, {self.cap} grasps per object"

    def _key(self) -> str:
        # The supports themselves (planes from the object's pose) are hashed with the mesh.
        sa = "-sup" if self.support_aware else ""
        if self.kind == "part_based":
            return f"pb{self.per_part}-t{self.max_trials_per_part}-s{self.seed}{sa}"
        return f"bl{self.cap}-s{self.seed}{sa}"


@dataclass(eq=False)
class ExperimentPlan:
    """Grasp maps and the plan of one task with one grasp-map source.

    Attributes
    ----------
    source : GraspMapSource
    result : PlanResult
    maps : dict
        Per object: grasps per part id, seconds, whether the map came from the cache.
    timings : dict
        ``grasp_maps`` (seconds computing or loading them), ``planning`` (the planner's total)
        and the planner's phases prefixed ``planning.``.
    failed_action, reason : str or None
        On failure, the action that failed in the last sequence tried and the reason of its last
        attempt (e.g. "no grasp on table part 1 (leg)").
    """

    source: GraspMapSource
    result: PlanResult
    maps: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    failed_action: str | None = None
    reason: str | None = None

    @property
    def status(self) -> str:
        return self.result.status

    def to_dict(self) -> dict[str, Any]:
        r = self.result
        return {
            "grasp_maps": self.source.describe(),
            "source": {
                "kind": self.source.kind,
                "per_part": self.source.per_part,
                "cap": self.source.cap,
                "seed": self.source.seed,
            },
            "status": r.status,
            "message": r.message,
            "failed_action": self.failed_action,
            "reason": self.reason,
            "sequence": list(r.sequence),
            "sequences_tried": r.sequences_tried,
            "dense_check_ok": r.dense_check_ok,
            "steps": {s.label: {"part": s.part, "part_tag": s.part_tag, "grasp": s.grasp_index,
                                "attempts": s.attempts, "seconds": s.seconds} for s in r.steps},
            "failed_attempts": len(r.failures),
            "failures_by_sequence": _failures_by_sequence(r),
            "maps": self.maps,
            "timings": dict(self.timings),
        }


# The hand keeps this far above the floor (the planner's collision checks reject touching; 1 mm
# keeps the maps from holding grazing grasps).
_FLOOR_MARGIN = 0.001


def _turned_pose(obj: SceneObject) -> np.ndarray:
    """The object's pose upside down (180 degrees about its x axis) resting on the floor, as the
    planner's goal poses turn it (partgrasp.planner.manipulation.goal_poses)."""
    X = obj.X_WO.copy()
    X[:3, :3] = X[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    V = obj.vertices @ X[:3, :3].T
    X[2, 3] = -float(V[:, 2].min())
    return X


def _above_floor(block: Any, poses: list[np.ndarray], open_poses: tuple[int, ...] = ()) -> np.ndarray:
    """(n,) bool: the closed hand at the grasp clears the floor in every pose of ``poses``, and
    the open hand at the pregrasp and at the grasp pose in the poses indexed by ``open_poses``.

    An independent check of the support-aware maps (hand box corners in numpy; the wrist is not
    included): every grasp they return passes it.
    """
    from partgrasp.hand import collision_boxes

    ok = np.ones(len(block), dtype=bool)
    for i in range(len(block)):
        closed_H = np.concatenate(
            [b.corners() for b in collision_boxes(block.joints[i], block.distal[i])])
        open_H = np.concatenate([b.corners() for b in collision_boxes(block.joints_pre[i])])
        X_OH = np.asarray(block.X_OH[i])
        X_OP = X_OH.copy()
        X_OP[:3, 3] -= float(block.standoff[i]) * X_OH[:3, 2]
        for k, X_WO in enumerate(poses):
            tests = [(closed_H, X_OH)] + ([(open_H, X_OH), (open_H, X_OP)] if k in open_poses
                                          else [])
            for corners_H, X in tests:
                X_WH = X_WO @ X
                if float((corners_H @ X_WH[2, :3] + X_WH[2, 3]).min()) < _FLOOR_MARGIN - 1e-9:
                    ok[i] = False
    return ok


def _supports(obj: SceneObject, turned_parts: set[int]) -> tuple[tuple[Any, ...],
                                                                 dict[int, tuple[Any, ...]]]:
    """The floor where ``obj`` stands (pick pose: open and closed hand) for every part, and the
    floor it rests on upside down (closed hand) for the parts an action turns it by."""
    from partgrasp.graspmap import Support

    floor = (Support.floor(obj.X_WO, _FLOOR_MARGIN),)
    turned = (Support.floor(_turned_pose(obj), _FLOOR_MARGIN, approach=False),)
    return floor, {p: turned for p in sorted(turned_parts)}


def _parts_of_interest(obj: SceneObject, tags: set[str]) -> list[int]:
    """Part ids carrying any of ``tags`` (an action's part and its equivalence class)."""
    ids = sorted({p for t in tags for p in obj.parts_tagged(t)})
    return [p for p in ids if np.any(obj.face_parts == p)]


def _cache_path(cache_dir: Path, obj: SceneObject, source: GraspMapSource, parts: list[int],
                supports: Any = None) -> Path:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(obj.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(obj.faces, dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(obj.face_parts, dtype=np.int64).tobytes())
    h.update(repr((obj.part_tags, parts)).encode())
    if supports is not None:
        # The supports come from the object's pose: a map made where the object stood
        # elsewhere (or for other turned parts) is another map.
        floor, extra = supports
        h.update(repr(([s.to_dict() for s in floor],
                       {k: [s.to_dict() for s in v] for k, v in sorted(extra.items())})).encode())
    return cache_dir / f"{obj.name}-{source._key()}-{h.hexdigest()[:16]}.npz"


def scene_grasp_maps(
    scene: Scene,
    tpg: Any,
    source: GraspMapSource = GraspMapSource(),
    cache_dir: str | os.PathLike[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Grasp maps of every object the TPG's actions grasp, and what they cost.

    Parameters
    ----------
    scene : Scene
        Objects with their part labels (``face_parts``) and tags (recognised or ground truth).
    tpg : TaskGraph or partgrasp.task.TaskPrecedenceGraph
    source : GraspMapSource
    cache_dir : path, optional
        Folder of cached maps (written atomically, refused when computed for another mesh).
    progress : callable, optional

    Returns
    -------
    maps : dict of str to partgrasp.graspmap.GraspMap
    info : dict
        Per object: ``grasps`` per part id, ``seconds``, ``cached``.
    """
    from partgrasp.graspmap import (
        BaselineOptions,
        GraspMap,
        PartBasedOptions,
        compute_baseline_grasp_map,
        compute_grasp_map,
    )
    from partgrasp.mesh import Mesh

    say = progress or (lambda msg: None)
    tpg = as_task_graph(tpg)
    interest: dict[str, set[str]] = {}
    turned: dict[str, set[str]] = {}
    for a in tpg.actions:
        interest.setdefault(a.object, set()).update({str(a.part), str(a.part_class)})
        if a.turned:
            turned.setdefault(a.object, set()).update({str(a.part), str(a.part_class)})
    cache = None if cache_dir is None else Path(cache_dir)
    if cache is not None:
        cache.mkdir(parents=True, exist_ok=True)
    maps: dict[str, Any] = {}
    info: dict[str, Any] = {}
    for name, tags in interest.items():
        obj = scene.object(name)
        parts = _parts_of_interest(obj, tags)
        mesh = Mesh(obj.vertices, obj.faces, source=obj.source or name)
        t = time.perf_counter()
        sup = (_supports(obj, set(_parts_of_interest(obj, turned.get(name, set()))))
               if source.support_aware else None)
        floor, extra = sup if sup is not None else ((), {})
        path = None if cache is None else _cache_path(cache, obj, source, parts, sup)
        cached = path is not None and path.exists()
        if cached:
            gmap = GraspMap.load(path, mesh)
        elif source.kind == "part_based":
            if not parts:
                raise InvalidInputError(
                    f"{name}: no part tagged {', '.join(sorted(tags))} (tags: {obj.part_tags})"
                )
            opts = PartBasedOptions(per_part=source.per_part)
            if source.max_trials_per_part is not None:
                opts = PartBasedOptions(
                    per_part=source.per_part, max_trials_per_part=source.max_trials_per_part
                )
            gmap = compute_grasp_map(
                mesh, obj.face_parts, parts, part_tags=obj.part_tags, options=opts,
                seed=source.seed, supports=floor, part_supports=extra,
            )
        else:
            gmap = compute_baseline_grasp_map(
                mesh, obj.face_parts, part_tags=obj.part_tags,
                options=BaselineOptions(max_grasps=source.cap), seed=source.seed,
                supports=floor, part_supports=extra,
            )
        if path is not None and not cached:
            gmap.save(path)
        dt = time.perf_counter() - t
        maps[name] = gmap
        info[name] = {
            "grasps": {str(k): len(b) for k, b in sorted(gmap.blocks.items())},
            "grasps_on_parts_of_interest": int(sum(len(gmap.block(p)) for p in parts)),
            "seconds": dt,
            "cpu_seconds": float(gmap.stats.get("cpu_seconds", 0.0)) if not cached else 0.0,
            "cached": cached,
            "support_aware": source.support_aware,
            "turned_parts": sorted(extra),
        }
        say(f"grasp map ({source.describe()}): {name}: {len(gmap)} grasps, {dt:.1f} s")
    return maps, info


def _reason(fails: list[dict[str, Any]]) -> str:
    """The reasons of an action's failed attempts, the commonest first, with their counts."""
    counts: dict[str, int] = {}
    for f in fails:
        key = f"{f['status']} at {f['primitive']}: {f['message']}"
        counts[key] = counts.get(key, 0) + 1
    ranked = sorted(counts.items(), key=lambda kv: -kv[1])
    return "; ".join(f"{msg} ({n}x)" for msg, n in ranked[:3])


def _failures_by_sequence(result: PlanResult) -> list[dict[str, Any]]:
    """Per sequence tried without success: the action that failed there and why."""
    out = []
    for k in sorted({f.get("sequence", 0) for f in result.failures}):
        fails = [f for f in result.failures if f.get("sequence", 0) == k]
        label = fails[-1]["label"]
        out.append(
            {
                "sequence": k,
                "action": str(label),
                "reason": _reason([f for f in fails if f["label"] == label]),
            }
        )
    if result.success:
        out = [o for o in out if o["sequence"] != result.sequences_tried]
    return out


def _failure(result: PlanResult) -> tuple[str | None, str | None]:
    """The action that failed in most sequences (the first such on ties), and its reason."""
    if result.success or not result.failures:
        return None, None
    per = _failures_by_sequence(result)
    labels = [p["action"] for p in per]
    label = max(labels, key=lambda x: (labels.count(x), -labels.index(x)))
    return label, next(p["reason"] for p in per if p["action"] == label)


def plan_experiment(
    scene: Scene,
    tpg: Any,
    source: GraspMapSource = GraspMapSource(),
    request: PlanRequest | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
    maps: Mapping[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
) -> ExperimentPlan:
    """Grasp maps from ``source`` (or ``maps`` as given), then the manipulation planner.

    Parameters
    ----------
    scene : Scene
    tpg : TaskGraph or partgrasp.task.TaskPrecedenceGraph
    source : GraspMapSource
    request : PlanRequest, optional
        Default: the scene's ``[planner]`` options.
    cache_dir : path, optional
        Cache of grasp maps (see :func:`scene_grasp_maps`).
    maps : mapping, optional
        Grasp maps computed elsewhere (then ``source`` only labels the result).
    progress : callable, optional

    Returns
    -------
    ExperimentPlan
        The plan result, the failing action and reason, per-phase seconds.
    """
    t0 = time.perf_counter()
    info: dict[str, Any] = {}
    if maps is None:
        maps, info = scene_grasp_maps(scene, tpg, source, cache_dir, progress)
    t_maps = time.perf_counter() - t0
    req = request or PlanRequest.from_dict(scene.planner, where=f"{scene.source}: [planner]")
    result = plan_task(scene, tpg, maps, req, progress=progress)
    timings = {"grasp_maps": t_maps, "planning": result.timings.get("total", 0.0)}
    timings.update({f"planning.{k}": v for k, v in result.timings.items() if k != "total"})
    failed, reason = _failure(result)
    return ExperimentPlan(source, result, dict(info), timings, failed, reason)
