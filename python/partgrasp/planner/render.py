"""Pictures of planned motions: frames of the WAM, its hand and the objects (paper Figs. 5-7,
bottom rows), drawn headless with matplotlib from one fixed camera.

The robot is drawn from the same collision shapes the planner checks, so a picture shows what
was actually planned against.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp import _core
from partgrasp._io import atomic_write_bytes
from partgrasp.planner.manipulation import PlanResult
from partgrasp.planner.scene import Scene

__all__ = ["frames", "render_frames", "render_strip"]

_pl = _core.planning
_KIND = _core.collision.Shape.Kind


def _shape_mesh(shape: Any) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    r, length = float(shape.size[0]), float(shape.size[1])
    if shape.kind == _KIND.box:
        m = trimesh.creation.box(extents=np.asarray(shape.size))
    elif shape.kind == _KIND.sphere:
        m = trimesh.creation.icosphere(subdivisions=1, radius=r)
    elif shape.kind == _KIND.capsule:
        m = trimesh.creation.capsule(height=length, radius=r, count=[10, 6])
    else:
        m = trimesh.creation.cylinder(radius=r, height=length, sections=12)
    X = np.asarray(shape.X_LS)
    return np.asarray(m.vertices) @ X[:3, :3].T + X[:3, 3], np.asarray(m.faces)


def frames(scene: Scene, result: PlanResult, per_segment: int = 2) -> list[dict[str, Any]]:
    """The plan as a list of states {q, hand, poses, label, primitive}: the start, then
    ``per_segment`` evenly spaced states of every segment's path."""
    arm = _pl.WamArm(scene.X_WB)
    poses = {n: o.X_WO.copy() for n, o in scene.objects.items()}
    q0 = np.asarray(scene.start, dtype=np.float64)
    out = [
        {"q": q0, "hand": np.asarray(scene.start_hand), "poses": dict(poses), "label": "start", "primitive": "start"}
    ]
    for step in result.steps:
        X_HO = None
        for seg in step.segments:
            path = np.asarray(seg.path)
            if seg.attached is not None and X_HO is None:
                X_HO = np.linalg.inv(np.asarray(arm.fk(path[0]))) @ poses[step.action.object]
            n = max(1, per_segment if len(path) > 1 else 1)
            # Arc-length sampling in joint space, so long segments get their states spread.
            d = (
                np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
                if len(path) > 1
                else np.zeros(1)
            )
            for s in np.linspace(0.0, 1.0, n + 1)[1:]:
                t = s * d[-1]
                k = int(np.searchsorted(d, t, side="right") - 1) if d[-1] > 0 else len(path) - 1
                k = min(max(k, 0), len(path) - 1)
                q = (
                    path[k]
                    if k + 1 >= len(path)
                    else path[k]
                    + (path[k + 1] - path[k]) * ((t - d[k]) / max(d[k + 1] - d[k], 1e-12))
                )
                if seg.attached is not None:
                    poses[step.action.object] = np.asarray(arm.fk(q)) @ X_HO
                hand = seg.hand if seg.hand_end is None else seg.hand_end
                out.append(
                    {
                        "q": q,
                        "hand": np.asarray(hand),
                        "poses": dict(poses),
                        "label": step.label,
                        "primitive": seg.primitive,
                    }
                )
        poses[step.action.object] = step.X_WO_goal.copy()
    return out


