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

import dataclasses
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
        Keep only grasps whose closed hand stays above the floor
        with the object where it stands, and, for an object an action turns over, also where it
        rests upside down: the maps are made in the robot's environment, as OpenRAVE's grasp
        generator works with the floor present. ``oversample`` times the nominal number is
        generated (for both approaches alike) and the first that pass are kept.
    oversample : int
        Candidates generated per kept grasp when ``support_aware``.
    """

    kind: str = "part_based"
    per_part: int = 20
    cap: int = 90
    max_trials_per_part: int | None = None
    seed: int = 0
    support_aware: bool = True
    oversample: int = 3

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidInputError(
                f"GraspMapSource.kind must be one of {', '.join(KINDS)}, got {self.kind!r}"
            )
        for name in ("per_part", "cap", "oversample"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                raise InvalidInputError(f"GraspMapSource.{name} must be a positive integer")

    def describe(self) -> str:
        if self.kind == "part_based":
            return f"part-based, {self.per_part} grasps per part"
        return f"baseline, {self.cap} grasps per object"

    def _key(self) -> str:
        sa = f"-f{self.oversample}" if self.support_aware else ""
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


# A hand box corner this close to the floor counts as touching it (the planner's collision
# checks reject touching; 1 mm keeps the filter from passing grazing grasps).
_FLOOR_MARGIN = 0.001


def _turned_pose(obj: SceneObject) -> np.ndarray:
    """The object's pose upside down (180 degrees about its x axis) resting on the floor."""
    X = obj.X_WO.copy()
    X[:3, :3] = X[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    V = obj.vertices @ X[:3, :3].T
    X[2, 3] = -float(V[:, 2].min())
    return X


def _above_floor(block: Any, poses: list[np.ndarray]) -> np.ndarray:
    """(n,) bool: the closed hand at the grasp clears the floor in every pose.

    The open hand at the pregrasp is not tested: the planner backs a colliding pregrasp off
    along the approach line with shorter standoffs, so only the grasp itself is a hard limit.
    """
    from partgrasp.hand import collision_boxes

    ok = np.ones(len(block), dtype=bool)
    for i in range(len(block)):
        corners_H = np.concatenate(
            [b.corners() for b in collision_boxes(block.joints[i], block.distal[i])])
        for X_WO in poses:
            X_WH = X_WO @ np.asarray(block.X_OH[i])
            if float((corners_H @ X_WH[2, :3] + X_WH[2, 3]).min()) < _FLOOR_MARGIN:
                ok[i] = False
                break
    return ok


def _support_filter(gmap: Any, obj: SceneObject, turned: bool, keep: int,
                    per_block: bool) -> Any:
    """``gmap`` with the grasps the floor allows, the first ``keep`` per block (or in all)."""
    poses = [obj.X_WO] + ([_turned_pose(obj)] if turned else [])
    passing = {pid: np.flatnonzero(_above_floor(blk, poses))
               for pid, blk in sorted(gmap.blocks.items())}
    total = sum(len(i) for i in passing.values())
    quota = {pid: len(idx) for pid, idx in passing.items()}
    if not per_block and total > keep:
        # The baseline's per-object cap: each part keeps its share of the passing grasps
        # (blocks no longer hold the generation order), largest remainders rounding up.
        share = {pid: keep * n / total for pid, n in quota.items()}
        quota = {pid: int(np.floor(v)) for pid, v in share.items()}
        short = keep - sum(quota.values())
        for pid in sorted(share, key=lambda p: quota[p] - share[p])[:short]:
            quota[pid] += 1
    blocks = {pid: gmap.blocks[pid].take(idx[: keep if per_block else quota[pid]])
              for pid, idx in passing.items()}
    stats = dict(gmap.stats, support_filter={"kept": sum(len(b) for b in blocks.values()),
                                             "generated": len(gmap)})
    return dataclasses.replace(gmap, blocks=blocks, stats=stats)


def _parts_of_interest(obj: SceneObject, tags: set[str]) -> list[int]:
    """Part ids carrying any of ``tags`` (an action's part and its equivalence class)."""
    ids = sorted({p for t in tags for p in obj.parts_tagged(t)})
    return [p for p in ids if np.any(obj.face_parts == p)]


def _cache_path(cache_dir: Path, obj: SceneObject, source: GraspMapSource, parts: list[int]) -> Path:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(obj.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(obj.faces, dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(obj.face_parts, dtype=np.int64).tobytes())
    h.update(repr((obj.part_tags, parts)).encode())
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
    turned: set[str] = set()
    for a in tpg.actions:
        interest.setdefault(a.object, set()).update({str(a.part), str(a.part_class)})
        if a.turned:
            turned.add(a.object)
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
        path = None if cache is None else _cache_path(cache, obj, source, parts)
        cached = path is not None and path.exists()
        if cached:
            gmap = GraspMap.load(path, mesh)
        elif source.kind == "part_based":
            if not parts:
                raise InvalidInputError(
                    f"{name}: no part tagged {', '.join(sorted(tags))} (tags: {obj.part_tags})"
                )
            n = source.per_part * (source.oversample if source.support_aware else 1)
            opts = PartBasedOptions(per_part=n)
            if source.max_trials_per_part is not None:
                opts = PartBasedOptions(
                    per_part=n, max_trials_per_part=source.max_trials_per_part
                )
            gmap = compute_grasp_map(
                mesh, obj.face_parts, parts, part_tags=obj.part_tags, options=opts,
                seed=source.seed,
            )
        else:
            n = source.cap * (source.oversample if source.support_aware else 1)
            gmap = compute_baseline_grasp_map(
                mesh, obj.face_parts, part_tags=obj.part_tags,
                options=BaselineOptions(max_grasps=n), seed=source.seed,
            )
        if source.support_aware and not cached:
            gmap = _support_filter(
                gmap, obj, name in turned,
                source.per_part if source.kind == "part_based" else source.cap,
                per_block=source.kind == "part_based")
        if path is not None and not cached:
            gmap.save(path)
        dt = time.perf_counter() - t
        maps[name] = gmap
        info[name] = {
            "grasps": {str(k): len(b) for k, b in sorted(gmap.blocks.items())},
            "grasps_on_parts_of_interest": int(sum(len(gmap.block(p)) for p in parts)),
            "seconds": dt,
            "cached": cached,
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
