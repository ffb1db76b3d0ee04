"""Pictures of a replay: the virtual hand and the objects at chosen moments (the paper's Figs. 5
and 7, top rows), drawn with matplotlib (headless, Agg).

:func:`render_frames` draws a grid of frames into one PNG; :func:`render_replay` writes the key
moments of every action of a :class:`~partgrasp.demo.replay.ReplayResult` (approach, grasp with
its contacts, carry, release, rest) as one PNG each, and/or an animated GIF (Pillow) of the
whole replay subsampled in time, with the key moments held longer. The replay must have recorded
frames (``ReplayOptions(record_every=k)``; every 5th sample at 100 Hz is plenty).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp.demo.hand_model import HandModel
from partgrasp.demo.scene import DemoScene
from partgrasp.errors import InvalidInputError

__all__ = ["ReplayPictures", "draw_scene", "key_frames", "render_frames", "render_replay"]

_COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3")


def draw_scene(ax: Any, scene: DemoScene, poses: dict[str, np.ndarray],
               X_WL: np.ndarray | None = None, hand: HandModel | None = None,
               held: str | None = None, contacts: np.ndarray | None = None) -> None:
    """Draw objects (coloured by part), the hand's links and optional contact points on a 3-D
    matplotlib axis."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    for o in scene.objects:
        V = o.world_vertices(poses[o.name])
        tri = V[o.faces]
        colours = [_COLOURS[int(k) % len(_COLOURS)] for k in o.face_parts]
        pc = Poly3DCollection(tri, facecolors=colours, edgecolors="none",
                              alpha=0.95 if o.name == held else 0.8)
        ax.add_collection3d(pc)
    if X_WL is not None:
        hand = hand or HandModel()
        for link, X in zip(hand.links, X_WL):
            if link.shape == "box":
                sx, sy, sz = (0.5 * v for v in link.size)
                corners = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
                W = corners @ X[:3, :3].T + X[:3, 3]
                for i, j in ((0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7),
                             (0, 4), (1, 5), (2, 6), (3, 7)):
                    ax.plot(*W[[i, j]].T, color="#333333", lw=1.0)
            else:
                r, length, _ = link.size
                ends = np.array([[0, 0, -0.5 * length], [0, 0, 0.5 * length]]) @ X[:3, :3].T + X[:3, 3]
                ax.plot(*ends.T, color="#e0a070", lw=max(1.0, 400 * r), solid_capstyle="round")
    if contacts is not None and len(contacts):
        ax.scatter(*np.asarray(contacts).T, color="red", s=8, depthshade=False)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def _limits(ax: Any, pts: np.ndarray) -> None:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + 0.02
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(max(0.0, c[2] - r), max(0.0, c[2] - r) + 2 * r)


