"""The part-based manipulation planner (paper §IV-C) and its pick-and-place primitives.

For each linear extension of the task precedence graph, for each augmented action {t, k}: try the
grasps of block Ω_o^k best first — collision-free IK of the pregrasp, an RRTConnect path to it,
the approach along the palm normal, closing, attaching, lifting, the transfer to the goal pose the
action implies (on the ground, on top of another object, inside it, turned), placing, opening,
detaching and retreating. When every grasp of k fails, the parts equivalent to k are tried; when
those fail too, the next sequence. Outcomes are statuses in a :class:`PlanResult`.

Cheap tests run before expensive ones: IK at the pregrasp and at the place poses (no collision
needed for the latter) before any RRT query, so a grasp whose place pose is out of reach costs
microseconds, not a failed search.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from partgrasp import _core
from partgrasp.demo.actions import AugmentedAction
from partgrasp.errors import InvalidInputError
from partgrasp.planner.grasps import GraspBlockArrays, as_block
from partgrasp.planner.scene import Scene, SceneObject
from partgrasp.planner.tpg import TaskGraph, as_task_graph

__all__ = [
    "STATUSES",
    "PlanRequest",
    "PlanResult",
    "Segment",
    "Step",
    "goal_poses",
    "plan_task",
    "recheck",
]

_pl = _core.planning

STATUSES = ("success", "no_ik", "no_path", "timeout", "infeasible")
"""Statuses of :class:`PlanResult`; a failure's status is that of the action that failed."""


@dataclass(frozen=True)
class PlanRequest:
    """Options of :func:`plan_task` (every random choice follows ``seed``).

    Attributes
    ----------
    time_limit : float
        Seconds for the whole search; when spent the result is ``timeout``.
    rrt_time : float
        Wall-clock seconds per RRTConnect query: a safety cap; the budgets below govern.
    rrt_checks : int
        Work budget of one RRTConnect query in configuration checks, first pass over a part's
        grasps (deterministic, unlike a time limit: the same plan on a busy machine).
    rrt_checks_retry : int
        The budget of the second pass, over the grasps whose first query ran out of checks
        (0: no second pass).
    grasps_per_part : int or None
        Try at most this many grasps of each block (None: all).
    lift : float
        Metres the object is lifted before the transfer and lowered onto its goal.
    place_clearance : float
        Metres between the object and its support at the place pose (it is then released).
    yaws : tuple of float
        Yaw offsets (degrees) tried for each goal pose, the goal's own yaw first.
    """

    time_limit: float = 60.0
    # A safety cap only: 40k checks take ~0.3 s on an idle core but several seconds of wall
    # time on a machine running many jobs, where a tighter cap would make plans load-dependent.
    rrt_time: float = 30.0
    # Iterative deepening over grasps: in experiment 1 every RRTConnect query that succeeded
    # needed under ~25k checks, and the ones that failed (a pregrasp posture in a pocket of the
    # free space the start cannot reach: 8 s did not find a path either) burned their whole
    # budget; a cheap first pass over all grasps, then a deeper one over those that ran out.
    rrt_checks: int = 40_000
    rrt_checks_retry: int = 250_000
    # OMPL's simplifier keeps shortcutting until no round helps (at most simplify_rounds rounds):
    # this removes most detours of an RRTConnect path in this 7-D space. simplify_time is a
    # wall-clock safety cap only, like rrt_time: at 0.2 s a loaded machine cut rounds short, and
    # the same seed gave other paths and check counts (test_same_seed_same_plan...).
    simplify_time: float = 10.0
    resolution: float = 0.01
    grasps_per_part: int | None = None
    lift: float = 0.08
    place_clearance: float = 0.003
    # Every 30 degrees: in experiment 1 with the Fig. 6 obstacles the cup's two handle grasps
    # reach its place on the turned table only at some yaws between the right angles (the
    # forearm must pass between the legs); the screens make a goal that no grasp can use cost
    # microseconds, so trying twelve is cheap.
    yaws: tuple[float, ...] = tuple(float(a) for a in range(0, 360, 30))
    ik_restarts: int = 24
    ik_solutions: int = 3
    max_sequences: int | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("time_limit", "rrt_time", "resolution", "lift"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0):
                raise InvalidInputError(f"PlanRequest.{name} must be positive, got {v!r}")
        for name in ("rrt_checks", "rrt_checks_retry"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v < (1 if name == "rrt_checks" else 0):
                raise InvalidInputError(
                    f"PlanRequest.{name} must be an integer >= "
                    f"{1 if name == 'rrt_checks' else 0}, got {v!r}"
                )
        if self.grasps_per_part is not None and self.grasps_per_part < 1:
            raise InvalidInputError("PlanRequest.grasps_per_part must be >= 1 or None")

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "[planner]") -> PlanRequest:
        allowed = set(cls.__dataclass_fields__)
        unknown = sorted(set(d) - allowed)
        if unknown:
            raise InvalidInputError(f"{where}: unknown field(s) {', '.join(unknown)}")
        kw = dict(d)
        if "yaws" in kw:
            kw["yaws"] = tuple(float(y) for y in kw["yaws"])
        return cls(**kw)


@dataclass(frozen=True, eq=False)
class Segment:
    """One primitive's joint path (k, 7), the hand joints it runs with, what the hand holds."""

    primitive: str
    path: np.ndarray
    hand: np.ndarray
    attached: str | None = None
    hand_end: np.ndarray | None = None  # hand joints at the end (close / open change them)


@dataclass(eq=False)
class Step:
    """A planned action: the part and grasp chosen, the segments, the object's final pose."""

    label: str
    action: AugmentedAction
    part: int
    part_tag: str
    grasp_index: int
    equivalent_part: bool
    X_WO_start: np.ndarray
    X_WO_goal: np.ndarray
    segments: list[Segment]
    attempts: int
    seconds: float


@dataclass(eq=False)
class PlanResult:
    status: str
    steps: list[Step] = field(default_factory=list)
    sequence: tuple[str, ...] = ()
    sequences_tried: int = 0
    failures: list[dict[str, Any]] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    message: str = ""
    dense_check_ok: bool = False
    counters: dict[str, int] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status == "success"

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "message": self.message,
            "sequence": list(self.sequence),
            "sequences_tried": self.sequences_tried,
            "timings": dict(self.timings),
            "counters": dict(self.counters),
            "dense_check_ok": self.dense_check_ok,
            "steps": [
                {
                    "label": s.label,
                    "action": s.action.describe(),
                    "object": s.action.object,
                    "part": s.part,
                    "part_tag": s.part_tag,
                    "grasp_index": s.grasp_index,
                    "equivalent_part": s.equivalent_part,
                    "attempts": s.attempts,
                    "seconds": s.seconds,
                    "X_WO_goal": s.X_WO_goal.tolist(),
                    "segments": [
                        {
                            "primitive": g.primitive,
                            "waypoints": len(g.path),
                            "attached": g.attached,
                        }
                        for g in s.segments
                    ],
                }
                for s in self.steps
            ],
            "failures": self.failures,
        }


