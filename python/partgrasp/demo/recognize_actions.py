"""Action recognition: each grasp–release segment of a replay becomes an augmented elementary
action t̃ = {t, k} (paper §IV-A).

The action is a pick-and-place; its relation comes from the object's resting pose after release,
measured on the meshes:

- ``inside X``: the object touches X and X surrounds the object's lowest point (at least 75% of
  16 horizontal rays from it hit X within 15 cm, and X lies below it) — the peg-in-hole case;
- ``on_top_of X``: it touches X and not the floor (X carries it);
- ``right_of X`` / ``left_of X``: it stands on the floor within 3 cm of X; right is +x, the
  demonstrator's right as they face +y;
- ``on_ground``: it stands on the floor, away from everything.

``turned`` is true when the object's up axis tilted by more than 60° between the grasp and its
rest: turned over or onto its side (a horse put upside down on its round back rolls onto its
side, and the person still turned it). For ``inside`` the hole dictates the orientation (a plier
stood on its jaws in a cup), so a peg-in-hole placement is never a turn.
The part is k* of eq. (1)–(2) over the grasp's onset contacts, named by its tag (the contacts and
the grasp's wrench-space ε and volume go into the action's evidence); its tag is also
its equivalence class (all legs of a table are one class) until the ontology supplies classes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from partgrasp.demo.actions import AugmentedAction
from partgrasp.demo.replay import GraspEvent, ReplayResult
from partgrasp.demo.scene import DemoScene, ray_hits

__all__ = ["TOUCH_DISTANCE", "TURNED_DEGREES", "recognize_actions", "relation_of", "tilt_degrees"]

TOUCH_DISTANCE = 0.005
"""Two resting objects touch when their surfaces are this close (m): ODE's contact layer and the
3 mm sampling of the surfaces stay inside it."""

FLOOR_DISTANCE = 0.004
"""An object stands on the floor when its lowest vertex is this close to z = 0 (m)."""

BESIDE_DISTANCE = 0.03
"""Objects on the floor closer than this (m) are placed beside each other."""

TURNED_DEGREES = 60.0
"""Tilt of the up axis above which an object counts as turned (on its side or upside down)."""


def tilt_degrees(X_a: np.ndarray, X_b: np.ndarray) -> float:
    """Angle in degrees between the object's +z axis in pose ``X_a`` and in ``X_b``."""
    c = float(np.clip(np.dot(X_a[:3, 2], X_b[:3, 2]), -1.0, 1.0))
    return float(np.degrees(np.arccos(c)))


def _surface_points(scene: DemoScene, name: str, X: np.ndarray) -> np.ndarray:
    p = scene[name].sampler.points
    return p @ X[:3, :3].T + X[:3, 3]


def relation_of(scene: DemoScene, name: str, poses: dict[str, np.ndarray]) -> tuple[str, str | None, dict]:
    """Relation of object ``name`` to the floor and the other objects at ``poses``.

    Returns
    -------
    relation : str
    target : str or None
    evidence : dict
        Distances and enclosure fractions that decided it.
    """
    obj = scene[name]
    X = poses[name]
    V = obj.world_vertices(X)
    min_z = float(V[:, 2].min())
    on_floor = min_z < FLOOR_DISTANCE
    pts = _surface_points(scene, name, X)
    dist: dict[str, float] = {}
    for other in scene.objects:
        if other.name == name:
            continue
        # Distances are rigid-invariant: query the other object's own k-d tree (built once per
        # object) with our samples moved into its frame, instead of a new tree per pose.
        X_o = poses[other.name]
        d = other.sampler.distance((pts - X_o[:3, 3]) @ X_o[:3, :3])
        dist[other.name] = float(d.min())
    evidence: dict = {"min_z": min_z, "distance": dist}
    touching = sorted((d, n) for n, d in dist.items() if d < TOUCH_DISTANCE)
    for _, other in touching:
        frac, below = _enclosure(scene, other, poses[other], V)
        evidence.setdefault("enclosure", {})[other] = frac
        if frac >= 0.75 and below:
            return "inside", other, evidence
    if touching and not on_floor:
        return "on_top_of", touching[0][1], evidence
    if not on_floor and dist:
        # Resting on something without touching within the tolerance cannot happen at rest;
        # take the nearest object as the support.
        nearest = min(dist, key=dist.get)
        return "on_top_of", nearest, evidence
    beside = sorted((d, n) for n, d in dist.items() if d < BESIDE_DISTANCE)
    if beside:
        other = beside[0][1]
        c_o = V.mean(axis=0)
        c_x = scene[other].world_vertices(poses[other]).mean(axis=0)
        return ("right_of" if c_o[0] > c_x[0] else "left_of"), other, evidence
    return "on_ground", None, evidence