def _draw_state(
    ax: Any,
    scene: Scene,
    state: dict[str, Any],
    R: np.ndarray,
    limits: tuple[np.ndarray, np.ndarray],
) -> None:
    from matplotlib.collections import PolyCollection

    from partgrasp.viz import part_colors

    arm = _pl.WamArm(scene.X_WB)
    tris, cols = [], []
    for i, (name, obj) in enumerate(scene.objects.items()):
        V = obj.world_vertices(state["poses"][name])
        tris.append(V[obj.faces])
        cols.append(0.5 * part_colors(obj.face_parts) + 0.5 * part_colors([i])[0])
    for o in scene.obstacles:
        import trimesh

        m = trimesh.creation.box(extents=np.asarray(o.size))
        V = np.asarray(m.vertices) @ o.X_WO[:3, :3].T + o.X_WO[:3, 3]
        tris.append(V[np.asarray(m.faces)])
        cols.append(np.tile([0.55, 0.45, 0.35], (len(m.faces), 1)))
    frames_W = arm.link_frames(state["q"])
    shapes = _pl.wam_link_shapes()
    link_poses = [np.asarray(scene.X_WB)] + [np.asarray(X) for X in frames_W[1:]]
    for i, sh in enumerate(shapes):
        for s in sh:
            V, F = _shape_mesh(s)
            X = link_poses[i]
            tris.append((V @ X[:3, :3].T + X[:3, 3])[F])
            cols.append(np.tile([0.75, 0.75, 0.78], (len(F), 1)))
    for s in _pl.hand_shapes(state["hand"]):
        V, F = _shape_mesh(s)
        X = np.asarray(frames_W[7])
        tris.append((V @ X[:3, :3].T + X[:3, 3])[F])
        cols.append(np.tile([0.35, 0.35, 0.40], (len(F), 1)))
    T = np.concatenate(tris)
    C = np.concatenate(cols)
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    P = T @ R.T
    nc = n @ R.T
    visible = nc[:, 2] > 0
    light = np.array([-0.4, 0.5, 0.77])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip(nc @ light, 0.0, 1.0)
    order = np.argsort(P[:, :, 2].mean(axis=1))
    order = order[visible[order]]
    ax.add_collection(
        PolyCollection(
            P[order][:, :, :2],
            facecolors=np.clip(C[order] * shade[order, None], 0, 1),
            edgecolors="face",
            linewidths=0.2,
        )
    )
    lo, hi = limits
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"{state['label']}: {state['primitive']}", fontsize=8)


def _camera(
    scene: Scene, elev: float, azim: float
) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray]]:
    from partgrasp.viz import _view_rotation

    R = _view_rotation(elev, azim)
    pts = [np.asarray(scene.X_WB)[:3, 3] + [0, 0, 1.3]]
    for obj in scene.objects.values():
        pts.append(obj.world_vertices())
    for o in scene.obstacles:
        corners = np.array(
            [[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5) for sz in (-0.5, 0.5)]
        )
        pts.append((corners * np.asarray(o.size)) @ o.X_WO[:3, :3].T + o.X_WO[:3, 3])
    for g in scene.goals.values():
        if g.position is not None:
            pts.append(
                [
                    *np.array([[g.position[0], g.position[1], 0.0]]),
                    [0.15, 0.15, 0],
                    [-0.15, -0.15, 0],
                ]
            )
    pts.append(np.asarray(scene.X_WB)[:3, 3] + [[0.3, 0.3, 0], [-0.3, -0.3, 0]])
    P = np.vstack(pts) @ R.T
    lo, hi = P[:, :2].min(0), P[:, :2].max(0)
    pad = 0.08 * float(np.max(hi - lo))
    return R, (lo - pad, hi + pad)


def _save(fig: Any, path: str | os.PathLike[str], dpi: int) -> Path:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())


def render_strip(
    path: str | os.PathLike[str],
    scene: Scene,
    result: PlanResult,
    n_panels: int = 8,
    elev: float = 35.0,
    azim: float = -115.0,
    dpi: int = 110,
) -> Path:
    """One PNG with ``n_panels`` states of the plan side by side (two rows when many)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    states = frames(scene, result, per_segment=1)
    idx = np.unique(np.linspace(0, len(states) - 1, min(n_panels, len(states))).round().astype(int))
    cols = min(4, len(idx))
    rows = int(np.ceil(len(idx) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False)
    R, lim = _camera(scene, elev, azim)
    for ax, i in zip(axes.ravel(), idx, strict=False):
        _draw_state(ax, scene, states[i], R, lim)
    for ax in axes.ravel()[len(idx) :]:
        ax.axis("off")
    fig.suptitle(f"plan: {result.status}, sequence {' '.join(result.sequence)}", fontsize=9)
    fig.tight_layout()
    return _save(fig, path, dpi)


def render_frames(
    out_dir: str | os.PathLike[str],
    scene: Scene,
    result: PlanResult,
    per_segment: int = 3,
    elev: float = 35.0,
    azim: float = -115.0,
    dpi: int = 90,
) -> Sequence[Path]:
    """One PNG per state (``frame_0000.png`` ...): an animation's frames."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    R, lim = _camera(scene, elev, azim)
    written = []
    for k, st in enumerate(frames(scene, result, per_segment)):
        fig, ax = plt.subplots(figsize=(4.5, 4.0))
        _draw_state(ax, scene, st, R, lim)
        written.append(_save(fig, out / f"frame_{k:04d}.png", dpi))
    return written