# Shortest pregrasp standoff (metres): the pregrasp keeps the open hand off the object, and the
# approach from it is a straight line checked densely (1 cm: well above FCL's contact tolerance).
_MIN_STANDOFF = 0.01


# Hand joint step (rad) of a checked hand motion at a fixed arm posture (preshaping before an
# action, opening after a place): 0.05 rad moves a fingertip (~0.12 m from its knuckle) 6 mm,
# well under the thinnest hand link (16 mm), so a finger cannot step through a thin part.
_HAND_STEP = 0.05


def hand_motion_free(
    world: Any, q: np.ndarray, hand_from: np.ndarray, hand_to: np.ndarray, step: float = _HAND_STEP
) -> bool:
    """Whether the hand moving from joints ``hand_from`` to ``hand_to`` (straight in joint space)
    with the arm at ``q`` stays collision-free (the world's allowances as set). The world's hand
    joints are restored."""
    h0 = np.asarray(hand_from, dtype=np.float64)
    h1 = np.asarray(hand_to, dtype=np.float64)
    keep = np.asarray(world.hand_joints, dtype=np.float64).copy()
    n = max(1, int(np.ceil(float(np.max(np.abs(h1 - h0))) / step)))
    try:
        for t in np.linspace(0.0, 1.0, n + 1):
            world.set_hand_joints(h0 + t * (h1 - h0))
            if not world.is_valid(q):
                return False
        return True
    finally:
        world.set_hand_joints(keep)


# Metres the hand rises straight up, as it is, when the next grasp's preshape meets the scene
# where the previous action ended (fingers opened beside the object just placed).
_RESHAPE_RAISE = 0.10


def _tz(d: float) -> np.ndarray:
    X = np.eye(4)
    X[2, 3] = d
    return X


def _rot_z_about(X: np.ndarray, deg: float) -> np.ndarray:
    """Turn pose X about the vertical line through its origin."""
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    R = np.eye(4)
    R[:2, :2] = [[c, -s], [s, c]]
    out = X.copy()
    out[:3, :3] = R[:3, :3] @ X[:3, :3]
    return out


def _footprint_radius(obj: SceneObject, X_WO: np.ndarray) -> float:
    V = obj.world_vertices(X_WO)
    c = 0.5 * (V[:, :2].min(0) + V[:, :2].max(0))
    return float(np.max(np.linalg.norm(V[:, :2] - c, axis=1)))


def goal_poses(
    scene: Scene,
    action: AugmentedAction,
    poses: Mapping[str, np.ndarray],
    yaws: tuple[float, ...] = (0.0,),
    clearance: float = 0.003,
) -> list[np.ndarray]:
    """Candidate final poses X_WO of the action's object, the preferred first.

    ``on_ground``: at the scene goal's (x, y) (else where the object is), resting on the floor.
    ``on_top_of``: centred over the target, on the highest target surface under its footprint.
    ``inside`` (peg in hole): stood up, long axis vertical with the grasped part on top, over the
    target's cavity (the lowest first surface seen from above, from a height map of the target's
    triangles), lowered onto its floor or to where the hole narrows to the object's width.
    ``right_of`` / ``left_of``: beside the target along -y / +y, on the floor. ``turned`` flips
    the object upside down (180° about its x axis) first.
    """
    obj = scene.object(action.object)
    X0 = np.asarray(poses[action.object])
    goal = scene.goals.get(str(action.label))
    R = X0[:3, :3].copy()
    if action.turned:
        R = R @ np.diag([1.0, -1.0, -1.0])
    elif action.relation == "inside":
        R = _peg_rotation(obj, R, str(action.part), str(action.part_class))
    if goal is not None and goal.yaw is not None:
        yaw0 = np.degrees(np.arctan2(R[1, 0], R[0, 0]))
        base = np.eye(4)
        base[:3, :3] = R
        R = _rot_z_about(base, goal.yaw - yaw0)[:3, :3]
    out = []
    cavity = None
    for yaw in yaws:
        X = np.eye(4)
        X[:3, :3] = R
        X = _rot_z_about(X, yaw)
        Vl = obj.vertices @ X[:3, :3].T  # rotated, at the origin
        lo_xy = 0.5 * (Vl[:, :2].min(0) + Vl[:, :2].max(0))
        if action.relation == "on_ground":
            xy = (
                np.asarray(goal.position)
                if goal is not None and goal.position is not None
                else obj.world_vertices(X0)[:, :2].mean(0) * 0
                + 0.5
                * (obj.world_vertices(X0)[:, :2].min(0) + obj.world_vertices(X0)[:, :2].max(0))
            )
            support = 0.0
        else:
            tgt = scene.object(str(action.target))
            Vt = tgt.world_vertices(np.asarray(poses[tgt.name]))
            ct = 0.5 * (Vt[:, :2].min(0) + Vt[:, :2].max(0))
            r_obj = float(np.max(np.linalg.norm(Vl[:, :2] - lo_xy, axis=1)))
            if action.relation in ("right_of", "left_of"):
                side = -1.0 if action.relation == "right_of" else 1.0
                r_t = _footprint_radius(tgt, np.asarray(poses[tgt.name]))
                xy = ct + np.array([0.0, side * (r_t + r_obj + 0.02)])
                support = 0.0
            else:
                d = np.linalg.norm(Vt[:, :2] - ct, axis=1)
                if action.relation == "on_top_of":
                    near = d <= r_obj
                    support = float(Vt[near, 2].max()) if near.any() else float(Vt[:, 2].max())
                else:
                    # inside: the cavity floor is the lowest first surface seen from above
                    # within the target's outline; the object goes over the cells at that height.
                    # The target does not move with the yaw: one height map for all.
                    if cavity is None:
                        cavity = _cavity(Vt, tgt.faces)
                    ct, support = cavity
                    # What goes into the hole is centred on it, not the whole outline: a
                    # plier's spread handles stay above the rim.
                    below = Vl[:, 2] - Vl[:, 2].min() + support < float(Vt[:, 2].max())
                    if below.any():
                        lo_xy = 0.5 * (Vl[below, :2].min(0) + Vl[below, :2].max(0))
                    # Lowered straight down until it meets the target's surface seen from
                    # above: on the cavity's floor when it fits, else wedged where the hole
                    # narrows to its width (a bowl-shaped cup, wide jaws).
                    pts = Vl[:, :2] - lo_xy + ct
                    h = _height_map(Vt, np.asarray(tgt.faces), pts)
                    need = h - (Vl[:, 2] - Vl[:, 2].min())
                    if np.isfinite(need).any():
                        support = max(support, float(np.nanmax(need)))
                xy = ct
        X[:2, 3] = np.asarray(xy) - lo_xy
        X[2, 3] = support + clearance - float(Vl[:, 2].min())
        out.append(X)
    return out