def _enclosure(scene: DemoScene, other: str, X_other: np.ndarray, V: np.ndarray) -> tuple[float, bool]:
    """Fraction of horizontal rays from the object's lowest point that hit ``other``, and
    whether ``other`` lies below that point."""
    o = scene[other]
    W = o.world_vertices(X_other)
    p = V[np.argmin(V[:, 2])] + np.array([0.0, 0.0, 0.003])
    a = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    hit = np.array([_first_hit(W, o.faces, p, np.array([np.cos(x), np.sin(x), 0.0])) < 0.15
                    for x in a])
    down = _first_hit(W, o.faces, p, np.array([0.0, 0.0, -1.0])) < np.inf
    return float(hit.mean()), bool(down)


def _first_hit(W: np.ndarray, F: np.ndarray, p: np.ndarray, d: np.ndarray) -> float:
    t = ray_hits(W, F, p, d)
    return float(t[0]) if len(t) else np.inf


def recognize_actions(result: ReplayResult, labels: Sequence[str] | None = None) -> list[AugmentedAction]:
    """Turn every grasp–release segment of a replay into an :class:`AugmentedAction`.

    Parameters
    ----------
    result : ReplayResult
    labels : sequence of str, optional
        Display labels of the actions in order (``["A1", "B1", "C1"]``).

    Returns
    -------
    list of AugmentedAction
        One per grasp that was released, in demonstration order. A grasp still held when the
        stream ended is no action (nothing was placed).
    """
    scene = result.scene
    actions = []
    released = [g for g in result.grasps if g.end >= 0]
    for i, g in enumerate(released):
        actions.append(_action(scene, g, None if labels is None or i >= len(labels) else labels[i]))
    return actions


def _action(scene: DemoScene, g: GraspEvent, label: str | None) -> AugmentedAction:
    obj = scene[g.object]
    poses = g.rest_poses
    relation, target, evidence = relation_of(scene, g.object, poses)
    tilt = tilt_degrees(g.X_WO_start, poses[g.object])
    k = g.part
    evidence.update({
        "votes": {obj.part_name(p): int(n) for p, n in g.vote.votes.items()},
        "vote_share": g.vote.share,
        "n_contacts": int(len(g.links)),
        # The grasp's onset contacts (object frame, mm-rounded metres) and its wrench-space
        # metrics, so an actions file shows why the grasp began.
        "grasp_quality": {"force_closure": g.quality.force_closure,
                          "epsilon": round(g.quality.epsilon, 6),
                          "volume": float(f"{g.quality.volume:.6g}")},
        "contacts": {"links": [int(v) for v in g.links],
                     "points_O": np.round(g.contacts_O, 4).tolist(),
                     "normals_O": np.round(g.normals_O, 3).tolist()},
        "tilt_degrees": tilt,
        "t_grasp": g.t_start,
        "t_release": g.t_end,
        "settled": g.settled,
    })
    return AugmentedAction(
        object=g.object, part=obj.part_name(k), part_class=obj.part_tags[k], relation=relation,
        target=target, turned=bool(tilt > TURNED_DEGREES and relation != "inside"), label=label,
        evidence=evidence)
