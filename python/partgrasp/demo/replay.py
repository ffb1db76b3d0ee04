"""Replay of a demonstration through the ODE scene, with virtual grasping (paper §IV-A).

Each sample of a :class:`~partgrasp.demo.DemoStream` places the virtual hand's links (forward
kinematics of the glove joints from the tracked wrist), advances the physics by the sample period
and collects the hand's contacts. A *virtual grasp* begins when the hand is closed and its contacts
on one object hold it: the 6-D grasp wrench space of the contact set (soft-finger friction cones)
is force closure with a Ferrari–Canny ε of at least ``onset_epsilon`` for ``onset_samples``
samples (:func:`hold_quality`); the object is then attached to the palm and moves with the hand.
The grasp ends when the hand opens (or loses every contact); physics then lets
the object fall and settle, and the resting poses of all objects are recorded for action
recognition. The contacts at the grasp's onset, in the object's frame, give the grasped part by
eq. (1)–(2) (:class:`partgrasp.parts.PartSampler`); they are kept with their ε and hull volume."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from partgrasp.demo.hand_model import HandModel
from partgrasp.demo.scene import DemoScene, LiveScene
from partgrasp.demo.stream import DemoStream
from partgrasp.errors import InvalidInputError
from partgrasp.parts import PartVote

__all__ = ["ReplayOptions", "HoldQuality", "GraspEvent", "ReplayResult", "Replayer",
           "contacts_hold", "hold_quality", "replay", "dedupe_contacts"]


@dataclass(frozen=True)
class ReplayOptions:
    """Parameters of the replay and of virtual grasping.

    Attributes
    ----------
    substeps : int
        Physics steps per stream sample: 4 at 100 Hz (2.5 ms steps) keeps trimesh–trimesh
        resting contacts stable (a cup dropped on the table stays upright; at 5 ms some tip).
    friction : float
        μ of the hand's contacts in the hold test (skin on wood/plastic, about 0.8).
    torsion_radius : float
        Contact-pad radius of the soft-finger model in the hold test, metres
        (:func:`hold_quality`).
    cone_edges : int
        Edges of each linearised friction cone in the hold test.
    onset_epsilon : float
        Ferrari–Canny ε a force-closure contact set must also reach for a grasp to begin
        (0: force closure suffices). Above 0 every candidate sample builds a 6-D hull, which
        costs tenths of a second; at 0 closure is a linear programme and the hull is built once
        per grasp, for the recorded ε and volume.
    min_flexion : float
        Mean finger MCP+PIP flexion (rad) below which the hand counts as open: an open hand
        brushing an object never grasps it.
    onset_samples, release_samples : int
        Consecutive samples the hold test must pass to begin a grasp, and the hand must stay
        open (or lose every contact) to end it. The two tests differ on purpose, a hysteresis:
        a grasp begins on force closure and ends only when the fingers extend, so contacts
        flickering across the closure boundary under tremor neither start nor drop a grasp.
    open_by : float
        How far (rad) the mean flexion must drop below its value at the onset for the hand to
        count as opening while it still touches the object.
    settle_speed : float
        An object is at rest below this speed (m/s) and ten times it in rad/s.
    settle_samples : int
        Samples at rest that complete a release.
    final_settle : float
        Seconds of extra physics after the last sample.
    record_every : int
        Keep the link and object poses of every k-th sample for pictures (0: none).
    """

    substeps: int = 4
    friction: float = 0.8
    torsion_radius: float = 0.005
    cone_edges: int = 8
    onset_epsilon: float = 0.0
    min_flexion: float = 0.2
    onset_samples: int = 2
    release_samples: int = 3
    open_by: float = 0.15
    settle_speed: float = 0.01
    settle_samples: int = 20
    final_settle: float = 1.0
    record_every: int = 0

    def __post_init__(self) -> None:
        if self.substeps < 1:
            raise InvalidInputError(f"ReplayOptions.substeps must be >= 1, got {self.substeps}")
        if not self.friction > 0:
            raise InvalidInputError(f"ReplayOptions.friction must be > 0, got {self.friction}")
        if not (self.torsion_radius >= 0 and self.onset_epsilon >= 0):
            raise InvalidInputError("ReplayOptions.torsion_radius and onset_epsilon must be >= 0")
        if self.cone_edges < 3:
            raise InvalidInputError(f"ReplayOptions.cone_edges must be >= 3, got {self.cone_edges}")
        for name in ("onset_samples", "release_samples", "settle_samples"):
            if getattr(self, name) < 1:
                raise InvalidInputError(f"ReplayOptions.{name} must be >= 1")
        if self.final_settle < 0 or self.record_every < 0:
            raise InvalidInputError("ReplayOptions.final_settle and record_every must be >= 0")


@dataclass(frozen=True)
class HoldQuality:
    """The grasp-wrench-space test of one contact set (:func:`hold_quality`).

    Attributes
    ----------
    force_closure : bool
        Whether the contacts' wrenches positively span R⁶ (the origin strictly inside their hull).
    epsilon : float
        Ferrari–Canny ε (L1: normal forces summing to 1; torque over the object's size), 0 unless
        force closure.
    volume : float
        6-D volume of the wrench hull (0 unless force closure).
    n_contacts : int
        Contacts that entered the test (after the per-link cap).
    n_digits : int
        Distinct digits touching (the palm counts as one).
    """

    force_closure: bool
    epsilon: float
    volume: float
    n_contacts: int
    n_digits: int

    def __bool__(self) -> bool:
        return self.force_closure


_NO_HOLD = HoldQuality(False, 0.0, 0.0, 0, 0)


@dataclass
class GraspEvent:
    """One virtual grasp, from its onset to the object's rest after release.

    Attributes
    ----------
    object : str
    start, end : int
        Sample index of the onset and of the release (``end`` is -1 while held at stream end).
    t_start, t_end : float
    links : (c,) int
        Hand link of each recorded contact.
    contacts_O, normals_O : (c, 3) float
        Contacts at the onset in the object's frame (normals out of the object).
    quality : HoldQuality
        The grasp-wrench-space test of the onset contacts (force closure, ε, volume).
    vote : PartVote
        Eq. (1)–(2) on ``contacts_O``.
    part : int
        k*, the grasped part instance.
    X_WO_start : (4, 4) float
        Object pose at the onset.
    rest_poses : dict[str, (4, 4) float]
        Every object's pose once the released object came to rest.
    settled : bool
        Whether it came to rest (False: the stream or the next grasp came first).
    """

    object: str
    start: int
    t_start: float
    links: np.ndarray
    contacts_O: np.ndarray
    normals_O: np.ndarray
    vote: PartVote
    X_WO_start: np.ndarray
    quality: HoldQuality = _NO_HOLD
    end: int = -1
    t_end: float = float("nan")
    rest_poses: dict[str, np.ndarray] = field(default_factory=dict)
    settled: bool = False

    @property
    def part(self) -> int:
        return self.vote.part

    @property
    def epsilon(self) -> float:
        return self.quality.epsilon

    @property
    def volume(self) -> float:
        return self.quality.volume


@dataclass
class ReplayResult:
    """What a replay saw.

    Attributes
    ----------
    scene : DemoScene
    grasps : list of GraspEvent
        In the order they began.
    initial_poses, final_poses : dict[str, (4, 4) float]
    frames : list of dict
        Recorded frames (``t``, ``X_WL`` (L, 4, 4), ``poses``, ``held``) when asked for.
    wall_seconds : float
        Time the replay took.
    duration : float
        Simulated seconds (stream duration plus the final settling).
    """

    scene: DemoScene
    grasps: list[GraspEvent]
    initial_poses: dict[str, np.ndarray]
    final_poses: dict[str, np.ndarray]
    frames: list[dict[str, Any]]
    wall_seconds: float
    duration: float

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second (> 1 is faster than real time)."""
        return self.duration / self.wall_seconds if self.wall_seconds > 0 else float("inf")


_CELL_SPAN = 1 << 15
_CELL_HALF = _CELL_SPAN // 2


def dedupe_contacts(links: np.ndarray, pos: np.ndarray, nrm: np.ndarray,
                    cell: float = 0.004) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One contact per link and ``cell``-sized voxel.

    ODE returns up to ``max_contacts`` points per geometry pair, many of them a fraction of a
    millimetre apart (one per touched triangle). Kept as they are, a palm pressed flat on a face
    would cast dozens of votes in eq. (1)–(2); one per 4 mm voxel and link makes each vote a
    distinct patch of skin touching the object.
    """
    if len(links) == 0:
        return links, pos, nrm
    cells = np.floor(pos / cell).astype(np.int64)
    if np.abs(cells).max() < _CELL_HALF and links.min() >= 0 and links.max() < _CELL_HALF:
        # Row-wise np.unique (axis=0) costs a millisecond per call on a handful of contacts;
        # packing (link, cell) into one int64 gives the same classes and first occurrences.
        c = cells + _CELL_HALF
        keys = ((links * _CELL_SPAN + c[:, 0]) * _CELL_SPAN + c[:, 1]) * _CELL_SPAN + c[:, 2]
        _, first = np.unique(keys, return_index=True)
    else:
        # Contacts more than 65 m from the origin (4 mm cells): rows, slowly.
        rows = np.concatenate([links[:, None], cells], axis=1)
        _, first = np.unique(rows, axis=0, return_index=True)
    first = np.sort(first)
    return links[first], pos[first], nrm[first]


def _spread_subset(pos: np.ndarray, k: int) -> np.ndarray:
    """Indices of ``k`` of ``pos`` chosen by farthest-point sampling (first point first)."""
    if len(pos) <= k:
        return np.arange(len(pos))
    chosen = [0]
    d = np.linalg.norm(pos - pos[0], axis=1)
    for _ in range(k - 1):
        j = int(np.argmax(d))
        chosen.append(j)
        d = np.minimum(d, np.linalg.norm(pos - pos[j], axis=1))
    return np.array(sorted(chosen))


def _force_closure_lp(W: np.ndarray) -> bool:
    """Whether the origin lies strictly inside the convex hull of the rows of ``W`` (k, 6).

    Equivalent to the hull test of :func:`partgrasp._core.grasp.wrench_hull_quality` and much
    cheaper per call (no 6-D hull): with the wrenches spanning R⁶, the origin is interior exactly
    when some convex combination with every weight positive gives zero, i.e. when the linear
    programme max t s.t. Wᵀλ = 0, Σλ = 1, λ ≥ t has t* > 0. Used for every sample of a possible
    onset; the hull itself is built once per grasp for ε and the volume.
    """
    from scipy.optimize import linprog

    k = W.shape[0]
    if k < 7 or np.linalg.matrix_rank(W, tol=1e-9 * max(float(np.abs(W).max()), 1.0)) < 6:
        return False
    # Variables (λ_1..λ_k, t); minimise -t.
    c = np.zeros(k + 1)
    c[-1] = -1.0
    A_eq = np.zeros((7, k + 1))
    A_eq[:6, :k] = W.T
    A_eq[6, :k] = 1.0
    b_eq = np.zeros(7)
    b_eq[6] = 1.0
    A_ub = np.hstack([-np.eye(k), np.ones((k, 1))])  # t - λ_i <= 0
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(k), A_eq=A_eq, b_eq=b_eq,
                  bounds=[(0, None)] * k + [(None, 1.0)], method="highs")
    # t* <= 1/k; 1e-6 of that is far above HiGHS's tolerances and far below a real margin.
    return bool(res.status == 0 and -res.fun > 1e-6 / k)


def _soft_finger_wrenches(p: np.ndarray, n_out: np.ndarray, c: np.ndarray, rho: float,
                          friction: float, torsion_radius: float, cone_edges: int) -> np.ndarray:
    """Primitive wrenches of soft-finger contacts: cone edges and the two torsion limits."""
    from partgrasp._core import grasp as _grasp

    inward = -n_out
    W = _grasp.primitive_wrenches(p, inward, friction, cone_edges, c, rho)
    if torsion_radius <= 0:
        return np.ascontiguousarray(W)
    mu_t = 2.0 / 3.0 * friction * torsion_radius / rho
    tau_n = np.cross((p - c) / rho, inward)
    twist = np.concatenate([np.hstack([inward, tau_n + mu_t * inward]),
                            np.hstack([inward, tau_n - mu_t * inward])])
    return np.ascontiguousarray(np.vstack([W, twist]))


def hold_quality(links: np.ndarray, positions: np.ndarray, normals: np.ndarray,
                 finger_of_link: np.ndarray, center: np.ndarray | None = None,
                 torque_scale: float | None = None, friction: float = 0.8,
                 torsion_radius: float = 0.005, cone_edges: int = 8,
                 per_link: int = 4, metric: bool = True,
                 metric_contacts: int = 8) -> HoldQuality:
    """Whether a contact set on one object holds it, with its grasp-wrench-space metric.

    The virtual-grasp onset test of paper §IV-A: force closure of the 6-D grasp wrench space, and
    the Ferrari–Canny ε ("Planning optimal grasps", ICRA 1992) and hull volume from the shared
    C++ hull of area ``grasp`` (:func:`partgrasp._core.grasp.wrench_hull_quality`). Each contact
    is a *soft finger* (skin is a pad, not a point): its linearised Coulomb cone of
    ``cone_edges`` primitive forces (:func:`partgrasp._core.grasp.primitive_wrenches`) plus two
    pure normal forces carrying the largest torsional moment ±μ_t about the normal. For a pad
    pressed over a disc of radius a with uniform pressure the torsional limit is μ_t = (2/3) μ a
    (Howe and Cutkosky, "Practical force-motion models for sliding manipulation", IJRR 1996); the
    hull of these wrenches lies inside the soft contact's elliptic limit surface, so the test is
    conservative (the linearisation of Ciocarlie, Lackner and Allen, "Soft finger model with
    adaptive contact geometry", 2007). Without torsion two opposing fingertips (a pinch) could
    never be force closure: nothing would resist a twist about the line joining them.

    At least two different digits (the palm counts as one) must touch, one of them a finger
    (index to little): a single finger lying across an edge does not hold, and neither does a
    palm resting on a table top with the thumb against a leg before the fingers have closed
    (palm and thumb alone are no grasp a person makes to lift something).

    Parameters
    ----------
    links : (c,) int
        Hand link of each contact.
    positions, normals : (c, 3) float
        Contact points and unit normals *out of* the object (ODE's convention here).
    finger_of_link : (L,) int
        Digit of each link (palm = 0).
    center : (3,) float, optional
        Torque origin, the object's centre of mass (default: the contacts' centroid).
    torque_scale : float, optional
        Object size ρ in metres (torques are divided by it so ε does not depend on scale);
        default: the largest distance of a contact from ``center``, at least 5 cm.
    friction : float
        Coulomb μ of skin on the object.
    torsion_radius : float
        Radius a of the pad's contact disc, metres (a fingertip pressed a few millimetres in).
    cone_edges : int
    per_link : int
        At most this many contacts per link enter the closure test (farthest-point subset): a
        palm flat on a face gives dozens of 4 mm voxels that add nothing to closure.
    metric : bool
        Also compute ε and the volume (one 6-D hull: tenths of a second). Without it only
        force closure is decided (a linear programme: about a millisecond), and ε = volume = 0.
    metric_contacts : int
        Contacts (farthest-point subset, spread over the digits) whose hull gives ε and the
        volume: the hull's cost grows steeply with its points in 6-D. If that subset is not force
        closure the whole set's hull is used.

    Returns
    -------
    HoldQuality
    """
    links = np.asarray(links, dtype=np.int64)
    if len(links) < 2:
        return HoldQuality(False, 0.0, 0.0, len(links), len(np.unique(finger_of_link[links])))
    positions = np.asarray(positions, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    digit = finger_of_link[links]
    n_digits = int(np.unique(digit).size)
    if n_digits < 2 or not np.any(digit >= 2):  # digits: 0 palm, 1 thumb, 2.. fingers
        return HoldQuality(False, 0.0, 0.0, len(links), n_digits)
    keep = np.concatenate([np.flatnonzero(links == li)[_spread_subset(positions[links == li],
                                                                         per_link)]
                           for li in np.unique(links)])
    p, n = positions[keep], normals[keep]
    c = p.mean(axis=0) if center is None else np.asarray(center, dtype=np.float64)
    rho = (max(float(np.max(np.linalg.norm(p - c, axis=1))), 0.05) if torque_scale is None
           else float(torque_scale))
    W = _soft_finger_wrenches(p, n, c, rho, friction, torsion_radius, cone_edges)
    closure = _force_closure_lp(W)
    if not (closure and metric):
        return HoldQuality(closure, 0.0, 0.0, len(keep), n_digits)
    from partgrasp._core import grasp as _grasp

    # The metric's subset: one contact of each touching link first (farthest-point from the
    # centroid order), then farthest-point fill.
    sub = _spread_subset(p, min(metric_contacts, len(p)))
    q = _grasp.wrench_hull_quality(_soft_finger_wrenches(p[sub], n[sub], c, rho, friction,
                                                         torsion_radius, cone_edges))
    if not q.force_closure:
        q = _grasp.wrench_hull_quality(W)
    return HoldQuality(True, float(q.epsilon), float(q.volume), len(keep), n_digits)


def contacts_hold(links: np.ndarray, positions: np.ndarray, normals: np.ndarray,
                  finger_of_link: np.ndarray, friction: float = 0.8, **kwargs: Any) -> bool:
    """Whether a contact set on one object is in 6-D force closure (:func:`hold_quality`).

    Parameters
    ----------
    links : (c,) int
    positions, normals : (c, 3) float
        Normals out of the object.
    finger_of_link : (L,) int
    friction : float
    **kwargs
        The other parameters of :func:`hold_quality` (``center``, ``torque_scale``, ...).
    """
    return hold_quality(links, positions, normals, finger_of_link, friction=friction,
                        **kwargs).force_closure


class Replayer:
    """Feeds stream samples through a live scene one at a time (used by :func:`replay` and by the
    synthetic demonstrator, which watches the scene while it acts).

    Parameters
    ----------
    scene : DemoScene
    hand : HandModel, optional
    options : ReplayOptions, optional
    """

    def __init__(self, scene: DemoScene, hand: HandModel | None = None,
                 options: ReplayOptions | None = None) -> None:
        self.hand = hand or HandModel()
        self.options = options or ReplayOptions()
        self.live: LiveScene = scene.build(self.hand)
        self.scene = scene
        self.world = self.live.world
        self.finger_of_link = self.hand.finger_of_link()
        self._flex_cols = _flexion_columns()
        self.grasps: list[GraspEvent] = []
        self.frames: list[dict[str, Any]] = []
        self.initial_poses = self.live.poses()
        self.held: int = -1
        self._hold_run = np.zeros(len(scene.objects), dtype=np.int64)
        self._fail_run = 0
        self._onset_flexion = 0.0
        self._armed = True
        self._pending: GraspEvent | None = None  # released, not yet at rest
        self._rest_run = 0
        self._last_t: float | None = None
        self.n_samples = 0
        self.last_contacts: dict[str, np.ndarray] = {}
        self._quality_now: dict[int, HoldQuality] = {}
        # Torque origin and size of each object for the wrench-space test (object frame).
        self._com_O = [np.array(self.world.center_of_mass(i)) for i in range(len(scene.objects))]
        self._rho = [max(float(np.max(np.linalg.norm(o.vertices - c, axis=1))), 0.02)
                     for o, c in zip(scene.objects, self._com_O)]

    def quality(self, obj: int, links: np.ndarray, pos: np.ndarray,
                nrm: np.ndarray, metric: bool | None = None) -> HoldQuality:
        """The wrench-space hold test of contacts (world frame) on object ``obj``; ε and the
        volume only with ``metric`` (default: when ``onset_epsilon`` needs them)."""
        X_WO = np.array(self.world.object_pose(obj))
        center = X_WO[:3, :3] @ self._com_O[obj] + X_WO[:3, 3]
        o = self.options
        if metric is None:
            metric = o.onset_epsilon > 0
        return hold_quality(links, pos, nrm, self.finger_of_link, center, self._rho[obj],
                            o.friction, o.torsion_radius, o.cone_edges, metric=metric)

    # -- one sample --------------------------------------------------------------------------
    def feed(self, t: float, joints: np.ndarray, X_WT: np.ndarray,
             X_WL: np.ndarray | None = None) -> None:
        """Advance to sample time ``t`` with the hand at ``joints``, ``X_WT``."""
        dt = 0.01 if self._last_t is None else t - self._last_t
        if not dt > 0:
            raise InvalidInputError(f"replay: sample times must increase (t={t} after {self._last_t})")
        self._last_t = t
        if X_WL is None:
            X_WL = self.hand.link_poses(joints, X_WT)
        w = self.world
        w.set_hand_poses(X_WL, dt)
        w.step(dt, self.options.substeps)
        c = w.hand_contacts()
        self.last_contacts = c
        i = self.n_samples
        self.n_samples += 1
        flexion = float(np.mean(joints[self._flex_cols]))
        if self.held < 0:
            self._watch_settle(i)
            self._try_onset(i, t, c, flexion)
        else:
            self._try_release(i, t, c, flexion)
        if self.options.record_every and i % self.options.record_every == 0:
            self.frames.append({"t": t, "X_WL": np.array(X_WL), "poses": self.live.poses(),
                                "held": self.held})

    def _object_contacts(self, c: dict[str, np.ndarray], obj: int):
        m = c["object"] == obj
        return dedupe_contacts(c["link"][m], c["position"][m], c["normal"][m])

    def _try_onset(self, i: int, t: float, c: dict[str, np.ndarray], flexion: float) -> None:
        touched = np.unique(c["object"]) if len(c["object"]) else np.zeros(0, dtype=np.int64)
        hold_now = np.zeros(len(self.scene.objects), dtype=bool)
        # After a release the hand must open before it can grasp again: a hand still half
        # closed as it withdraws does not re-grasp what it just let go.
        if flexion < self.options.min_flexion:
            self._armed = True
        self._quality_now = {}
        if self._armed and flexion >= self.options.min_flexion:
            for obj in touched:
                links, pos, nrm = self._object_contacts(c, int(obj))
                # Cheap necessary condition first: two digits (or a digit and the palm).
                if np.unique(self.finger_of_link[links]).size < 2:
                    continue
                q = self.quality(int(obj), links, pos, nrm)
                self._quality_now[int(obj)] = q
                hold_now[obj] = q.force_closure and q.epsilon >= self.options.onset_epsilon
        self._hold_run = np.where(hold_now, self._hold_run + 1, 0)
        ready = np.flatnonzero(self._hold_run >= self.options.onset_samples)
        if ready.size == 0:
            return
        # Several objects held at once cannot happen with one hand in practice; take the one with
        # most contacts.
        counts = [np.count_nonzero(c["object"] == o) for o in ready]
        obj = int(ready[int(np.argmax(counts))])
        self._finish_pending(settled=False)
        links, pos, nrm = self._object_contacts(c, obj)
        X_WO = np.array(self.world.object_pose(obj))
        X_OW = np.linalg.inv(X_WO)
        pos_O = pos @ X_OW[:3, :3].T + X_OW[:3, 3]
        nrm_O = nrm @ X_OW[:3, :3].T
        so = self.scene.objects[obj]
        vote = so.sampler.vote(pos_O)
        self.world.attach(obj, self.live.links[0])
        self._onset_flexion = flexion
        self.held = obj
        self._fail_run = 0
        self._hold_run[:] = 0
        quality = self._quality_now[obj]
        if quality.volume == 0:
            # ε and the volume of the grasp that began (one hull per grasp).
            quality = self.quality(obj, links, pos, nrm, metric=True)
        self.grasps.append(GraspEvent(so.name, i, t, links, pos_O, nrm_O, vote, X_WO, quality))

    def _try_release(self, i: int, t: float, c: dict[str, np.ndarray], flexion: float) -> None:
        # Deduplication never empties a contact set, so "touching" needs no voxel keys.
        touching = bool(np.any(c["object"] == self.held))
        # The grasp ends when the hand opens (paper §IV-A), whatever the contacts still do: the
        # links push nothing, so fingers left resting in a cup's handle as the hand opens must
        # not keep it held, and contacts flickering under tremor with the hand still closed do
        # not drop it. The onset needed force closure with ε >= onset_epsilon over
        # onset_samples; the end needs the fingers extended by open_by over release_samples.
        opening = flexion < self._onset_flexion - self.options.open_by
        if touching and not opening:
            self._fail_run = 0
            return
        self._fail_run += 1
        if self._fail_run < self.options.release_samples:
            return
        self.world.detach(self.held)
        self._armed = False
        g = self.grasps[-1]
        g.end, g.t_end = i, t
        self._pending = g
        self._rest_run = 0
        self.held = -1

    def _watch_settle(self, i: int) -> None:
        g = self._pending
        if g is None:
            return
        obj = self.scene.index[g.object]
        v = np.linalg.norm(self.world.linear_velocity(obj))
        w = np.linalg.norm(self.world.angular_velocity(obj))
        at_rest = v < self.options.settle_speed and w < 10 * self.options.settle_speed
        self._rest_run = self._rest_run + 1 if at_rest else 0
        if self._rest_run >= self.options.settle_samples:
            self._finish_pending(settled=True)

    def _finish_pending(self, settled: bool) -> None:
        if self._pending is None:
            return
        self._pending.rest_poses = self.live.poses()
        self._pending.settled = settled
        self._pending = None

    @property
    def at_rest(self) -> bool:
        """Nothing held and the last released object has settled."""
        return self.held < 0 and self._pending is None

    def finish(self, wall_seconds: float = 0.0) -> ReplayResult:
        """Let the world settle for ``final_settle`` seconds and return what was seen."""
        dt = 0.01
        steps = int(round(self.options.final_settle / dt))
        for _ in range(steps):
            self.world.step(dt, self.options.substeps)
            if self.held < 0:
                self._watch_settle(self.n_samples)
        self._finish_pending(settled=False)
        duration = (self._last_t or 0.0) + steps * dt
        return ReplayResult(self.scene, self.grasps, self.initial_poses, self.live.poses(),
                            self.frames, wall_seconds, duration)


def _flexion_columns() -> np.ndarray:
    from partgrasp.demo.hand_model import J

    return np.array([J[f"{f}_{j}"] for f in ("index", "middle", "ring", "pinky")
                     for j in ("mcp", "pip")])


def replay(stream: DemoStream, scene: DemoScene, options: ReplayOptions | None = None,
           hand: HandModel | None = None,
           progress: Callable[[int, int], None] | bool | None = None) -> ReplayResult:
    """Replay a demonstration through a fresh ODE world of ``scene``.

    Parameters
    ----------
    stream : DemoStream
    scene : DemoScene
        Must be the scene the demonstration was made in (the same objects and initial poses).
    options : ReplayOptions, optional
    hand : HandModel, optional
    progress : callable or bool, optional
        ``progress(done, total)`` every 100 samples, or True for a bar on stderr.

    Returns
    -------
    ReplayResult
    """
    start = time.perf_counter()
    r = Replayer(scene, hand, options)
    X_WL = r.hand.link_poses(stream.joints, stream.X_WT)
    n = len(stream)
    report = _stderr_bar if progress is True else (progress or None)
    for i in range(n):
        r.feed(float(stream.t[i]), stream.joints[i], stream.X_WT[i], X_WL[i])
        if report and (i % 100 == 0 or i == n - 1):
            report(i + 1, n)
    if progress is True:
        sys.stderr.write("\n")
    return _finish_timed(r, start)


def _finish_timed(r: Replayer, start: float) -> ReplayResult:
    res = r.finish()
    res.wall_seconds = time.perf_counter() - start
    return res


def _stderr_bar(done: int, total: int) -> None:
    width = 30
    k = int(width * done / max(total, 1))
    sys.stderr.write(f"\rreplay [{'#' * k}{'.' * (width - k)}] {done}/{total}")
    sys.stderr.flush()