def _peg_rotation(obj: SceneObject, R: np.ndarray, *tags: str) -> np.ndarray:
    """(3, 3) orientation of ``obj`` (now at orientation ``R``) stood up for a peg-in-hole.

    Its long (first principal) axis goes vertical, the end away from the grasped part (the
    parts tagged ``tags``) first, so the held part stays above the hole — as the demonstrator
    inserts it (demo/synth.py) and as a plier goes jaws first into a cup (paper §V, action B2).
    The rotation is the shortest one doing that; the goal yaws turn the result about the
    vertical.
    """
    V = np.asarray(obj.vertices)
    parts = sorted({p for t in tags for p in obj.parts_tagged(t)})
    faces = np.asarray(obj.faces)[np.isin(obj.face_parts, parts)] if parts else None
    c = V.mean(axis=0)
    _, _, axes = np.linalg.svd(V - c, full_matrices=False)
    e1 = axes[0]
    if faces is not None and len(faces):
        d = c - V[np.unique(faces)].mean(axis=0)
        if float(np.dot(e1, d)) < 0:
            e1 = -e1
    return _rotation_taking(R @ e1, np.array([0.0, 0.0, -1.0])) @ R


def _rotation_taking(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The shortest rotation (3, 3) taking unit vector ``a`` to unit vector ``b`` (Rodrigues);
    for opposite vectors a half turn about an axis perpendicular to ``a``."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if c < -1.0 + 1e-12:
        k = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
        k /= np.linalg.norm(k)
        return 2.0 * np.outer(k, k) - np.eye(3)
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def _height_map(V: np.ndarray, F: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Height of the first surface hit by a vertical ray from above at each (x, y) of ``pts``
    (NaN where the ray misses): the largest z over the triangles whose projection holds it."""
    T = V[F]
    a, b, c = T[:, 0], T[:, 1], T[:, 2]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
    ok = np.abs(det) > 1e-14
    a_all, b_all, c_all, det_all = a[ok], b[ok], c[ok], det[ok]
    t_lo, t_hi = T[ok, :, :2].min(axis=1), T[ok, :, :2].max(axis=1)
    # Chunks of points near each other (sorted by x, then y) meet few triangles.
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    sorted_pts = pts[order]
    out_sorted = np.full(len(pts), np.nan)
    for i0 in range(0, len(pts), 64):
        p = sorted_pts[i0 : i0 + 64, None, :]
        # Only the triangles whose (x, y) box meets this chunk's can hold one of its points:
        # a chunk is a strip, so this keeps a small fraction of a fine mesh.
        lo, hi = p[:, 0].min(axis=0), p[:, 0].max(axis=0)
        near = np.all((t_hi >= lo) & (t_lo <= hi), axis=1)
        if not near.any():
            continue
        a, b, c, det = a_all[near], b_all[near], c_all[near], det_all[near]
        u = (
            (b[:, 0] - p[..., 0]) * (c[:, 1] - p[..., 1])
            - (c[:, 0] - p[..., 0]) * (b[:, 1] - p[..., 1])
        ) / det
        v = (
            (c[:, 0] - p[..., 0]) * (a[:, 1] - p[..., 1])
            - (a[:, 0] - p[..., 0]) * (c[:, 1] - p[..., 1])
        ) / det
        w = 1.0 - u - v
        inside = (u >= 0) & (v >= 0) & (w >= 0)
        z = np.where(inside, u * a[:, 2] + v * b[:, 2] + w * c[:, 2], -np.inf)
        zmax = z.max(axis=1)
        out_sorted[i0 : i0 + 64] = np.where(np.isfinite(zmax), zmax, np.nan)
    out = np.empty(len(pts))
    out[order] = out_sorted
    return out


def _cavity(V: np.ndarray, F: np.ndarray, step: float = 0.004) -> tuple[np.ndarray, float]:
    """(x, y) centre and floor height of the lowest region seen from above inside V's outline."""
    lo, hi = V[:, :2].min(0), V[:, :2].max(0)
    xs = np.arange(lo[0] + step / 2, hi[0], step)
    ys = np.arange(lo[1] + step / 2, hi[1], step)
    P = np.array([(x, y) for x in xs for y in ys])
    h = _height_map(V, np.asarray(F), P)
    hit = ~np.isnan(h)
    if not hit.any():
        return 0.5 * (lo + hi), float(V[:, 2].min())
    floor = float(np.nanmin(h))
    cells = hit & (h <= floor + 0.003)
    return P[cells].mean(axis=0), floor


class _Clock:
    def __init__(self, limit: float) -> None:
        self.t0 = time.perf_counter()
        self.cpu0 = time.process_time()
        self.limit = limit
        self.phases: dict[str, float] = {
            "ik": 0.0,
            "rrt": 0.0,
            "cartesian": 0.0,
            "goals": 0.0,
            "screen": 0.0,
            "checks": 0.0,
            "rrt.search": 0.0,
            "rrt.simplify": 0.0,
            "rrt.recheck": 0.0,
        }
        self.counts: dict[str, int] = {
            "rrt_queries": 0,
            "rrt_failed": 0,
            "rrt_checks": 0,
            "grasps_tried": 0,
            "grasps_deferred": 0,
        }

    def count(self, what: str, n: int) -> None:
        self.counts[what] = self.counts.get(what, 0) + n

    def left(self) -> float:
        return self.limit - (time.perf_counter() - self.t0)

    def add(self, phase: str, t_start: float) -> None:
        self.phases[phase] += time.perf_counter() - t_start


class _Fail(Exception):
    def __init__(self, status: str, primitive: str, message: str, budget: bool = False) -> None:
        super().__init__(message)
        self.status, self.primitive, self.message = status, primitive, message
        # True when an RRT query stopped on its check budget: a deeper pass may still succeed.
        self.budget = budget


def _status_name(s: Any) -> str:
    return str(s.name) if hasattr(s, "name") else str(s).split(".")[-1]


class _Planner:
    def __init__(
        self,
        scene: Scene,
        tpg: TaskGraph,
        grasp_maps: Mapping[str, Any],
        request: PlanRequest,
        progress: Callable[[str], None] | None,
    ) -> None:
        self.scene, self.tpg, self.maps, self.req = scene, tpg, grasp_maps, request
        self.progress = progress or (lambda msg: None)
        self.clock = _Clock(request.time_limit)
        self.rng_seed = request.seed
        self.ik_converged = 0
        self.budget = request.rrt_checks  # RRT check budget of the current pass
        self.blocks: dict[tuple[str, int], GraspBlockArrays | None] = {}

    # ---- grasp blocks
    def block(self, obj: SceneObject, part: int) -> GraspBlockArrays | None:
        key = (obj.name, part)
        if key not in self.blocks:
            src = self.maps.get(obj.name)
            blk = None
            if src is not None:
                for k in (part, obj.part_tags[part]):
                    try:
                        raw = src.block(k) if hasattr(src, "block") else src[k]
                    except (KeyError, IndexError, LookupError):
                        continue
                    if raw is not None:
                        blk = as_block(raw, where=f"grasp block of {obj.name} part {part}")
                        break
            self.blocks[key] = blk
        return self.blocks[key]

    # ---- motion wrappers: each raises _Fail with the C++ status on failure
    def ik(
        self,
        world: Any,
        X: np.ndarray,
        q0: np.ndarray,
        collision: bool = True,
        solutions: int | None = None,
    ) -> np.ndarray:
        t = time.perf_counter()
        r = _pl.IkRequest()
        r.X_WH = X
        r.initial = q0
        r.restarts = self.req.ik_restarts
        r.max_solutions = solutions or self.req.ik_solutions
        self.rng_seed += 1
        r.seed = self.rng_seed
        res = world.solve_ik(r) if collision else _pl.solve_ik(world.arm, r)
        self.clock.add("ik", t)
        # Attempts that reached the pose before the collision filter: 0 means out of reach.
        self.ik_converged = int(res.converged)
        return np.asarray(res.solutions)

    def rrt(
        self, world: Any, q0: np.ndarray, goals: list[np.ndarray], what: str
    ) -> tuple[np.ndarray, int]:
        """RRTConnect from q0 to whichever of ``goals`` it reaches: (path, index of the goal).

        Raises _Fail ``no_path`` (``budget=True`` when the query ran out of its check budget
        rather than proving anything), or ``timeout`` when the whole search's time is spent.
        """
        left = self.clock.left()
        if left <= 0:
            raise _Fail("timeout", what, "planning time limit reached")
        t = time.perf_counter()
        m = _pl.MotionRequest()
        m.start = q0
        m.goals = np.asarray(goals, dtype=np.float64).reshape(-1, 7)
        m.time_limit = min(self.req.rrt_time, left)
        m.max_checks = self.budget
        m.simplify_time = self.req.simplify_time
        m.resolution = self.req.resolution
        self.rng_seed += 1
        m.seed = self.rng_seed
        res = _pl.plan_motion(world, m)
        self.clock.add("rrt", t)
        self.clock.count("rrt_queries", 1)
        self.clock.count("rrt_checks", int(res.checks))
        self.clock.phases["rrt.search"] += res.seconds_plan
        self.clock.phases["rrt.simplify"] += res.seconds_simplify
        self.clock.phases["rrt.recheck"] += res.seconds_check
        if not res.success():
            st = _status_name(res.status)
            # One query's own limit (its check budget, or rrt_time) running out is this
            # attempt's "no path"; only the whole search's limit makes the plan a timeout.
            over = self.clock.left() <= 0
            self.clock.count("rrt_failed", 1)
            raise _Fail(
                "timeout" if over else "no_path",
                what,
                f"{st}: {res.message}",
                budget=st == "timeout",
            )
        return np.asarray(res.path), int(res.goal_index)

    def line(self, world: Any, q0: np.ndarray, X_goal: np.ndarray, what: str) -> np.ndarray:
        t = time.perf_counter()
        c = _pl.CartesianRequest()
        c.start, c.X_WH_goal, c.resolution = q0, X_goal, self.req.resolution / 2
        res = _pl.plan_cartesian(world, c)
        self.clock.add("cartesian", t)
        if not res.success():
            st = _status_name(res.status)
            raise _Fail("no_ik" if st == "no_ik" else "no_path", what, f"{st}: {res.message}")
        return np.asarray(res.path)

    # ---- cheap screens (no IK, no arm): necessary conditions of a grasp in this scene
    def _hit_names(self, world: Any, X: np.ndarray, joints: np.ndarray, ignore: list[int]) -> str:
        """Names of the scene objects the lone hand at X touches (for failure messages)."""
        col = world.collision
        ids = [k for k in range(col.n_objects()) if k not in ignore]
        hit = [
            col.object_name(k)
            for k in ids
            if not world.hand_free(X, joints, [i for i in ids if i != k] + list(ignore))
        ]
        return ", ".join(hit) or "the scene"

    def screen_pick(
        self, world: Any, X_grasp: np.ndarray, blk: GraspBlockArrays, gi: int, oid: int
    ) -> list[float]:
        """Standoffs (longest first) of collision-free pregrasps for grasp ``gi`` at its object's
        current pose.

        The lone hand, closed at the grasp, may touch only its object; open at the pregrasp,
        nothing. A grasp map is computed on the object alone (§IV-B), so in the scene many grasps
        put the hand through the floor (e.g. end-on under a table's foot): this rejects them in
        microseconds, before any IK. When the map's pregrasp (the closing simulation's start,
        ``standoff`` back along -z_H) hits something, shorter standoffs on the same approach line
        are tried: the simulated approach was free of the object all along it.
        """
        t = time.perf_counter()
        try:
            j_pre, j_close = blk.joints_pre[gi], blk.joints[gi]
            if not world.hand_free(X_grasp, j_close, [oid]):
                raise _Fail(
                    "no_ik",
                    "grasp",
                    "the closed hand at the grasp hits "
                    + self._hit_names(world, X_grasp, j_close, [oid]),
                )
            s0 = float(blk.standoff[gi])
            free = []
            for frac in (1.0, 0.66, 0.33):
                s = max(s0 * frac, _MIN_STANDOFF)
                if s not in free and world.hand_free(X_grasp @ _tz(-s), j_pre, []):
                    free.append(s)
            if free:
                return free
            raise _Fail(
                "no_ik",
                "pregrasp",
                "the open hand at the pregrasp hits "
                + self._hit_names(world, X_grasp @ _tz(-s0), j_pre, []),
            )
        finally:
            self.clock.add("screen", t)

    def screen_place(
        self,
        world: Any,
        q: np.ndarray,
        blk: GraspBlockArrays,
        gi: int,
        oid: int,
        goals: list[np.ndarray],
    ) -> list[np.ndarray]:
        """The goal poses where grasp ``gi`` can release its object: the lone closed hand at the
        place pose touches nothing but the held object, and the arm reaches the place pose and the
        pose ``lift`` above it (IK without collisions: microseconds). Raises when none is left."""
        t, ik0 = time.perf_counter(), self.clock.phases["ik"]
        X_OH, j_close = blk.X_OH[gi], blk.joints[gi]
        hand_hits = []
        reachable = []
        for X_goal in goals:
            Xp = X_goal @ X_OH
            if not world.hand_free(Xp, j_close, [oid]):
                hand_hits.append(Xp)
                continue
            if len(self.ik(world, Xp, q, collision=False, solutions=1)) and len(
                self.ik(world, _tz(self.req.lift) @ Xp, q, collision=False, solutions=1)
            ):
                reachable.append(X_goal)
        # The IK calls count as "ik"; "screen" is the hand probes.
        self.clock.phases["screen"] += time.perf_counter() - t - (self.clock.phases["ik"] - ik0)
        if reachable:
            return reachable
        if len(hand_hits) == len(goals):
            raise _Fail(
                "no_ik",
                "place",
                "the closed hand at every place pose hits "
                + self._hit_names(world, hand_hits[0], j_close, [oid]),
            )
        raise _Fail("no_ik", "place", "no IK solution at any place pose")

    # ---- one grasp of one action
    def try_grasp(
        self,
        world: Any,
        poses: dict[str, np.ndarray],
        q: np.ndarray,
        action: AugmentedAction,
        blk: GraspBlockArrays,
        gi: int,
        goals: list[np.ndarray],
    ) -> tuple[list[Segment], np.ndarray, np.ndarray]:
        col = world.collision
        name = action.object
        oid = col.object_id(name)
        X_WO = poses[name]
        X_OH = blk.X_OH[gi]
        X_grasp = X_WO @ X_OH
        j_pre, j_close = blk.joints_pre[gi], blk.joints[gi]
        # The hand as the previous action left it (opened at its place), or as at the start.
        hand_now = np.asarray(world.hand_joints, dtype=np.float64).copy()
        # Cheap screens first: the lone hand at the grasp, pregrasp and place poses against the
        # scene, IK without collisions at the place poses; only then collision-aware IK and RRT.
        standoffs = self.screen_pick(world, X_grasp, blk, gi, oid)
        reachable = self.screen_place(world, q, blk, gi, oid, goals)
        world.set_hand_joints(j_pre)
        # The pregrasp and the way to it keep the hand off the target; from the approach on the
        # hand may touch it (the fingers close on it). Where no arm posture reaches the map's
        # pregrasp without touching the scene (the forearm on the floor beside a low handle),
        # a shorter standoff on the same approach line may be reached: the closing simulation's
        # approach was free of the object all along it.
        q_pres = np.zeros((0, 7))
        reached = 0
        for standoff in standoffs:
            q_pres = self.ik(world, X_grasp @ _tz(-standoff), q)
            reached += self.ik_converged
            if len(q_pres):
                break
        if not len(q_pres):
            # Whether the arm reaches the pregrasp at all (the paper's failure is of grasps the
            # arm cannot take, not of an over-conservative collision model): Table I's reasons.
            raise _Fail(
                "no_ik",
                "pregrasp",
                "no collision-free IK solution at the pregrasp ("
                + ("every posture reaching it collides)" if reached else "out of the arm's reach)"),
            )
        # Every IK solution of the pregrasp whose straight approach is free is a goal of one
        # RRTConnect query (a multi-goal search): an arm posture the search cannot reach, in a
        # pocket of the free space, may have a sibling it reaches at once.
        approaches = []
        last = _Fail("no_path", "approach", "no approach")
        for q_pre in q_pres:
            world.set_hand_object_allowed(oid, True)
            try:
                approaches.append(self.line(world, q_pre, X_grasp, "approach"))
            except _Fail as f:
                last = f
            finally:
                world.set_hand_object_allowed(oid, False)
        if not approaches:
            raise last
        # The hand takes the grasp's preshape along a checked path: where the arm is (the
        # previous action's end), else at the pregrasp, the arm moving there with the hand as it
        # is. At an action's end the new preshape can meet the object just placed or the floor
        # (a wide spread beside a turned table), at "home" the open hand meets the shoulder;
        # the open hand at the pregrasp was screened free.
        segs = []
        same = bool(np.allclose(hand_now, j_pre))
        here = same or hand_motion_free(world, q, hand_now, j_pre)
        raised = None
        if not here:
            # Next, straight up from there with the hand as it is (out of the placed object's
            # way: the previous hand opened beside it), where the preshape may be free.
            world.set_hand_joints(hand_now)
            try:
                # _tz pre-multiplied: a translation along the world's +z.
                up = self.line(world, q, _tz(_RESHAPE_RAISE) @ np.asarray(world.arm.fk(q)),
                               "preshape")
                if hand_motion_free(world, up[-1], hand_now, j_pre):
                    raised = up
            except _Fail:
                pass
            finally:
                world.set_hand_joints(j_pre)
        if here or raised is not None:
            q_from = q
            if raised is not None:
                segs.append(Segment("raise", raised, hand_now.copy()))
                q_from = raised[-1]
            if not same:
                segs.append(
                    Segment("preshape", q_from[None].copy(), hand_now.copy(), None, j_pre.copy())
                )
            to_pre, k = self.rrt(world, q_from, [a[0] for a in approaches], "move_to_pregrasp")
            approach = approaches[k]
            segs.append(Segment("move_to_pregrasp", to_pre, j_pre.copy()))
        else:
            there = [i for i, a in enumerate(approaches)
                     if hand_motion_free(world, a[0], hand_now, j_pre)]
            if not there:
                raise _Fail(
                    "no_path",
                    "preshape",
                    "the hand cannot take its preshape where the arm is, above it, nor at "
                    "the pregrasp",
                )
            world.set_hand_joints(hand_now)
            try:
                to_pre, k = self.rrt(
                    world, q, [approaches[i][0] for i in there], "move_to_pregrasp"
                )
            finally:
                world.set_hand_joints(j_pre)
            approach = approaches[there[k]]
            segs.append(Segment("move_to_pregrasp", to_pre, hand_now.copy()))
            segs.append(
                Segment("preshape", to_pre[-1:].copy(), hand_now.copy(), None, j_pre.copy())
            )
        world.set_hand_object_allowed(oid, True)
        segs.append(Segment("approach", approach, j_pre.copy()))
        q_g = approach[-1]
        # The closing simulation knew the object (and its supports) only: the fingers closing
        # on it must not sweep through anything else (a neighbour, an obstacle).
        if not hand_motion_free(world, q_g, j_pre, j_close):
            raise _Fail("no_path", "close", "the closing fingers hit "
                        + self._hit_names(world, X_grasp, j_close, [oid]))
        # Close and attach; contacts the object has now (its support) are allowed while lifting.
        world.set_hand_joints(j_close)
        segs.append(Segment("close", approach[-1:], j_pre.copy(), None, j_close.copy()))
        world.set_configuration(q_g)
        world.attach(oid)
        held_pairs = []
        for c in world.contacts(q_g):
            names = {c.first, c.second}
            if f"object:{name}" in names:
                other = (names - {f"object:{name}"}).pop()
                if other.startswith("object:"):
                    held_pairs.append(col.object_id(other.split(":", 1)[1]))
        for o in held_pairs:
            col.set_object_pair_allowed(oid, o, True)
        try:
            lift = self.line(world, q_g, _tz(self.req.lift) @ X_grasp, "lift")
        finally:
            for o in held_pairs:
                col.set_object_pair_allowed(oid, o, False)
        q_l = lift[-1]
        if not world.is_valid(q_l):
            raise _Fail("no_path", "lift", "the lifted object still touches the scene")
        segs.append(Segment("lift", lift, j_close.copy(), name))
        last = _Fail("no_ik", "transfer", "no place pose")
        budget_hit = False  # a transfer query ran out of checks: a deeper pass may succeed
        support = [] if action.target is None else [col.object_id(str(action.target))]
        if col.n_objects() and "floor" in [col.object_name(i) for i in range(col.n_objects())]:
            support.append(col.object_id("floor"))
        for X_goal in reachable:
            Xp = X_goal @ X_OH
            q_aboves = self.ik(world, _tz(self.req.lift) @ Xp, q_l)
            if not len(q_aboves):
                last = _Fail("no_ik", "transfer", "no collision-free IK above the place pose")
                continue
            # The place line from each posture above the goal first (cheap), then one
            # multi-goal RRTConnect query to the postures whose line is free.
            places = []
            for q_above in q_aboves:
                for o in support:
                    col.set_object_pair_allowed(oid, o, True)
                try:
                    places.append(self.line(world, q_above, Xp, "place"))
                except _Fail as f:
                    last = f
                finally:
                    for o in support:
                        col.set_object_pair_allowed(oid, o, False)
            if not places:
                continue
            try:
                transfer, k = self.rrt(world, q_l, [p[0] for p in places], "transfer")
            except _Fail as f:
                if f.status == "timeout":
                    raise
                budget_hit = budget_hit or f.budget
                last = f
                continue
            place = places[k]
            segs += [
                Segment("transfer", transfer, j_close.copy(), name),
                Segment("place", place, j_close.copy(), name),
            ]
            q_p = place[-1]
            world.set_configuration(q_p)
            X_final = np.asarray(col.object_pose(oid))
            world.detach(oid)
            opened, retreat = self.release(world, q_p, oid, blk, gi)
            segs.append(Segment("open", place[-1:], j_close.copy(), None, opened.copy()))
            segs.append(Segment("retreat", retreat, opened.copy()))
            return segs, X_final, retreat[-1]
        last.budget = last.budget or budget_hit
        raise last

    def release(
        self, world: Any, q_p: np.ndarray, oid: int, blk: GraspBlockArrays, gi: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Open the hand at the place pose and back it out along -z_H by the standoff.

        The grasp's own pregrasp opening comes first; where its fingers, stretched out, would
        meet the support (a leg held near the floor after a turn, the pregrasp fingers of an
        end-on grasp), the fingers open less: to upright (π/2, parallel to the retreat) or
        0.3 rad off the closed angles, never more closed than the grasp itself (the closing
        stopped at the contacts, so every angle between the two is free of the object).
        """
        j_pre, j_close = blk.joints_pre[gi], blk.joints[gi]
        upright = np.minimum(np.full(3, np.pi / 2), j_close[1:] - 0.15)
        choices = [
            j_pre,
            np.concatenate([j_close[:1], np.maximum(upright, j_pre[1:])]),
            np.concatenate([j_close[:1], np.maximum(j_close[1:] - 0.3, j_pre[1:])]),
        ]
        last = _Fail("no_path", "open", "the opened hand hits the scene")
        X_p = np.asarray(world.arm.fk(q_p))
        # Back out along -z_H; when that leads down (an approach that pointed down at the pick
        # points up after a turn), level: the wrist of a hand placed low meets the floor.
        back = -X_p[:3, 2]
        dirs = [back]
        if back[2] < -0.05 and np.linalg.norm(back[:2]) > 0.3:
            dirs.append(np.array([back[0], back[1], 0.0]) / np.linalg.norm(back[:2]))
        # Straight up as a last resort, after every opening along the approach line: a hand
        # placed low and far out with its wrist at joint 6's +-1.6 rad limit (a table-leg grasp
        # approached horizontally towards the base) cannot track the straight line back along
        # -z_H, although the arm reaches above the place pose. Off the approach line the open
        # hand must clear the placed object all along (checked, not allowed).
        up = np.array([0.0, 0.0, 1.0])
        tries = [(o, d, False) for o in choices for d in dirs]
        if abs(float(back[2])) < 0.9:
            tries += [(o, up, True) for o in choices]
        dist = max(float(blk.standoff[gi]), 0.05)
        along_failure = None
        for opened, d, strict in tries:
            if strict and along_failure is None:
                along_failure = last
            world.set_hand_joints(opened)
            try:
                # The fingers open from the grasp along a checked path (an arc between two free
                # ends can still sweep through the support), leaving the placed object's surface.
                world.set_hand_object_allowed(oid, True)
                if not hand_motion_free(world, q_p, j_close, opened):
                    continue
                world.set_hand_object_allowed(oid, not strict)
                if not world.is_valid(q_p):
                    continue
                X_back = X_p.copy()
                X_back[:3, 3] += dist * d
                try:
                    retreat = self.line(world, q_p, X_back, "retreat")
                except _Fail as f:
                    last = f
                    continue
            finally:
                world.set_hand_object_allowed(oid, False)
            if not world.is_valid(retreat[-1]):
                last = _Fail("no_path", "retreat", "the hand still touches the placed object")
                continue
            return np.asarray(opened, dtype=np.float64), retreat
        # The reason reported is the one along the approach line (the usual retreat).
        raise along_failure or last

    def plan_action(
        self, world: Any, poses: dict[str, np.ndarray], q: np.ndarray, action: AugmentedAction
    ) -> tuple[Step | None, list[dict[str, Any]]]:
        t_action = time.perf_counter()
        obj = self.scene.object(action.object)
        col = world.collision
        oid = col.object_id(obj.name)
        exact = obj.parts_tagged(action.part)
        equiv = [p for p in obj.parts_tagged(str(action.part_class)) if p not in exact]
        if not exact and not equiv:
            return None, [
                {
                    "label": action.label,
                    "status": "infeasible",
                    "primitive": "parts",
                    "message": f"{obj.name} has no part tagged {action.part!r}",
                }
            ]
        t = time.perf_counter()
        goals = goal_poses(self.scene, action, poses, self.req.yaws, self.req.place_clearance)
        # A goal pose where the object would overlap a neighbour (or an obstacle) is no goal,
        # whatever the grasp.
        free_goals = [G for G in goals if not col.object_collides_at(oid, G)]
        self.clock.add("goals", t)
        if not free_goals:
            return None, [
                {
                    "label": action.label,
                    "status": "infeasible",
                    "primitive": "goal",
                    "message": f"every goal pose of {obj.name} overlaps another object",
                }
            ]
        goals = free_goals
        failures: list[dict[str, Any]] = []
        attempts = 0
        # Per group (the action's own parts, then their equivalents, §IV-C): a first pass over
        # every grasp with the cheap RRT budget, then a second, deeper pass over the grasps whose
        # only failure was an RRT query running out of checks (iterative deepening: a grasp
        # whose pregrasp no search reaches no longer costs the deep budget before the others
        # have been tried).
        for group in (exact, equiv):
            todo: list[tuple[int, GraspBlockArrays, int]] = []
            for part in group:
                blk = self.block(obj, part)
                if blk is None or len(blk) == 0:
                    failures.append(
                        {
                            "label": action.label,
                            "part": part,
                            "status": "infeasible",
                            "primitive": "grasp_map",
                            "grasps": 0,
                            "message": (
                                f"no grasps on {obj.name} part {part} ({obj.part_tags[part]})"
                            ),
                        }
                    )
                    continue
                n = (
                    len(blk)
                    if self.req.grasps_per_part is None
                    else min(len(blk), self.req.grasps_per_part)
                )
                self.progress(
                    f"{action.label}: {obj.name} by part {part} ({obj.part_tags[part]}), "
                    f"{n} grasps"
                )
                todo += [(part, blk, gi) for gi in range(n)]
            passes = [self.req.rrt_checks]
            if self.req.rrt_checks_retry > self.req.rrt_checks:
                passes.append(self.req.rrt_checks_retry)
            for depth, budget in enumerate(passes):
                self.budget = budget
                deferred = []
                for part, blk, gi in todo:
                    attempts += 1
                    if self.clock.left() <= 0:
                        failures.append(
                            {
                                "label": action.label,
                                "part": part,
                                "grasp": gi,
                                "status": "timeout",
                                "primitive": "search",
                                "message": "planning time limit reached",
                            }
                        )
                        return None, failures
                    self.clock.count("grasps_tried", 1)
                    X_WO_start = poses[obj.name].copy()
                    hand0 = np.asarray(world.hand_joints).copy()
                    try:
                        segs, X_final, _ = self.try_grasp(world, poses, q, action, blk, gi, goals)
                    except _Fail as f:
                        # Roll the world back to before this attempt.
                        if col.attached_link(oid) >= 0:
                            world.detach(oid)
                        col.set_object_pose(oid, X_WO_start)
                        world.set_hand_object_allowed(oid, False)
                        world.set_hand_joints(hand0)
                        failures.append(
                            {
                                "label": action.label,
                                "part": part,
                                "grasp": gi,
                                "status": f.status,
                                "primitive": f.primitive,
                                "message": f.message,
                                "rrt_checks": budget,
                            }
                        )
                        if f.status == "timeout":
                            return None, failures
                        if f.budget:
                            deferred.append((part, blk, gi))
                        continue
                    col.set_object_pose(oid, X_final)
                    poses[obj.name] = X_final
                    step = Step(
                        str(action.label),
                        action,
                        part,
                        obj.part_tags[part],
                        gi,
                        part not in exact,
                        X_WO_start,
                        X_final,
                        segs,
                        attempts,
                        time.perf_counter() - t_action,
                    )
                    return step, failures
                self.clock.count("grasps_deferred", len(deferred) if depth == 0 else 0)
                todo = deferred
                if not todo:
                    break
        return None, failures


def _summarise(failures: list[dict[str, Any]]) -> str:
    if not failures:
        return "infeasible"
    st = [f["status"] for f in failures]
    for s in ("timeout", "no_path", "no_ik", "infeasible"):
        if s in st and (s != "no_ik" or "no_path" not in st):
            return s
    return st[-1]


def plan_task(
    scene: Scene,
    tpg: Any,
    grasp_maps: Mapping[str, Any],
    request: PlanRequest | None = None,
    progress: Callable[[str], None] | None = None,
) -> PlanResult:
    """Plan the task of ``tpg`` in ``scene`` with the objects' grasp maps (paper §IV-C).

    Parameters
    ----------
    scene : Scene
    tpg : TaskGraph or partgrasp.task.TaskPrecedenceGraph
    grasp_maps : mapping of object name to a grasp map
        Each value has ``block(part)`` (part id, else its tag) returning a :class:`GraspBlock`,
        or is a mapping from part id (or tag) to a block.
    request : PlanRequest, optional
    progress : callable, optional
        Called with one-line messages while the search runs.

    Returns
    -------
    PlanResult
        ``success`` with one :class:`Step` per action in a TPG-compatible order, or the status of
        the failing action (``no_ik``, ``no_path``, ``timeout``, ``infeasible``) and every failed
        attempt in ``failures``.
    """
    req = request or PlanRequest()
    tpg = as_task_graph(tpg)
    for a in tpg.actions:
        scene.object(a.object)
        if a.target is not None:
            scene.object(a.target)
    p = _Planner(scene, tpg, grasp_maps, req, progress)
    result = PlanResult(status="infeasible")
    start = np.asarray(scene.start, dtype=np.float64)
    world = None
    done_after: dict[tuple[str, ...], Step] = {}
    failed_after: dict[tuple[str, ...], list[dict[str, Any]]] = {}
    for k, seq in enumerate(tpg.linear_extensions()):
        if req.max_sequences is not None and k >= req.max_sequences:
            break
        result.sequences_tried = k + 1
        p.progress(f"sequence {k + 1}: {' '.join(seq)}")
        # One world for every sequence: building the objects' BVHs costs ~60 ms per mesh, and a
        # failed attempt restores everything it changed but the poses, reset here.
        if world is None:
            world = scene.build_world()
        col = world.collision
        for n, o in scene.objects.items():
            oid = col.object_id(n)
            if col.attached_link(oid) >= 0:
                world.detach(oid)
            col.set_object_pose(oid, o.X_WO)
        world.set_hand_joints(np.asarray(scene.start_hand, dtype=np.float64))
        if not world.is_valid(start):
            contacts = ", ".join(f"{c.first}/{c.second}" for c in world.contacts(start))
            result.status, result.message = (
                "infeasible",
                f"start configuration is invalid ({contacts})",
            )
            break
        poses = {n: o.X_WO.copy() for n, o in scene.objects.items()}
        q = start
        steps: list[Step] = []
        failed = None
        for i, label in enumerate(seq):
            # The world after the same actions in the same order is the same world: an action
            # planned (or failed) after this prefix in an earlier sequence is taken from there,
            # not planned again (A1 of "A1 B1 C1" and of "A1 C1 B1").
            key = tuple(seq[: i + 1])
            if key in done_after:
                step = done_after[key]
                oid = col.object_id(step.action.object)
                col.set_object_pose(oid, step.X_WO_goal)
                poses[step.action.object] = step.X_WO_goal.copy()
                world.set_hand_joints(step.segments[-1].hand)
                p.progress(f"{label}: as planned after {' '.join(seq[:i]) or 'the start'} before")
            elif key in failed_after:
                fails = failed_after[key]
                result.failures += [dict(f, sequence=k + 1) for f in fails]
                failed = (label, _summarise(fails))
                p.progress(f"{label}: failed after {' '.join(seq[:i]) or 'the start'} before")
                break
            else:
                step, fails = p.plan_action(world, poses, q, tpg.action(label))
                result.failures += [dict(f, sequence=k + 1) for f in fails]
                if step is None:
                    if not any(f["status"] == "timeout" for f in fails):
                        failed_after[key] = fails
                    failed = (label, _summarise(fails))
                    break
                done_after[key] = step
                p.progress(
                    f"{label}: planned with part {step.part} ({step.part_tag}) "
                    f"grasp {step.grasp_index} "
                    f"after {step.attempts} attempt(s)"
                )
            steps.append(step)
            q = step.segments[-1].path[-1]
        if failed is None:
            result.status, result.steps, result.sequence = "success", steps, tuple(seq)
            result.message = f"planned {len(steps)} actions"
            # An independent dense re-check of every segment in its world state.
            t = time.perf_counter()
            result.dense_check_ok = recheck(scene, result, req.resolution / 4, world)
            p.clock.add("checks", t)
            break
        result.status = failed[1]
        result.message = f"action {failed[0]} failed ({failed[1]}) in sequence {' '.join(seq)}"
        if result.status == "timeout":
            break
    # "cpu": the process's CPU seconds (the planner is single-threaded: its time on one core,
    # whatever else a shared machine runs); the phases and "total" are wall-clock seconds.
    result.timings = dict(
        p.clock.phases,
        total=time.perf_counter() - p.clock.t0,
        cpu=time.process_time() - p.clock.cpu0,
    )
    result.counters = dict(p.clock.counts)
    return result


def recheck(scene: Scene, result: PlanResult, resolution: float, world: Any = None) -> bool:
    """Replays a plan in a fresh world and re-checks every segment at ``resolution`` radians.

    Segments that touch on purpose are checked with the same allowances the planner used: the
    hand may touch the grasped object from pregrasp to retreat, and the held object its support
    while lifting and placing. ``world`` (a WamWorld of this scene) is reused when given: its
    objects are put back to their initial poses first.
    """
    world = scene.build_world() if world is None else world
    col = world.collision
    for n, o in scene.objects.items():
        oid = col.object_id(n)
        if col.attached_link(oid) >= 0:
            world.detach(oid)
        col.set_object_pose(oid, o.X_WO)
        world.set_hand_object_allowed(oid, False)
    world.set_hand_joints(np.asarray(scene.start_hand, dtype=np.float64))
    if not world.is_valid(np.asarray(scene.start, dtype=np.float64)):
        return False
    poses = {n: o.X_WO.copy() for n, o in scene.objects.items()}
    for step in result.steps:
        oid = col.object_id(step.action.object)
        support = [col.object_id("floor")]
        if step.action.target is not None:
            support.append(col.object_id(step.action.target))
        for seg in step.segments:
            world.set_hand_joints(seg.hand)
            world.set_hand_object_allowed(
                oid, seg.primitive not in ("raise", "preshape", "move_to_pregrasp")
            )
            if seg.primitive == "lift":
                world.set_configuration(seg.path[0])
                world.attach(oid)
            touching = seg.primitive in ("lift", "place")
            for o in support:
                col.set_object_pair_allowed(oid, o, touching)
            if seg.primitive in ("preshape", "close", "open"):
                # A hand motion at a fixed arm posture: its joints' path, densely.
                if not hand_motion_free(
                    world, seg.path[0], seg.hand, seg.hand_end, step=_HAND_STEP / 4
                ):
                    return False
            elif world.first_invalid(seg.path, resolution) >= 0:
                return False
            if seg.primitive == "place":
                world.set_configuration(seg.path[-1])
                poses[step.action.object] = np.asarray(col.object_pose(oid))
                world.detach(oid)
                for o in support:
                    col.set_object_pair_allowed(oid, o, False)
        world.set_hand_object_allowed(oid, False)
        if not world.is_valid(step.segments[-1].path[-1]):
            return False
    return True