def render_frames(path: str | Path, scene: DemoScene, frames: Sequence[dict[str, Any]],
                  hand: HandModel | None = None, columns: int = 4,
                  titles: Sequence[str] | None = None) -> Path:
    """Write a PNG grid of replay frames (dicts with ``poses``, optional ``X_WL``, ``held``,
    ``contacts``, ``t``) and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from partgrasp._io import atomic_write_bytes

    n = len(frames)
    cols = min(columns, max(n, 1))
    rows = (n + cols - 1) // cols
    fig = plt.figure(figsize=(4 * cols, 4 * rows))
    allpts = []
    for f in frames:
        for o in scene.objects:
            allpts.append(o.world_vertices(f["poses"][o.name]))
    pts = np.concatenate(allpts) if allpts else np.zeros((1, 3))
    for i, f in enumerate(frames):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        held = f.get("held")
        held_name = scene.objects[held].name if isinstance(held, (int, np.integer)) and held >= 0 else held
        draw_scene(ax, scene, f["poses"], f.get("X_WL"), hand, held_name, f.get("contacts"))
        _limits(ax, pts)
        ax.view_init(elev=25, azim=-60)
        ax.set_title(titles[i] if titles else f"t = {f.get('t', 0.0):.1f} s", fontsize=9)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    plt.close(fig)
    p = Path(path)
    atomic_write_bytes(p, buf.getvalue())
    return p


@dataclass
class ReplayPictures:
    """What :func:`render_replay` wrote.

    Attributes
    ----------
    frames : list of pathlib.Path
        One PNG per key moment, in time order (empty without ``frames_dir``).
    gif : pathlib.Path or None
    titles : list of str
        The caption of each key moment.
    seconds : float
        Time the drawing took.
    """

    frames: list[Path] = field(default_factory=list)
    gif: Path | None = None
    titles: list[str] = field(default_factory=list)
    seconds: float = 0.0


def _nearest(frames: Sequence[dict[str, Any]], t: float) -> int:
    ts = np.array([f["t"] for f in frames])
    return int(np.argmin(np.abs(ts - t)))


def key_frames(result: Any, per_action: int = 4,
               labels: Sequence[str] | None = None) -> list[tuple[int, str, np.ndarray | None]]:
    """The recorded frames that show each grasp–release action, like the paper's figure rows.

    Parameters
    ----------
    result : ReplayResult
        With recorded frames.
    per_action : int
        1 to 5 moments per action, taken in this order of importance: the grasp (with its contact
        points), the carry, the release, the approach, the object at rest.
    labels : sequence of str, optional
        Display labels of the actions in order (``["A1", "B1", "C1"]``).

    Returns
    -------
    list of (frame index, caption, contacts (c, 3) float in the world or None)
        Sorted by time, without repeats.
    """
    if not result.frames:
        raise InvalidInputError(
            "the replay recorded no frames: replay with ReplayOptions(record_every=k)")
    if not 1 <= per_action <= 5:
        raise InvalidInputError(f"per_action must be 1 to 5, got {per_action}")
    frames = result.frames
    t_last = float(frames[-1]["t"])
    chosen: dict[int, tuple[str, np.ndarray | None]] = {}
    for a, g in enumerate(result.grasps):
        name = labels[a] if labels is not None and a < len(labels) else f"grasp {a + 1}"
        part = result.scene[g.object].part_name(g.part) if g.part >= 0 else "?"
        X = g.X_WO_start
        world = g.contacts_O @ X[:3, :3].T + X[:3, 3]
        t_end = g.t_end if g.end >= 0 else t_last
        moments = [
            (g.t_start, f"{name}: grasp {g.object} by {part} (ε={g.epsilon:.3f})", world),
            (0.5 * (g.t_start + t_end), f"{name}: carry {g.object}", None),
            (t_end, f"{name}: release {g.object}", None),
            (g.t_start - 0.8, f"{name}: reach for {g.object}", None),
            (t_end + 1.0, f"{name}: {g.object} at rest", None),
        ][:per_action]
        for t, caption, contacts in moments:
            i = _nearest(frames, min(max(t, 0.0), t_last))
            chosen.setdefault(i, (caption, contacts))
    return [(i, c, p) for i, (c, p) in sorted(chosen.items())]


def _figure_png(scene: DemoScene, frame: dict[str, Any], hand: HandModel | None, title: str,
                contacts: np.ndarray | None, limits: np.ndarray, size: float, dpi: int) -> bytes:
    """One frame drawn on its own Agg canvas (no pyplot state: safe in any backend)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size, size))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    held = frame.get("held")
    held_name = (scene.objects[held].name if isinstance(held, (int, np.integer)) and held >= 0
                 else None)
    draw_scene(ax, scene, frame["poses"], frame.get("X_WL"), hand, held_name, contacts)
    _limits(ax, limits)
    ax.view_init(elev=25, azim=-60)
    ax.set_title(f"{title}\nt = {frame.get('t', 0.0):.1f} s", fontsize=9)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def render_replay(result: Any, frames_dir: str | Path | None = None, gif: str | Path | None = None,
                  per_action: int = 4, labels: Sequence[str] | None = None,
                  gif_frames: int = 30, gif_seconds: float = 12.0, size: float = 4.0,
                  dpi: int = 80, hand: HandModel | None = None,
                  progress: Callable[[int, int], None] | None = None) -> ReplayPictures:
    """Write the key moments of a replay as PNG files and/or the replay as an animated GIF.

    Parameters
    ----------
    result : ReplayResult
        A replay that recorded frames (``ReplayOptions(record_every=k)``).
    frames_dir : path, optional
        Folder for ``frame_000.png``, ``frame_001.png``, ... (created if missing): the key
        moments of :func:`key_frames`.
    gif : path, optional
        Animated GIF: ``gif_frames`` frames evenly spaced in time plus the key moments, played in
        about ``gif_seconds`` (key moments shown three times as long).
    per_action : int
        Key moments per action (1 to 5).
    labels : sequence of str, optional
        Action labels for the captions.
    gif_frames : int
        Evenly spaced frames of the animation besides the key moments (each drawing takes a
        fraction of a second, so this bounds the time).
    size, dpi : float, int
        Size of each picture in inches and its resolution.
    hand : HandModel, optional
    progress : callable, optional
        ``progress(done, total)`` after each drawn frame.

    Returns
    -------
    ReplayPictures
    """
    import io
    import time

    from partgrasp._io import atomic_write_bytes

    if frames_dir is None and gif is None:
        raise InvalidInputError("render_replay needs frames_dir or gif")
    if gif_frames < 0:
        raise InvalidInputError(f"gif_frames must be >= 0, got {gif_frames}")
    t0 = time.perf_counter()
    scene = result.scene
    frames = result.frames
    keys = key_frames(result, per_action, labels)
    key_info = {i: (c, p) for i, c, p in keys}
    todo = set(key_info) if frames_dir is not None else set()
    anim: list[int] = []
    if gif is not None:
        n = len(frames)
        even = (np.unique(np.linspace(0, n - 1, min(gif_frames, n)).round().astype(int))
                if gif_frames else [])
        anim = sorted(set(int(i) for i in even) | set(key_info))
        todo |= set(anim)
    # One set of axis limits for every picture, so the camera does not jump.
    pts = np.concatenate([o.world_vertices(f["poses"][o.name])
                          for f in frames[:: max(1, len(frames) // 40)] for o in scene.objects])
    drawn: dict[int, bytes] = {}
    order = sorted(todo)
    for k, i in enumerate(order):
        caption, contacts = key_info.get(i, ("", None))
        drawn[i] = _figure_png(scene, frames[i], hand, caption, contacts, pts, size, dpi)
        if progress:
            progress(k + 1, len(order))
    out = ReplayPictures(titles=[c for _, c, _ in keys])
    if frames_dir is not None:
        d = Path(frames_dir)
        d.mkdir(parents=True, exist_ok=True)
        for k, (i, _, _) in enumerate(keys):
            out.frames.append(atomic_write_bytes(d / f"frame_{k:03d}.png", drawn[i]))
    if gif is not None:
        from PIL import Image

        images = [Image.open(io.BytesIO(drawn[i])).convert("RGB") for i in anim]
        base = 1000.0 * gif_seconds / max(len(anim) + 2 * len(key_info), 1)
        durations = [int(round(base * (3 if i in key_info else 1))) for i in anim]
        # One shared adaptive palette keeps the file small and the colours steady.
        pal = images[0].quantize(colors=255, method=Image.Quantize.MEDIANCUT)
        q = [im.quantize(palette=pal, dither=Image.Dither.NONE) for im in images]
        buf = io.BytesIO()
        q[0].save(buf, format="GIF", save_all=True, append_images=q[1:], duration=durations,
                  loop=0, optimize=False)
        out.gif = atomic_write_bytes(Path(gif), buf.getvalue())
    out.seconds = time.perf_counter() - t0
    return out
