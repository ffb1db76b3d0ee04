"""The synthetic demonstrator: a task script in, glove + tracker streams out (paper §IV-A).

It plays a person wearing the glove in the virtual environment. For every step of the script it
looks at where the objects are *now* (it drives a live replay of its own stream, so earlier steps'
outcomes are what it sees), then:

1. **reach** towards the part with a minimum-jerk profile (Flash & Hogan 1985) whose duration grows
   with distance, while the fingers **preshape** (slightly flexed, thumb abducted);
2. **approach** the last few centimetres along the palm normal;
3. **close** each digit until it touches the object, the way a hand wraps: when a phalanx meets the
   object its joints stop and the distal ones go on (the same breakaway rule as a Barrett finger);
   then each digit squeezes a little more, by a random amount, and now and then one finger stops
   short — imperfect contacts;
4. **carry**: lift clear of every object, turn the object over if the step says so, move above
   the goal, lower;
5. **place** a few millimetres above the support and **release** (open the hand), letting physics
   drop it the rest of the way;
6. **withdraw** the hand, and wait for the scene to settle.

The grasp is planned from the part's geometry alone: its centroid, principal axis and
cross-section (a bar, a leg and a slab's edge are wrapped alike). Wrist tremor, joint noise and the
durations are random from one seed, so a seed reproduces a demonstration exactly.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from partgrasp._core import physics as _physics
from partgrasp.demo.hand_model import FINGERS, J, HandModel
from partgrasp.demo.replay import ReplayOptions, Replayer, dedupe_contacts
from partgrasp.demo.scene import DemoScene, ray_hits
from partgrasp.demo.stream import N_HAND_JOINTS, DemoStream
from partgrasp.demo.task_script import TaskScript, TaskStep
from partgrasp.errors import InvalidInputError, PartgraspError

__all__ = ["SynthOptions", "Synthesizer", "synthesize"]


@dataclass(frozen=True)
class SynthOptions:
    """How the synthetic person moves.

    Attributes
    ----------
    seed : int
        Seeds every random choice (noise, durations, imperfect contacts).
    rate : float
        Sample rate, Hz (the CyberGlove's 100 Hz streaming mode).
    tremor : float
        Standard deviation of the wrist's position noise, metres (physiological tremor plus
        tracker noise: about a millimetre).
    tremor_angle : float
        Standard deviation of the wrist's orientation noise, radians.
    joint_noise : float
        Standard deviation of the glove's joint noise, radians (sensor noise after calibration).
    timing_jitter : float
        Relative spread of every movement's duration.
    squeeze : (2,) float
        Range of the extra flexion after contact, radians.
    short_finger_rate : float
        Probability that a finger (not the thumb or index) stops short of the object.
    """

    seed: int = 0
    rate: float = 100.0
    tremor: float = 0.001
    tremor_angle: float = 0.006
    joint_noise: float = 0.015
    timing_jitter: float = 0.15
    squeeze: tuple[float, float] = (0.08, 0.22)
    short_finger_rate: float = 0.15

    def __post_init__(self) -> None:
        if not 20 <= self.rate <= 1000:
            raise InvalidInputError(f"SynthOptions.rate must be in [20, 1000] Hz, got {self.rate}")
        for name in ("tremor", "tremor_angle", "joint_noise", "timing_jitter", "short_finger_rate"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise InvalidInputError(f"SynthOptions.{name} must be >= 0, got {v}")
        if not 0 <= self.squeeze[0] <= self.squeeze[1]:
            raise InvalidInputError(f"SynthOptions.squeeze must be an increasing range, got {self.squeeze}")


# Hand-frame position of the grasped bar's axis: just beyond the MCP line (z = 9 cm), so the
# proximal phalanges close on it and the distal ones wrap around it.
_GRASP_Z = 0.092
_PRESHAPE = {"thumb_rotation": 0.55, "thumb_abduction": 0.25, "thumb_mcp": 0.05, "thumb_ip": 0.05,
             "middle_index_abduction": 0.12, "ring_middle_abduction": 0.08,
             "pinky_ring_abduction": 0.1, "palm_arch": 0.1}
for _f in ("index", "middle", "ring", "pinky"):
    _PRESHAPE.update({f"{_f}_mcp": 0.15, f"{_f}_pip": 0.12, f"{_f}_dip": 0.05})
# Per-digit closing: joint name → full-closure increment over the preshape.
_CLOSE = {f: {f"{f}_mcp": 1.45, f"{f}_pip": 1.6, f"{f}_dip": 1.1} for f in ("index", "middle", "ring", "pinky")}
_CLOSE["thumb"] = {"thumb_rotation": 0.55, "thumb_mcp": 0.9, "thumb_ip": 1.0}
# Joint of each link in closing order (breakaway: a touching link freezes itself and its
# proximal joints).
_LINK_JOINT = {f"{f}_{k}": f"{f}_{j}" for f in ("index", "middle", "ring", "pinky")
               for k, j in enumerate(("mcp", "pip", "dip"))}
_LINK_JOINT.update({"thumb_0": "thumb_rotation", "thumb_1": "thumb_mcp", "thumb_2": "thumb_ip"})


_MCP_X = {"index": 0.027, "middle": 0.009, "ring": -0.009, "pinky": -0.027}


def _min_jerk(n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n + 1)[1:]
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def _pca(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    c = points.mean(axis=0)
    w, v = np.linalg.eigh(np.cov((points - c).T))
    order = np.argsort(w)[::-1]
    return c, w[order], v[:, order].T  # rows: principal axes, largest first


class Synthesizer:
    """Generates a demonstration of a task script while watching it in a live scene.

    Parameters
    ----------
    script : TaskScript
    options : SynthOptions, optional
    scene : DemoScene, optional
        Defaults to the script's scene.
    replay_options : ReplayOptions, optional
    """

    def __init__(self, script: TaskScript, options: SynthOptions | None = None,
                 scene: DemoScene | None = None, replay_options: ReplayOptions | None = None) -> None:
        self.script = script
        self.options = options or SynthOptions()
        self.scene = scene or DemoScene.from_script(script)
        self.hand = HandModel()
        self.replayer = Replayer(self.scene, self.hand, replay_options)
        self.rng = np.random.default_rng(self.options.seed)
        self.dt = 1.0 / self.options.rate
        self.t: list[float] = []
        self.q_log: list[np.ndarray] = []
        self.X_log: list[np.ndarray] = []
        self.q = np.zeros(N_HAND_JOINTS)
        for name, v in _PRESHAPE.items():
            self.q[J[name]] = 0.5 * v
        # Home: above the near edge of the table-top scene, palm down, fingers forward (+y).
        self.X = np.eye(4)
        self.X[:3, :3] = np.column_stack([[-1, 0, 0], [0, 0, 1], [0, 1, 0]])
        self.X[:3, 3] = (0.0, -0.40, 0.32)
        self._noise = np.zeros(6 + N_HAND_JOINTS)
        self._probes: dict[str, _physics.Scene] = {}
        self.step_log: list[dict] = []
        self._grasp_shift = 0.0
        self._no_wrap = False

    # -- sample emission ---------------------------------------------------------------------
    def _emit(self, q: np.ndarray, X: np.ndarray) -> None:
        # Tremor and sensor noise as AR(1) processes with a 0.15 s time constant: physiological
        # tremor and glove noise are band-limited, not white.
        a = math.exp(-self.dt / 0.15)
        o = self.options
        sigma = np.concatenate([np.full(3, o.tremor), np.full(3, o.tremor_angle),
                                np.full(N_HAND_JOINTS, o.joint_noise)])
        self._noise = a * self._noise + math.sqrt(1 - a * a) * sigma * self.rng.standard_normal(sigma.size)
        Xn = X.copy()
        Xn[:3, 3] += self._noise[:3]
        Xn[:3, :3] = Rotation.from_rotvec(self._noise[3:6]).as_matrix() @ X[:3, :3]
        qn = q + self._noise[6:]
        t = len(self.t) * self.dt
        self.t.append(t)
        self.q_log.append(qn)
        self.X_log.append(Xn)
        self.replayer.feed(t, qn, Xn)

    def _duration(self, base: float) -> float:
        return base * (1.0 + self.options.timing_jitter * self.rng.uniform(-1.0, 1.0))

    def _move(self, X_to: np.ndarray | None, q_to: np.ndarray | None, seconds: float) -> None:
        """Minimum-jerk move of the wrist (slerp for the rotation) and joints."""
        X0, q0 = self.X.copy(), self.q.copy()
        X1 = X0 if X_to is None else X_to
        q1 = q0 if q_to is None else q_to
        n = max(2, int(round(self._duration(seconds) / self.dt)))
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([X0[:3, :3], X1[:3, :3]])))
        for s in _min_jerk(n):
            X = np.eye(4)
            X[:3, :3] = slerp([s]).as_matrix()[0]
            X[:3, 3] = (1 - s) * X0[:3, 3] + s * X1[:3, 3]
            self._emit(q0 + s * (q1 - q0), X)
        self.X, self.q = X1.copy(), q1.copy()

    def _hold(self, seconds: float) -> None:
        for _ in range(max(1, int(round(seconds / self.dt)))):
            self._emit(self.q, self.X)

    # -- perception of the scene -------------------------------------------------------------
    def _pose(self, name: str) -> np.ndarray:
        return np.array(self.replayer.world.object_pose(self.scene.index[name]))

    def _probe(self, name: str) -> _physics.Scene:
        if name not in self._probes:
            opt = _physics.SceneOptions()
            opt.floor = False
            s = _physics.Scene(opt)
            o = self.scene[name]
            s.add_object(o.name, o.vertices, o.faces, o.density, np.eye(4))
            self.hand.add_to_scene(s)
            self._probes[name] = s
        return self._probes[name]

    # -- grasp planning ----------------------------------------------------------------------
    def _plan_grasp(self, step: TaskStep) -> tuple[np.ndarray, int, dict]:
        """Wrist pose that puts the chosen part's bar between palm and fingers."""
        obj = self.scene[step.object]
        X_WO = self._pose(step.object)
        V = obj.world_vertices(X_WO)
        ks = obj.parts_with_tag(step.part)
        if not ks:
            raise InvalidInputError(
                f"step {step.label or step.object}: field 'part': {step.object!r} has no part "
                f"{step.part!r}; its parts are {sorted(set(obj.part_tags))}")
        # Of equivalent parts (four legs), take the one whose grasp brushes least of the rest of
        # the object (a horse's front leg, not the hind leg under its tail), then the nearest.
        hand_pos = self.X[:3, 3]
        plans = []
        for k in ks:
            X, _, info = self._plan_part(obj, V, k)
            c = V[np.unique(obj.faces[obj.face_parts == k])].mean(axis=0)
            plans.append((self._clutter(obj, V, k, X), float(np.linalg.norm(c - hand_pos)), k))
        plans.sort()
        k = plans[0][2]
        X, k, info = self._plan_part(obj, V, k)
        info["clutter"] = plans[0][0]
        return X, k, info

    def _clutter(self, obj, V: np.ndarray, k: int, X: np.ndarray) -> int:
        """Vertices of the object's other parts inside the palm or the thumb's sweep at X."""
        rest = V[np.unique(obj.faces[obj.face_parts != k])]
        local = (rest - X[:3, 3]) @ X[:3, :3]
        s = self.hand.scale
        boxes = ((np.array([-0.044, -0.016, -0.004]), np.array([0.044, 0.016, 0.094])),
                 (np.array([0.0, -0.07, 0.0]), np.array([0.10, 0.0, 0.11])))
        return int(sum(np.count_nonzero(np.all((local > s * lo) & (local < s * hi), axis=1))
                       for lo, hi in boxes))

    def _plan_part(self, obj, V: np.ndarray, k: int) -> tuple[np.ndarray, int, dict]:
        P = V[np.unique(obj.faces[obj.face_parts == k])]
        c, var, axes = _pca(P)
        centre = V.mean(axis=0)
        u_out = c - centre
        ext = np.sqrt(np.maximum(var, 0.0))
        a = axes[0]
        # A slab (third extent much smaller than the second) is grasped by its edge farthest out
        # from the object: its axis is the in-plane axis least aligned with the way out.
        if ext[2] < 0.4 * ext[1]:
            e1, e2 = axes[0], axes[1]
            a = e1 if abs(np.dot(e1, u_out)) < abs(np.dot(e2, u_out)) else e2
        # Approach direction n ⟂ a: out from the object, and from above rather than below.
        ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        b1 = np.cross(a, ref)
        b1 /= np.linalg.norm(b1)
        b2 = np.cross(a, b1)
        u = u_out - np.dot(u_out, a) * a
        un = u / np.linalg.norm(u) if np.linalg.norm(u) > 0.01 else np.zeros(3)
        best_n, best_s = None, -np.inf
        for ang in np.linspace(0, 2 * np.pi, 24, endpoint=False):
            n = math.cos(ang) * b1 + math.sin(ang) * b2
            s = float(np.dot(n, un) + 0.6 * n[2] - (5.0 if n[2] < -0.3 else 0.0))
            if s > best_s:
                best_n, best_s = n, s
        n = best_n
        m = np.cross(a, n)
        # Cross-section of the part near its centroid: support along n and half-width along m.
        rel = P - c
        near = np.abs(rel @ a) < max(0.015, 0.3 * 2 * ext[0])
        rel = rel[near] if np.count_nonzero(near) > 10 else rel
        h_n = float(np.max(rel @ n))
        r_m = 0.5 * float(np.ptp(rel @ m))
        g = c + n * max(h_n - r_m, 0.0)
        # On a vertical bar the hand (8 cm wide along the bar) must fit between the floor and
        # whatever the bar carries (a horse's belly above its leg): slide the grasp down below
        # it, but keep the hand's lower edge off the floor.
        overhead = False
        if abs(a[2]) > 0.7:
            rest = V[np.unique(obj.faces[obj.face_parts != k])]
            above = rest[(np.linalg.norm(rest[:, :2] - g[:2], axis=1) < 0.06) & (rest[:, 2] > g[2])]
            z_top = float(above[:, 2].min()) if len(above) else np.inf
            overhead = z_top < g[2] + 0.06
            z_g = max(0.042, min(g[2], z_top - 0.045))
            g = g + a * (z_g - g[2]) / a[2]
        # Hand frame: x along the bar, y (back of the hand) along n, fingers z = x × y. The sign
        # of x puts the thumb up on a vertical bar, and fingers pointing away from the person.
        away = c - np.array([0.0, -0.5, c[2]])
        best_x, best_sc = None, -np.inf
        for x in (a, -a):
            z = np.cross(x, n)
            # Thumb up on a free-standing bar; thumb down under an overhang, where the thumb's
            # sweep would otherwise end in it.
            sc = float((-x[2] if overhead else x[2]) + 0.5 * np.dot(z, away / np.linalg.norm(away)))
            if sc > best_sc:
                best_x, best_sc = x, sc
        x = best_x
        z = np.cross(x, n)
        R = np.column_stack([x, n, z])
        # Palm face 2 mm into the part's surface so the palm registers contact.
        y_g = -(self.hand.palm_half_thickness + min(h_n, r_m) - 0.002)
        # A part shorter than the hand is wide is held by the fingers nearest the thumb: the
        # hand shifts so the index and middle fingers straddle its centre.
        half_len = 0.5 * float(np.ptp((P - c) @ a))
        self._grasp_shift = 0.018 if half_len < 0.035 else 0.0
        # A thin part close to the rest of the object (a cup's handle) leaves no room to wrap:
        # each digit stops at its first contact.
        self._no_wrap = half_len < 0.035 and r_m < 0.006
        X = np.eye(4)
        X[:3, :3] = R
        X[:3, 3] = g - R @ np.array([self._grasp_shift, y_g, _GRASP_Z])
        if self._no_wrap:
            # Straddle grip: fingers pointing down along the bar with the index and middle
            # finger on either side of it (how one hooks a small mug handle); the palm stays
            # above the part, clear of the object it is attached to.
            z_h = -a if a[2] > 0 else a
            y_h = n
            x_h = np.cross(y_h, z_h)
            R = np.column_stack([x_h, y_h, z_h])
            X[:3, :3] = R
            X[:3, 3] = g - R @ np.array([self._grasp_shift, -0.003, 0.13])
        return X, k, {"part": obj.part_name(k), "axis": a.tolist(), "approach": n.tolist(),
                      "radius": r_m, "half_length": half_len}

    def _close_on(self, name: str, X_grasp: np.ndarray, q_pre: np.ndarray,
                  span: float = np.inf) -> np.ndarray:
        """Close every digit until it touches ``name`` (breakaway), then squeeze imperfectly.

        Fingers whose knuckle lies beyond ``span`` (half the part's length, along the hand's x
        axis from the grasp centre) stay open: two fingers go through a cup's handle, not four.
        """
        if self._no_wrap:
            return self._straddle(q_pre)
        skip = set()
        for f in ("index", "middle", "ring", "pinky"):
            x_mcp = _MCP_X[f] * self.hand.scale - self._grasp_shift
            if abs(x_mcp) > span + 0.004:
                skip.update(_CLOSE[f])
            elif self._no_wrap:
                # Straddle grip: the fingers press sideways from the knuckles; bending the
                # middle and distal joints would curl them into the object behind the bar.
                skip.update(j for j in _CLOSE[f] if not j.endswith("_mcp"))
        if self._no_wrap:
            skip.update(_CLOSE["thumb"])
        probe = self._probe(name)
        probe.set_object_pose(0, self._pose(name))
        q = q_pre.copy()
        frozen: set[str] = set(skip)
        touched_digit: set[str] = set()
        n_steps = 40
        link_names = [link.name for link in self.hand.links]
        proximal = {f: next(iter(_CLOSE[f])) for f in FINGERS}
        for _it in range(n_steps):
            for f in FINGERS:
                lead = proximal[f]
                for jn, full in _CLOSE[f].items():
                    if jn in frozen:
                        continue
                    # The proximal joint leads; the distal ones curl at half speed until it is
                    # stopped, as a hand closing on a bar does.
                    rate = 1.0 if (jn == lead or lead in frozen) else 0.5
                    q[J[jn]] = min(q[J[jn]] + rate * full / n_steps * 1.5, q_pre[J[jn]] + full)
            probe.set_hand_poses(self.hand.link_poses(q, X_grasp), self.dt)
            c = probe.probe_hand_contacts()
            for li in np.unique(c["link"]):
                ln = link_names[int(li)]
                if ln == "palm":
                    continue
                f, kk = ln.rsplit("_", 1)
                touched_digit.add(f)
                # Breakaway for the proximal phalanx only: once a middle or distal phalanx
                # touches, the whole digit stops (a fingertip does not dig on past a thin bar
                # into whatever lies behind it).
                last = 3 if (int(kk) >= 1 or self._no_wrap) else 1
                for j in range(last):
                    frozen.add(_LINK_JOINT[f"{f}_{j}"])
        lo, hi = self.options.squeeze
        for f in FINGERS:
            if f not in touched_digit:
                continue
            if f in ("middle", "ring", "pinky") and self.rng.random() < self.options.short_finger_rate:
                extra = -0.25  # stops short: this finger's contacts are missing
            else:
                extra = self.rng.uniform(lo, hi)
            for jn in _CLOSE[f]:
                if jn in skip:
                    continue
                q[J[jn]] += extra * (0.5 if jn == "thumb_rotation" else 1.0)
        return q

    def _straddle(self, q_pre: np.ndarray) -> np.ndarray:
        """Index and middle finger straight on either side of a small bar, the unused little
        finger tucked into the palm (it would otherwise brush the object), with a random
        sideways squeeze of the two fingers."""
        q = q_pre.copy()
        for f in ("index", "middle", "ring"):
            for j in ("mcp", "pip", "dip"):
                q[J[f"{f}_{j}"]] = 0.0
        for jn, full in _CLOSE["pinky"].items():
            q[J[jn]] = full
        squeeze = self.rng.uniform(*self.options.squeeze)
        q[J["middle_index_abduction"]] = -0.5 * squeeze
        return q

    def _check_hold(self, name: str, X: np.ndarray, q: np.ndarray) -> bool:
        probe = self._probe(name)
        probe.set_object_pose(0, self._pose(name))
        probe.set_hand_poses(self.hand.link_poses(q, X), self.dt)
        c = probe.probe_hand_contacts()
        links, pos, nrm = dedupe_contacts(c["link"], c["position"], c["normal"])
        # The replay's own onset test (6-D force closure with the onset ε): the person squeezes
        # until the grasp would begin.
        q_hold = self.replayer.quality(self.scene.index[name], links, pos, nrm)
        return q_hold.force_closure and q_hold.epsilon >= self.replayer.options.onset_epsilon

    def sample_grasp(self, step: TaskStep) -> tuple[np.ndarray, np.ndarray, int]:
        """Plan and close one grasp on the object where it stands now, without acting it out.

        Returns
        -------
        contacts_O : (c, 3) float
            The hand's contacts in the object's frame (one per link and 4 mm voxel).
        links : (c,) int
            Link of each contact.
        part : int
            The part instance the grasp was planned on.
        """
        X, k, info = self._plan_grasp(step)
        q_pre = self.q.copy()
        for jn, v in _PRESHAPE.items():
            q_pre[J[jn]] = v
        q = self._close_on(step.object, X, q_pre, info["half_length"])
        probe = self._probe(step.object)
        X_WO = self._pose(step.object)
        probe.set_object_pose(0, X_WO)
        probe.set_hand_poses(self.hand.link_poses(q, X), self.dt)
        c = probe.probe_hand_contacts()
        links, pos, _ = dedupe_contacts(c["link"], c["position"], c["normal"])
        X_OW = np.linalg.inv(X_WO)
        return pos @ X_OW[:3, :3].T + X_OW[:3, 3], links, k

    # -- placement ---------------------------------------------------------------------------
    def _goal_pose(self, step: TaskStep, k: int) -> np.ndarray:
        obj = self.scene[step.object]
        X_now = self._pose(step.object)
        R_now = X_now[:3, :3]
        if step.turned:
            # Over about the world x axis: upside down, same heading.
            R_goal = np.diag([1.0, -1.0, -1.0]) @ R_now
        elif step.relation == "inside":
            # Stand it up so the grasped part is on top and the rest goes in first.
            # Its long axis goes vertical, the end away from the grasped part first.
            P = obj.vertices[np.unique(obj.faces[obj.face_parts == k])]
            d = obj.vertices.mean(axis=0) - P.mean(axis=0)
            _, _, axes = _pca(obj.vertices)
            e1 = axes[0] if np.dot(axes[0], d) > 0 else -axes[0]
            d_w = R_now @ e1
            R_goal = _rotation_between(d_w, np.array([0.0, 0.0, -1.0])) @ R_now
        else:
            R_goal = R_now
        Vr = obj.vertices @ R_goal.T
        if step.goal is not None:
            gx, gy = step.goal
        elif step.target is not None:
            tv = self.scene[step.target].world_vertices(self._pose(step.target))
            gx, gy = 0.5 * (tv[:, 0].min() + tv[:, 0].max()), 0.5 * (tv[:, 1].min() + tv[:, 1].max())
            if step.relation in ("right_of", "left_of"):
                half = 0.5 * (np.ptp(tv[:, 0]) + np.ptp(Vr[:, 0])) + 0.01
                gx += half if step.relation == "right_of" else -half
        else:
            gx, gy = X_now[0, 3], X_now[1, 3]
        z_support = 0.0
        if step.relation in ("on_top_of", "inside"):
            tgt = self.scene[step.target]
            t_hits = ray_hits(tgt.world_vertices(self._pose(step.target)), tgt.faces,
                              np.array([gx, gy, 2.0]), np.array([0.0, 0.0, -1.0]))
            if len(t_hits) == 0:
                raise PartgraspError(f"step {step.label}: no surface of {step.target!r} under the goal")
            locs = np.column_stack([np.full(len(t_hits), gx), np.full(len(t_hits), gy), 2.0 - t_hits])
            # The first surface met from above: a table's top, or the floor of a cup's cavity
            # (the ray enters through the opening).
            z_support = float(locs[:, 2].max())
        X = np.eye(4)
        X[:3, :3] = R_goal
        lo, hi = Vr.min(axis=0), Vr.max(axis=0)
        X[:3, 3] = (gx - 0.5 * (lo[0] + hi[0]), gy - 0.5 * (lo[1] + hi[1]), z_support + 0.008 - lo[2])
        return X

    # -- one step ----------------------------------------------------------------------------
    def do_step(self, step: TaskStep) -> None:
        name = step.object
        X_grasp, k, info = self._plan_grasp(step)
        q_pre = self.q.copy()
        for jn, v in _PRESHAPE.items():
            q_pre[J[jn]] = v
        q_pre[[J["wrist_pitch"], J["wrist_yaw"]]] = 0.0
        n = X_grasp[:3, 1]
        X_pre = X_grasp.copy()
        X_pre[:3, 3] += 0.07 * n + np.array([0.0, 0.0, 0.03])
        dist = float(np.linalg.norm(X_pre[:3, 3] - self.X[:3, 3]))
        # Reach: time grows with distance (Fitts-like), 0.7 s plus 1.4 s per metre.
        self._move(self._lift_clear(self.X, 0.0), q_pre, 0.3)
        self._move(X_pre, q_pre, 0.7 + 1.4 * dist)
        self._move(X_grasp, q_pre, 0.5)
        q_closed = self._close_on(name, X_grasp, q_pre, info["half_length"])
        if self._no_wrap:
            # The person feels for a firm straddle: slide the fingers a little deeper or
            # shallower and pinch harder until the bar is held.
            for depth, pinch in ((0.0, 0.0), (0.002, 0.1), (-0.002, 0.1), (0.004, 0.2), (-0.004, 0.2)):
                X_try = X_grasp.copy()
                X_try[:3, 3] += depth * X_grasp[:3, 1]
                q_try = q_closed.copy()
                q_try[J["middle_index_abduction"]] -= pinch
                if self._check_hold(name, X_try, q_try):
                    X_grasp, q_closed = X_try, q_try
                    break
            self._move(X_grasp, None, 0.2)
        if not self._check_hold(name, X_grasp, q_closed):
            # The person notices the loose grip and squeezes harder.
            for f in FINGERS:
                for jn in _CLOSE[f]:
                    q_closed[J[jn]] += 0.2
        self._move(None, q_closed, 0.6)
        self._hold(0.25)
        if self.replayer.held != self.scene.index[name]:
            raise PartgraspError(
                f"synthesizer: step {step.label or ''} could not grasp {name!r} by its "
                f"{step.part!r} (contacts did not hold)")
        X_WO_g = self._pose(name)
        X_OT = np.linalg.inv(X_WO_g) @ self.X
        X_goal_O = self._goal_pose(step, k)
        X_goal_T = X_goal_O @ X_OT
        # Carry height: the object's centre of mass above every other object by its own
        # bounding radius, so any turn in the air clears the scene.
        obj = self.scene[name]
        com = obj.vertices.mean(axis=0)
        radius = float(np.max(np.linalg.norm(obj.vertices - com, axis=1)))
        top = max((float(self.scene[o.name].world_vertices(self._pose(o.name))[:, 2].max())
                   for o in self.scene.objects if o.name != name), default=0.0)
        z_carry = top + radius + 0.03
        com_now = (X_WO_g @ np.append(com, 1.0))[:3]
        lift = self.X.copy()
        lift[:3, 3] += (0.0, 0.0, max(0.0, z_carry - com_now[2]))
        self._move(lift, None, 0.5 + 1.0 * (z_carry - com_now[2]))
        com_goal = (X_goal_O @ np.append(com, 1.0))[:3]
        above = X_goal_T.copy()
        above[:3, 3] += (0.0, 0.0, max(0.0, z_carry - com_goal[2]))
        carry = float(np.linalg.norm(above[:3, 3] - lift[:3, 3]))
        self._move(above, None, 0.8 + 1.4 * carry + (0.6 if step.turned else 0.0))
        self._move(X_goal_T, None, 0.4 + 1.0 * (above[2, 3] - X_goal_T[2, 3]))
        self._hold(0.2)
        # Release: open to the preshape and beyond.
        q_open = self.q.copy()
        for f in FINGERS:
            for jn in _CLOSE[f]:
                q_open[J[jn]] = 0.3 * _PRESHAPE.get(jn, 0.0)
        self._move(None, q_open, 0.45)
        self._hold(0.1)
        # Withdraw: back off along the back of the hand, then up.
        X_w = self.X.copy()
        X_w[:3, 3] += 0.06 * self.X[:3, 1]
        self._move(X_w, None, 0.35)
        X_up = X_w.copy()
        X_up[:3, 3] += (0.0, 0.0, 0.08)
        self._move(X_up, None, 0.4)
        waited = 0.0
        while not self.replayer.at_rest and waited < 3.0:
            self._hold(0.1)
            waited += 0.1
        self.step_log.append({"label": step.label, "object": name, **info})

    def _lift_clear(self, X: np.ndarray, dz: float) -> np.ndarray:
        Y = X.copy()
        Y[2, 3] += dz
        return Y

    def run(self, progress: Callable[[int, int], None] | bool | None = None) -> DemoStream:
        """Demonstrate every step; returns the stream."""
        self._hold(self._duration(0.5))
        n = len(self.script.steps)
        for i, step in enumerate(self.script.steps):
            self.do_step(step)
            if progress is True:
                sys.stderr.write(f"\rsynthesize: step {i + 1}/{n}")
                sys.stderr.flush()
            elif progress:
                progress(i + 1, n)
        # Back home.
        home = np.eye(4)
        home[:3, :3] = np.column_stack([[-1, 0, 0], [0, 0, 1], [0, 1, 0]])
        home[:3, 3] = (0.0, -0.40, 0.32)
        self._move(home, None, 1.0)
        if progress is True:
            sys.stderr.write("\n")
        return DemoStream(np.array(self.t), np.array(self.q_log), np.array(self.X_log), None, {
            "source": "synthetic", "task": self.script.to_dict(), "seed": self.options.seed,
            "rate": self.options.rate, "steps": self.step_log})


def _rotation_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Smallest rotation taking unit vector u to unit vector v."""
    u = u / np.linalg.norm(u)
    v = v / np.linalg.norm(v)
    axis = np.cross(u, v)
    s, c = np.linalg.norm(axis), float(np.dot(u, v))
    if s < 1e-9:
        if c > 0:
            return np.eye(3)
        perp = np.cross(u, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(u, [0.0, 1.0, 0.0])
        return Rotation.from_rotvec(np.pi * perp / np.linalg.norm(perp)).as_matrix()
    return Rotation.from_rotvec(axis / s * math.atan2(s, c)).as_matrix()


def synthesize(script: TaskScript, options: SynthOptions | None = None,
               progress: Callable[[int, int], None] | bool | None = None) -> DemoStream:
    """Turn a task script into a glove + tracker stream (see the module docstring).

    Parameters
    ----------
    script : TaskScript
    options : SynthOptions, optional
    progress : callable or bool, optional
        ``progress(step, n_steps)`` after each step, or True for a line on stderr.

    Returns
    -------
    DemoStream
        ``meta`` holds the task script, the seed and the grasp each step planned.

    Raises
    ------
    PartgraspError
        When the demonstrator cannot grasp a part (a script asking for the impossible).
    """
    return Synthesizer(script, options).run(progress)


