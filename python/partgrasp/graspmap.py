"""Part-based grasp maps (paper §IV-B, Algorithm 1) and the OpenRAVE-style baseline.

A grasp map Ω_o = [Ω_o¹ | … | Ω_o^K] holds, per part k of interest, a block of force-closure
BarrettHand grasps that touch k. Each grasp is kept with everything a planner needs (the
closed hand pose X_OH, the standoff back to the pregrasp, pregrasp and closed joints) and the
paper's vector g ∈ R¹²: pregrasp pose (position and rotation vector, 6), pregrasp joints (4),
wrist roll (1) and palm offset (1).

Algorithm 1, per part k (its faces from a segmentation or a ground truth), runs in the C++ core
(``cpp/src/graspmap/algorithm1.cpp``, one call per part, GIL released; see its header for the
details):

1. centroid c and PCA axes e1 ≥ e2 ≥ e3 of the part's vertices;
2. a start point and approach: either on the principal axis (the paper's sampling: c + t·e1, an
   approach perpendicular to e1, a share of end-on approaches along ±e1) or, by default, aimed at
   a point of the part's surface sample against its outward normal, keeping only samples whose
   normal ray leaves the object free for ``open_length`` (a hand can come from there: not a cup
   handle's inner side), the fingers closing across the part's thinnest local direction;
3. a random pregrasp: "T" (spread π/2 ± 10°, F1 against F2: the preshape whose fingers meet on
   parts thinner than the F1-F2 gap: legs, handles, a chair's back) or "opposed" (spread in
   [0, π/3]); the wrist roll puts the opposing fingers' closing line across the part (or turned
   by π); one proximal angle in [0, 1] rad plus ±0.1 rad per finger; a palm offset;
4. the open hand starts with its highest point 1 cm outside the part, approaches along its palm
   normal until contact (at most until the palm has passed the part), backs off by the offset and
   closes (:mod:`partgrasp.hand`);
5. closed grasps vote (eq. 1–2) over their contacts; those on k go through the quality: rank,
   force and torque 3-D projections, then the 6-D hull; force closure is kept.

Measured on the procedural objects (``benchmarks/bench_graspmap.py``), the surface-aimed T
preshape at zero offset gave the most force-closure grasps per trial on every part of the paper's
experiments; those are the defaults, and every other choice stays available in
:class:`PartBasedOptions`.

The baseline is OpenRAVE's standard generator as the paper used it (checked against OpenRAVE's
``databases/grasping.py`` and grasper planner: ``third_party_notes.md``): approach rays from
OpenRAVE's 2 cm grid on the faces of the object's bounding box padded by 1 cm (faces in its order:
+z, -z, +y, -y, +x, -x), the hand approaching along the inward surface normal at each ray's hit,
oriented as OpenRAVE's grasper does (roll about the palm axis, then the shortest turn onto the
approach), started with the tool point on the hit and backed out of the object in 5 cm steps; four
rolls, OpenRAVE's three BarrettHand preshapes and standoffs 0 and 2.5 cm, tried in OpenRAVE's order
until a cap of force-closure grasps per object is reached (90 and 270 in the paper's tables).

Both generators can work where the object stands (``supports=``: half-spaces in the object
frame, :class:`Support`, e.g. :meth:`Support.floor` of the object's pose): a kept grasp's hand,
closed, and open at the pregrasp and the grasp pose, and the WAM wrist behind it clear every
support; the sampler keeps drawing until it has its number of such grasps (see
``cpp/include/partgrasp/graspmap/algorithm1.hpp``).

Maps are saved as ``.npz`` files that record the object's :meth:`~partgrasp.mesh.Mesh.content_hash`;
:meth:`GraspMap.load` refuses a map for a different mesh.
"""

from __future__ import annotations

import io
import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from partgrasp import _core
from partgrasp._io import atomic_write_bytes
from partgrasp.errors import InvalidInputError
from partgrasp.hand import ClosingOptions, ClosingStatus, GraspSimulator, collision_boxes
from partgrasp.mesh import Mesh
from partgrasp.parts import PartSampler, sample_surface

__all__ = [
    "OPENRAVE_PRESHAPES",
    "BaselineOptions",
    "DRAWS_PER_TRIAL",
    "GraspBlock",
    "GraspBlockLike",
    "GraspMap",
    "GraspMapMismatchError",
    "PartBasedOptions",
    "Support",
    "add_cli",
    "box_approach_rays",
    "compute_baseline_grasp_map",
    "compute_grasp_map",
    "hand_headroom",
    "pregrasp_pose",
    "render_grasp_map",
    "resolve_parts",
    "support_margins",
]

#: OpenRAVE's BarrettHand preshapes for its grasp generator, (θ1, θ2, θ3, spread) in its order,
#: here reordered to partgrasp's (spread, θ1, θ2, θ3).
OPENRAVE_PRESHAPES = np.array([[math.pi / 3, 0.5, 0.5, 0.5],
                               [0.0, 0.5, 0.5, 0.5],
                               [math.pi / 2, 0.0, 0.0, 0.0]])

_FORMAT = "partgrasp-graspmap"
_FORMAT_VERSION = 1
_ARRAY_FIELDS = ("X_OH", "standoff", "joints_pre", "joints", "distal", "epsilon", "volume",
                 "roll", "offset", "touched", "share", "n_contacts")
_SHAPES = {"X_OH": (4, 4), "joints_pre": (4,), "joints": (4,), "distal": (3,)}


class GraspMapMismatchError(InvalidInputError):
    """A grasp map file was computed for another object (its content hash differs)."""


@dataclass(frozen=True)
class Support:
    """A half-space the hand must stay in, in the object frame: ``normal · x <= offset`` for
    every point x of the hand (its seven boxes and, by default, the WAM wrist behind it).

    Attributes
    ----------
    normal : (3,) float
        Unit normal pointing into the support.
    offset : float
    approach : bool
        The object is picked here: the open hand at the pregrasp and along its approach must
        clear the support too. Otherwise (a place pose) only the closed hand is tested.
    """

    normal: tuple[float, float, float]
    offset: float
    approach: bool = True

    def __post_init__(self) -> None:
        n = np.asarray(self.normal, dtype=np.float64)
        if n.shape != (3,) or not np.all(np.isfinite(n)) or not math.isfinite(self.offset):
            raise InvalidInputError(
                f"a support needs a finite normal (3,) and offset, got {self.normal!r}, "
                f"{self.offset!r}")
        if abs(float(np.linalg.norm(n)) - 1.0) > 1e-6:
            raise InvalidInputError(
                f"a support's normal must be a unit vector, its norm is {np.linalg.norm(n):.6g}")
        object.__setattr__(self, "normal", tuple(float(v) for v in n))
        object.__setattr__(self, "offset", float(self.offset))
        object.__setattr__(self, "approach", bool(self.approach))

    @staticmethod
    def floor(X_WO: ArrayLike, margin: float = 0.001, approach: bool = True) -> Support:
        """The floor z_W = 0 under an object at pose ``X_WO`` (4, 4), as seen from the object:
        the hand must keep ``margin`` metres above it."""
        X = np.asarray(X_WO, dtype=np.float64)
        if X.shape != (4, 4) or not np.all(np.isfinite(X)):
            raise InvalidInputError(f"X_WO must be a finite (4, 4) pose, got shape {X.shape}")
        # z_W = r3 · x + t_z >= margin  <=>  -r3 · x <= t_z - margin.
        r3 = X[2, :3] / np.linalg.norm(X[2, :3])
        return Support(tuple(-r3), float(X[2, 3]) - margin, approach)

    def _core(self) -> Any:
        return _core.graspmap.SupportPlane(np.asarray(self.normal), self.offset, self.approach)

    def to_dict(self) -> dict[str, Any]:
        return {"normal": list(self.normal), "offset": self.offset, "approach": self.approach}


def _supports(supports: Iterable[Support] | None) -> tuple[Support, ...]:
    out = tuple(supports or ())
    for i, s in enumerate(out):
        if not isinstance(s, Support):
            raise InvalidInputError(f"supports[{i}] must be a partgrasp.graspmap.Support, "
                                    f"got {type(s).__name__}")
    return out


def support_margins(X_OH: ArrayLike, joints: ArrayLike, distal: ArrayLike | None,
                    supports: Iterable[Support], *, approach_only: bool = False,
                    wrist: bool = True) -> np.ndarray:
    """Smallest margin ``offset - normal · x`` of the hand at each pose over the supports.

    Parameters
    ----------
    X_OH : (n, 4, 4) float
        Hand poses in the object frame.
    joints : (n, 4) float
        Hand joints at each pose.
    distal : (n, 3) float, optional
        Distal angles (default: the coupled ones of `joints`).
    supports : iterable of Support
    approach_only : bool
        Only the supports where the object is picked (the open hand's test).
    wrist : bool
        Include the WAM wrist behind the hand.

    Returns
    -------
    (n,) float
        Negative where the hand crosses a support; +inf where none applies.
    """
    X = np.ascontiguousarray(X_OH, dtype=np.float64).reshape(-1, 4, 4)
    q = np.ascontiguousarray(joints, dtype=np.float64).reshape(-1, 4)
    d = (q[:, 1:] * _core.hand.DISTAL_RATIO + _core.hand.DISTAL_OFFSET if distal is None
         else np.ascontiguousarray(distal, dtype=np.float64).reshape(-1, 3))
    return np.asarray(_core.graspmap.support_margins(
        X, q, np.ascontiguousarray(d), [s._core() for s in _supports(supports)],
        approach_only, wrist))


@runtime_checkable
class GraspBlockLike(Protocol):
    """What the planner needs of a grasp block: n grasps, best first.

    Attributes
    ----------
    X_OH : (n, 4, 4) float
        Hand pose in the object frame at the closed grasp.
    standoff : (n,) float
        The pregrasp pose is X_OH moved back by `standoff` metres along its own -z.
    joints_pre : (n, 4) float
        Open pregrasp joints (spread, θ1, θ2, θ3).
    joints : (n, 4) float
        Closed joints.
    epsilon, volume : (n,) float
        Ferrari–Canny ε and wrench-hull volume.
    part : int or str
        The part id (or tag) the block belongs to.
    """

    X_OH: np.ndarray
    standoff: np.ndarray
    joints_pre: np.ndarray
    joints: np.ndarray
    epsilon: np.ndarray
    volume: np.ndarray
    part: Any


def _rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis · angle) of rotation matrices (n, 3, 3) -> (n, 3)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_rotvec()


def pregrasp_pose(g: ArrayLike) -> np.ndarray:
    """The pregrasp hand pose X_OH (4, 4) of a grasp vector g (12,).

    Raises
    ------
    InvalidInputError
        If g does not have 12 finite entries.
    """
    from scipy.spatial.transform import Rotation

    v = np.asarray(g, dtype=np.float64)
    if v.shape != (12,):
        raise InvalidInputError(f"a grasp vector has 12 entries, got shape {v.shape}")
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise InvalidInputError(f"grasp vector entry {int(bad[0])} is not finite ({v[bad[0]]})")
    X = np.eye(4)
    X[:3, :3] = Rotation.from_rotvec(v[3:6]).as_matrix()
    X[:3, 3] = v[:3]
    return X


@dataclass(frozen=True)
class GraspBlock:
    """The force-closure grasps of one part, best (largest ε) first.

    Satisfies :class:`GraspBlockLike`. Arrays are read-only.

    Attributes
    ----------
    part : int or str
        Part id, or a tag when the block merges the equivalent parts of that tag.
    tag : str
        The part's tag ("" when unknown).
    X_OH : (n, 4, 4) float
        Closed-grasp hand pose in the object frame.
    standoff : (n,) float
        Collision-free approach travel: the pregrasp is X_OH moved back by it along -z_H.
    joints_pre, joints : (n, 4) float
        Pregrasp and closed joints (spread, θ1, θ2, θ3).
    distal : (n, 3) float
        Closed distal angles (differ from θ/3 + 42° after a breakaway).
    epsilon, volume : (n,) float
        Quality.
    roll, offset : (n,) float
        Sampled wrist roll about the approach axis and palm offset.
    touched : (n,) int
        The part the contacts voted for (eq. 1–2).
    share : (n,) float
        The winner's share of the votes.
    n_contacts : (n,) int
        Contacts of the closed grasp.
    """

    part: Any
    tag: str
    X_OH: np.ndarray
    standoff: np.ndarray
    joints_pre: np.ndarray
    joints: np.ndarray
    distal: np.ndarray
    epsilon: np.ndarray
    volume: np.ndarray
    roll: np.ndarray
    offset: np.ndarray
    touched: np.ndarray
    share: np.ndarray
    n_contacts: np.ndarray

    def __post_init__(self) -> None:
        n = None
        for name in _ARRAY_FIELDS:
            dtype = np.int64 if name in ("touched", "n_contacts") else np.float64
            arr = np.array(getattr(self, name), dtype=dtype)
            tail = _SHAPES.get(name, ())
            if n is None:
                n = arr.shape[0] if arr.ndim >= 1 else -1
            if arr.shape != (n, *tail):
                raise InvalidInputError(
                    f"grasp block {self.part!r}: {name} must have shape {(n, *tail)}, "
                    f"got {arr.shape}")
            if dtype is np.float64:
                bad = np.argwhere(~np.isfinite(arr))
                if bad.size:
                    raise InvalidInputError(
                        f"grasp block {self.part!r}: {name}[{int(bad[0][0])}] is not finite")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return int(self.epsilon.shape[0])

    @property
    def pregrasp(self) -> np.ndarray:
        """(n, 4, 4) pregrasp poses: X_OH moved back by the standoff along its own -z."""
        X = np.array(self.X_OH)
        X[:, :3, 3] -= self.standoff[:, None] * X[:, :3, 2]
        return X

    @property
    def g(self) -> np.ndarray:
        """(n, 12) the paper's grasp vectors: pregrasp position (3), rotation vector (3),
        pregrasp joints (4), roll, palm offset."""
        P = self.pregrasp
        if len(self) == 0:
            return np.zeros((0, 12))
        return np.column_stack([P[:, :3, 3], _rotvec(P[:, :3, :3]), self.joints_pre,
                                self.roll, self.offset])

    @staticmethod
    def empty(part: Any, tag: str = "") -> GraspBlock:
        return GraspBlock(part, tag, np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 4)),
                          np.zeros((0, 4)), np.zeros((0, 3)), np.zeros(0), np.zeros(0),
                          np.zeros(0), np.zeros(0), np.zeros(0, np.int64), np.zeros(0),
                          np.zeros(0, np.int64))

    def take(self, idx: ArrayLike) -> GraspBlock:
        """The grasps at ``idx`` (indices or a boolean mask), in that order."""
        sel = np.asarray(idx)
        return GraspBlock(self.part, self.tag,
                          **{name: getattr(self, name)[sel] for name in _ARRAY_FIELDS})

    @staticmethod
    def concatenate(blocks: Sequence[GraspBlock], part: Any, tag: str = "") -> GraspBlock:
        """One block of all grasps of `blocks`, re-sorted best first."""
        if not blocks:
            return GraspBlock.empty(part, tag)
        cols = {name: np.concatenate([getattr(b, name) for b in blocks]) for name in _ARRAY_FIELDS}
        order = np.argsort(-cols["epsilon"], kind="stable")
        return GraspBlock(part, tag, **{k: v[order] for k, v in cols.items()})


@dataclass
class GraspMap:
    """Ω_o: grasp blocks per part of one object, with the object's content hash.

    Attributes
    ----------
    object_hash : str
        :meth:`Mesh.content_hash` of the object the map was computed on.
    part_tags : tuple of str
        Tag of every part id of the object ("" when unknown).
    blocks : dict[int, GraspBlock]
        Blocks by part id (for the baseline: by the part its grasps touched).
    method : str
        ``"part_based"`` or ``"baseline"``.
    stats : dict
        Trials, force-closure counts, timings (what the benchmark reports).
    """

    object_hash: str
    part_tags: tuple[str, ...]
    blocks: dict[int, GraspBlock]
    method: str
    stats: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return sum(len(b) for b in self.blocks.values())

    def block(self, part: int | str) -> GraspBlock:
        """The block of a part id, or of a tag (all parts of that tag merged, best first)."""
        if isinstance(part, str):
            ids = [i for i, t in enumerate(self.part_tags) if t == part]
            if not ids:
                raise InvalidInputError(
                    f"no part is tagged {part!r}; tags: {sorted(set(self.part_tags))}")
            return GraspBlock.concatenate([self.blocks[i] for i in ids if i in self.blocks],
                                          part, part)
        pid = int(part)
        if pid not in self.blocks:
            if 0 <= pid < len(self.part_tags):
                return GraspBlock.empty(pid, self.part_tags[pid])
            raise InvalidInputError(
                f"part {pid} does not exist: the object has parts 0..{len(self.part_tags) - 1}")
        return self.blocks[pid]

    def all_grasps(self) -> GraspBlock:
        """Every grasp of the map in one block (part ``"all"``)."""
        return GraspBlock.concatenate(list(self.blocks.values()), "all")

    def check_object(self, mesh: Mesh, source: str = "grasp map") -> None:
        """Raise :class:`GraspMapMismatchError` unless the map was computed for `mesh`."""
        if mesh.content_hash() != self.object_hash:
            raise GraspMapMismatchError(
                f"{source} was computed for object {self.object_hash[:12]}…, not for this mesh "
                f"({mesh.content_hash()[:12]}…{', ' + mesh.source if mesh.source else ''}); "
                "recompute the map")

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the map to an ``.npz`` file atomically."""
        meta = {"format": _FORMAT, "version": _FORMAT_VERSION, "object_hash": self.object_hash,
                "part_tags": list(self.part_tags), "method": self.method,
                "stats": self.stats,
                "blocks": [{"part": pid, "tag": b.tag} for pid, b in sorted(self.blocks.items())]}
        arrays: dict[str, np.ndarray] = {
            "meta": np.frombuffer(json.dumps(meta).encode("utf-8"), dtype=np.uint8)}
        for pid, b in self.blocks.items():
            for name in _ARRAY_FIELDS:
                arrays[f"b{pid}_{name}"] = np.asarray(getattr(b, name))
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        return atomic_write_bytes(path, buf.getvalue())

    @classmethod
    def load(cls, path: str | os.PathLike[str], mesh: Mesh | None = None) -> GraspMap:
        """Read a map; with `mesh`, refuse it unless it was computed for that mesh."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {k: np.array(data[k]) for k in data.files}
        except FileNotFoundError:
            raise InvalidInputError(f"{path}: no such grasp map file") from None
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"{path}: not a grasp map file ({exc})") from None
        try:
            meta = json.loads(arrays.pop("meta").tobytes().decode("utf-8"))
        except (KeyError, ValueError, UnicodeDecodeError):
            raise InvalidInputError(f"{path}: not a grasp map file (no readable 'meta')") from None
        if meta.get("format") != _FORMAT or meta.get("version") != _FORMAT_VERSION:
            raise InvalidInputError(
                f"{path}: format {meta.get('format')!r} v{meta.get('version')} is not "
                f"{_FORMAT} v{_FORMAT_VERSION}")
        blocks: dict[int, GraspBlock] = {}
        for entry in meta["blocks"]:
            pid = int(entry["part"])
            try:
                cols = {name: arrays[f"b{pid}_{name}"] for name in _ARRAY_FIELDS}
            except KeyError as exc:
                raise InvalidInputError(f"{path}: block {pid} lacks the array {exc}") from None
            try:
                blocks[pid] = GraspBlock(pid, str(entry["tag"]), **cols)
            except InvalidInputError as exc:
                raise InvalidInputError(f"{path}: {exc}") from None
        gmap = cls(str(meta["object_hash"]), tuple(meta["part_tags"]), blocks, str(meta["method"]),
                   dict(meta.get("stats", {})))
        if mesh is not None:
            gmap.check_object(mesh, source=str(path))
        return gmap


# ---------------------------------------------------------------------------------------------
# Shared machinery
# ---------------------------------------------------------------------------------------------


def resolve_parts(parts: Iterable[int | str], part_tags: Sequence[str],
                  face_parts: np.ndarray) -> list[int]:
    """Part ids from ids or tags (a tag stands for all its parts), each checked to exist and to
    have faces."""
    n_parts = len(part_tags)
    out: list[int] = []
    for p in parts:
        if isinstance(p, str) and not p.lstrip("-").isdigit():
            ids = [i for i, t in enumerate(part_tags) if t == p]
            if not ids:
                raise InvalidInputError(
                    f"no part is tagged {p!r}; the object's tags are {sorted(set(part_tags))}")
        else:
            pid = int(p)
            if not 0 <= pid < n_parts:
                raise InvalidInputError(
                    f"part {pid} does not exist: the object has parts 0..{n_parts - 1}")
            ids = [pid]
        for pid in ids:
            if not np.any(face_parts == pid):
                raise InvalidInputError(f"part {pid} ({part_tags[pid] or 'untagged'}) is empty: "
                                        "no face carries its label")
            if pid not in out:
                out.append(pid)
    if not out:
        raise InvalidInputError("no part of interest was given")
    return out


def _labels(mesh: Mesh, face_parts: ArrayLike | None,
            part_tags: Sequence[str] | None) -> tuple[np.ndarray, tuple[str, ...]]:
    if face_parts is None:
        labels = np.zeros(mesh.n_faces, dtype=np.int64)
    else:
        labels = np.asarray(face_parts)
        if labels.shape != (mesh.n_faces,):
            raise InvalidInputError(
                f"face_parts must have one label per face ({mesh.n_faces}), got {labels.shape}")
        if not np.issubdtype(labels.dtype, np.integer):
            raise InvalidInputError(f"face_parts must be integers, got {labels.dtype}")
        labels = labels.astype(np.int64)
        if labels.size and labels.min() < 0:
            raise InvalidInputError("face_parts contains a negative label")
    n_parts = int(labels.max()) + 1 if labels.size else 0
    if part_tags is None:
        tags = ("",) * n_parts
    else:
        tags = tuple(str(t) for t in part_tags)
        if len(tags) < n_parts:
            raise InvalidInputError(
                f"part_tags has {len(tags)} tags but face_parts uses labels up to {n_parts - 1}")
    return labels, tags


def _progress_bar(total: int, label: str, enabled: bool) -> Callable[[int], None]:
    """A one-line progress bar on stderr (no-op when disabled)."""
    start = time.perf_counter()

    def update(done: int) -> None:
        if not enabled:
            return
        frac = min(1.0, done / max(total, 1))
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r{label} [{bar:<30}] {done}/{total} {time.perf_counter() - start:.1f}s")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return update


def _hand_reach(joints: np.ndarray) -> float:
    """Height in H of the open hand's highest point for a pregrasp (fingertips)."""
    return max(box.top_z for box in collision_boxes(joints))


@dataclass
class _Collected:
    rows: dict[str, list] = field(default_factory=lambda: {k: [] for k in _ARRAY_FIELDS})

    def add(self, r: Any, roll: float, offset: float, touched: int, share: float,
            quality: Any = None, standoff: float | None = None) -> None:
        q = r.quality if quality is None else quality
        self.rows["X_OH"].append(np.asarray(r.X_OH))
        self.rows["standoff"].append(r.standoff if standoff is None else standoff)
        self.rows["joints_pre"].append(np.asarray(r.joints_pre))
        self.rows["joints"].append(np.asarray(r.joints))
        self.rows["distal"].append(np.asarray(r.distal))
        self.rows["epsilon"].append(q.epsilon)
        self.rows["volume"].append(q.volume)
        self.rows["roll"].append(roll)
        self.rows["offset"].append(offset)
        self.rows["touched"].append(touched)
        self.rows["share"].append(share)
        self.rows["n_contacts"].append(r.n_contacts)

    def __len__(self) -> int:
        return len(self.rows["epsilon"])

    def block(self, part: Any, tag: str) -> GraspBlock:
        if not len(self):
            return GraspBlock.empty(part, tag)
        cols = {k: np.asarray(v) for k, v in self.rows.items()}
        order = np.argsort(-cols["epsilon"], kind="stable")
        return GraspBlock(part, tag, **{k: v[order] for k, v in cols.items()})


# ---------------------------------------------------------------------------------------------
# Algorithm 1
# ---------------------------------------------------------------------------------------------


#: Draws per budgeted trial (``PartBasedOptions.max_draws_per_part`` = 0). On the floor most draws
#: at a leg under a body are dropped by the support pre-check or start in collision, both found
#: before any closing: SHREC'07 fourleg 382's leg 5 needed 153k draws for 3.8k trials that start
#: free, 383's legs 5 and 6 270-350k for 4k. At the C++ default of 20 the draws ran out first
#: (382 leg 5: 9 grasps, 383 legs 5/6: 1 and 5; at 100: 20, 13, 13); a part that reaches its
#: grasps before the old bound is unchanged (the same stream).
DRAWS_PER_TRIAL = 100


@dataclass(frozen=True)
class PartBasedOptions:
    """Sampling parameters of Algorithm 1 (see the module docstring for their roles).

    ``surface_probability`` is the share of trials aimed at a point of the part's surface
    (against its normal, fingers closing across the part's thinnest local direction within
    ``local_radius``); the others aim at the principal axis as the paper does (``axis_fraction``,
    ``end_approach_probability``). ``tilt_deg`` and ``roll_deg`` are normal deviations of the
    approach and the wrist roll. ``n_samples`` is the size of the eq. (1)-(2) surface sample;
    ``open_length`` the free ray length a surface target needs along its normal.
    ``junction_radius`` (m) weights the surface targets of a part alone (no supports) away from
    its junctions: a sample is drawn with weight min(1, d / junction_radius), d its distance to
    the nearest eq. (1)-(2) sample of another part (0: uniform). Default: the palm's radius, the
    clearance at which a palm centred on the target stops overlapping the neighbour. On SHREC'07
    table 143 (legs 36 mm long under the top, the palm 89 mm across), 46 % of the trials of seed 0
    started in collision and 38 % closed on another part; weighted, seeds 0-2 took 39663 trials
    against 55891, and no dev model lost a grasp in the free setting (seeds 0-2). With supports
    the draw stays uniform: there a part also meets the support, and neither weighting tried
    (with or without the distance to the support) kept every dev model's floor coverage
    (fourleg 384 lost 15 of its 220 grasps over seeds 0-2, table 142 9 of 26).
    ``junction_reach`` (m) makes that weight look at where the neighbour lies as the hand comes
    in: with g the unit direction from the target to that nearest sample and n the target's
    outward normal, the weight is also multiplied by 1 - a (1 - d / junction_reach) for d <
    junction_reach, a = (1 - n·g) / 2 (1: the neighbour straight ahead of the palm, beyond the
    target; 0: straight behind it; 0: off, the weight of ``junction_radius`` alone, bit for bit).
    On SHREC'07 teacup 23 (free, seed 0) no trial whose target had the body ahead (n·g < 0,
    2903 of 4001, the handle's outer face among them) kept a grasp; the kept ones come from the
    sides of the handle's bar, the hand beside the body. Default: the palm's radius, as for
    ``junction_radius``; a finger's length (A2 + A3 = 0.12 m) helped teacup 23 more (4209
    trials over seeds 0-2 against 5636) but cost tables 142 and 143 (seed 0: 10208 -> 12290 and
    11551 -> 12966 trials). Like the junction weight, off with supports.
    ``vote_stop`` ends a trial's closing once the intended part has lost the eq. (1)-(2) vote
    whatever the fingers still to close could add (counted in ``stopped_off_part``, a subset of
    ``closed_off_part``): the kept grasps are the same, bit for bit, as with every trial closed
    fully (the paper's reading), and a trial that closes on another part costs less.
    ``max_trials_per_part`` bounds the trials whose open hand starts free of the object (a draw
    whose every roll starts in collision is found by a collision test alone, like a support
    pre-check, and counts as ``start_in_collision`` but not against the budget).

    With supports (:func:`compute_grasp_map`'s ``supports``): ``support_tilt_deg`` is the
    largest turn of an approach away from the support the object is picked from (uniform),
    ``support_wrist`` tests the WAM wrist behind the hand against the supports too,
    ``support_predict`` drops a draw before simulating it when its open hand at the predicted
    grasp pose crosses a support, and ``max_draws_per_part`` bounds all draws (0:
    ``DRAWS_PER_TRIAL`` times the trial budget), simulated or dropped.
    """

    per_part: int = 20
    max_trials_per_part: int = 4000
    surface_probability: float = 1.0
    local_radius: float = 0.03
    axis_fraction: float = 0.7
    tilt_deg: float = 0.0
    roll_deg: float = 0.0
    max_spread: float = math.pi / 3
    t_preshape_probability: float = 1.0
    end_approach_probability: float = 0.2
    min_pre_proximal: float = 0.0
    max_pre_proximal: float = 1.0
    pre_jitter: float = 0.1
    zero_offset_probability: float = 1.0
    max_offset: float = 0.02
    clearance: float = 0.01
    friction: float = 0.4
    cone_edges: int = 8
    n_samples: int = 10000
    open_length: float = 0.1
    support_tilt_deg: float = 30.0
    support_wrist: bool = True
    support_predict: bool = True
    max_draws_per_part: int = 0
    junction_radius: float = _core.hand.PALM_DIAMETER / 2
    junction_reach: float = _core.hand.PALM_DIAMETER / 2
    vote_stop: bool = True

    def _sampler(self, has_samples: bool, supports: tuple[Support, ...] = ()) -> Any:
        o = _core.graspmap.SamplerOptions()
        o.per_part = self.per_part
        o.max_trials = self.max_trials_per_part
        o.supports = [s._core() for s in supports]
        o.support_tilt_deg = float(self.support_tilt_deg)
        o.support_wrist = bool(self.support_wrist)
        o.support_predict = bool(self.support_predict)
        o.max_draws = int(self.max_draws_per_part or DRAWS_PER_TRIAL * self.max_trials_per_part)
        o.junction_radius = float(self.junction_radius)
        o.junction_reach = float(self.junction_reach)
        o.vote_stop = bool(self.vote_stop)
        # A part too small to hold a surface sample is sampled along its axis only.
        o.surface_probability = self.surface_probability if has_samples else 0.0
        for name in ("local_radius", "axis_fraction", "tilt_deg", "roll_deg", "max_spread",
                     "t_preshape_probability", "end_approach_probability", "min_pre_proximal",
                     "max_pre_proximal", "pre_jitter", "zero_offset_probability", "max_offset",
                     "clearance"):
            setattr(o, name, float(getattr(self, name)))
        return o


def _open_samples(sim: GraspSimulator, points: np.ndarray, normals: np.ndarray,
                  length: float) -> tuple[np.ndarray, np.ndarray]:
    """The part's surface samples from which a ray along the outward normal leaves the object
    free for `length` (a hand can come from there): a cup handle's inner side faces the body,
    a leg's top end the table top. All samples when fewer than 10 are open."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    if len(points) == 0 or length <= 0:
        return points, normals
    # Start 1 mm out so the ray does not report the sample's own face.
    hit = np.asarray(sim._sim.raycast(points + 1e-3 * normals, normals, length)[0], dtype=bool)
    if int((~hit).sum()) < 10:
        return points, normals
    return np.ascontiguousarray(points[~hit]), np.ascontiguousarray(normals[~hit])


def _part_seed(seed: int, part: int) -> int:
    """An independent 64-bit stream per (seed, part), so adding a part never changes another's
    grasps."""
    return int(np.random.SeedSequence([int(seed) & 0xFFFFFFFF, int(part)]).generate_state(
        1, np.uint64)[0])


def compute_grasp_map(mesh: Mesh, face_parts: ArrayLike, parts: Iterable[int | str], *,
                      part_tags: Sequence[str] | None = None,
                      options: PartBasedOptions = PartBasedOptions(), seed: int = 0,
                      supports: Iterable[Support] | None = None,
                      part_supports: Mapping[int, Iterable[Support]] | None = None,
                      progress: bool = False) -> GraspMap:
    """Algorithm 1: per part of interest, sample until `per_part` force-closure grasps touch it
    (and keep the hand off the `supports`).

    The trial loop of each part runs in the C++ core in one call (``_core.graspmap.
    sample_part_grasps``, GIL released): sampling, approach and closing, the eq. (1)-(2) vote
    and the wrench-space quality.

    Parameters
    ----------
    mesh : Mesh
        The object (watertight), in its frame O.
    face_parts : (m,) int
        Part id of every face (segmentation labels or a ground truth).
    parts : iterable of int or str
        Parts of interest: ids, or tags standing for every part with that tag (equivalent
        parts, e.g. all legs).
    part_tags : sequence of str, optional
        Tag of every part id.
    options : PartBasedOptions
    seed : int
        Seed of every random choice (the same seed gives the same map).
    supports : iterable of Support, optional
        Half-spaces the hand must stay in (the floor where the object stands, and where an
        action puts it down): trials are drawn to clear them and every kept grasp does (the
        open hand at the pregrasp and the grasp pose for an ``approach`` support, the closed
        hand for all); see ``cpp/include/partgrasp/graspmap/algorithm1.hpp``.
    part_supports : mapping of int to iterable of Support, optional
        More supports for some parts only (e.g. the floor an object is turned onto, for the
        parts an action that turns it grasps).
    progress : bool
        Show a progress bar on stderr (advanced part by part).

    Returns
    -------
    GraspMap
        Blocks for the parts of interest; ``stats`` per part: draws (with those dropped by the
        support pre-check), trials and where they ended (a support crossed,
        (start in collision, no contact, closed on another part, rejected by rank, by a 3-D
        projection or by the 6-D hull, force closure on the part), kept grasps, seconds (wall
        and CPU).

    Raises
    ------
    GeometryError
        If the mesh is not a closed, oriented 2-manifold.
    InvalidInputError
        For a part that does not exist or has no faces.
    """
    mesh.check()
    labels, tags = _labels(mesh, face_parts, part_tags)
    ids = resolve_parts(parts, tags, labels)
    sup = _supports(supports)
    extra = {int(k): _supports(v) for k, v in (part_supports or {}).items()}
    if options.per_part < 1 or options.max_trials_per_part < 1 or options.n_samples < 1:
        raise InvalidInputError("per_part, max_trials_per_part and n_samples must be positive")
    if options.max_draws_per_part < 0:
        raise InvalidInputError(f"max_draws_per_part must be >= 0 (0: {DRAWS_PER_TRIAL} times "
                                "the trial budget)")
    if not (math.isfinite(options.junction_radius) and options.junction_radius >= 0):
        raise InvalidInputError("junction_radius must be finite and >= 0 (0: uniform draw), got "
                                f"{options.junction_radius}")
    if not (math.isfinite(options.junction_reach) and options.junction_reach >= 0):
        raise InvalidInputError("junction_reach must be finite and >= 0 (0: off), got "
                                f"{options.junction_reach}")
    t0, c0 = time.perf_counter(), time.process_time()
    closing = ClosingOptions()
    # The sampler votes first and evaluates only grasps on the intended part: the closing must
    # not evaluate every closed trial itself (the 6-D hull is most of a trial's cost).
    closing.evaluate_quality = False
    sim = GraspSimulator(mesh, closing, friction=options.friction, cone_edges=options.cone_edges)
    # The eq. (1)-(2) sample, drawn exactly as partgrasp.parts.PartSampler draws it.
    points, sample_faces = sample_surface(mesh, options.n_samples, np.random.default_rng(seed))
    sample_labels = labels[sample_faces]
    sample_normals = mesh.face_normals()[sample_faces]
    voter = _core.graspmap.PartVoter(np.ascontiguousarray(points), sample_labels)
    setup = time.perf_counter() - t0
    bar = _progress_bar(len(ids) * options.per_part, "grasp map", progress)
    blocks: dict[int, GraspBlock] = {}
    per_part_stats: dict[str, Any] = {}
    done = 0
    for pid in ids:
        tp, cp = time.perf_counter(), time.process_time()
        pv = mesh.vertices[np.unique(mesh.faces[labels == pid])]
        sp, sn = _open_samples(sim, points[sample_labels == pid],
                               sample_normals[sample_labels == pid], options.open_length)
        kept, st = _core.graspmap.sample_part_grasps(
            sim._sim, voter, pid, np.ascontiguousarray(pv), sp, sn,
            options._sampler(len(sp) > 0, sup + extra.get(pid, ())), _part_seed(seed, pid))
        got = _Collected()
        for k in kept:
            got.add(k.result, k.roll, k.offset, pid, k.share)
        blocks[pid] = got.block(pid, tags[pid])
        d = st.to_dict()
        d.update({"tag": tags[pid], "kept": len(got),
                  "supports": [x.to_dict() for x in sup + extra.get(pid, ())],
                  # Force closure counted on the intended part only: off-part grasps are never
                  # evaluated (the vote comes first, the 6-D hull is the expensive step).
                  "force_closure_on_part": d["force_closure"],
                  "seconds": time.perf_counter() - tp, "cpu_seconds": time.process_time() - cp})
        per_part_stats[str(pid)] = d
        done += len(got)
        bar(done)
    bar(len(ids) * options.per_part)
    total = time.perf_counter() - t0
    trials_all = sum(s["trials"] for s in per_part_stats.values())
    fc_all = sum(s["force_closure_on_part"] for s in per_part_stats.values())
    stats = {"seconds": total, "cpu_seconds": time.process_time() - c0, "setup_seconds": setup,
             "trials": trials_all, "force_closure_on_part": fc_all,
             "kept": sum(len(b) for b in blocks.values()), "per_part": per_part_stats,
             "seed": seed, "per_part_target": options.per_part,
             "draws": sum(s["draws"] for s in per_part_stats.values())}
    return GraspMap(mesh.content_hash(), tags, blocks, "part_based", stats)


def hand_headroom(mesh: Mesh, face_parts: ArrayLike, part: int, *, floor_z: float = 0.0,
                  azimuths: int = 24, n_samples: int = 20000, seed: int = 0) -> dict[str, Any]:
    """Is there room for the hand beside `part` of an object standing on a floor? A physical
    measurement, independent of Algorithm 1's sampler.

    A BarrettHand held horizontally against a vertical part (the only way to reach a leg
    standing on the floor from its side) has its axis at least the WAM wrist sphere's radius
    plus the supports' 1 mm margin above the floor (0.051 m: the sphere is the lowest shape on
    the axis); its square palm (89 mm) and the wrist sphere then reach 0.101 m above the floor
    (``HAND_TOP_MIN``) within the palm's depth, the wrist offset and the sphere behind the
    contact (0.186 m) and 50 mm either side of the axis (DESIGN.md §4; the wrist shapes of
    ``cpp/include/partgrasp/graspmap/algorithm1.hpp``). Per horizontal approach direction
    (``azimuths`` of them) this takes that footprint beside the part and the lowest surface
    sample of any other part in it (a body, a thigh, a table top; a neighbouring leg standing on
    the floor gives ~0): the headroom. Below ``HAND_TOP_MIN`` in every direction the hand
    cannot hold the part from its side with its palm at it without touching another part or
    the floor. It is not a proof that no grasp exists: a palm further out, a tilted hand, or
    contacts shared with the other part (the eq. (1)-(2) vote is a plurality) may still hold it.

    Parameters
    ----------
    mesh : Mesh
        The object in the frame where the floor is z = `floor_z`.
    face_parts : (m,) int
    part : int
    floor_z : float
    azimuths : int
    n_samples : int
        Uniform surface samples that stand for the surface (seeded).
    seed : int

    Returns
    -------
    dict
        ``part_z``: the part's height range above the floor; ``radius``: its largest
        horizontal distance from its axis below ``HAND_TOP_MIN``; ``best_headroom`` (None: no
        other part in the best footprint) and its azimuth in degrees; ``fits``: the best
        headroom reaches ``HAND_TOP_MIN``; ``hand_top_min``; ``headroom``: per azimuth.

    Raises
    ------
    InvalidInputError
        For ``face_parts`` that are not one non-negative integer per face, or a part with no
        faces.
    """
    labels, _ = _labels(mesh, face_parts, None)
    if not np.any(labels == part):
        raise InvalidInputError(f"part {part} has no faces")
    points, faces = sample_surface(mesh, n_samples, np.random.default_rng(seed))
    points = points - np.array([0.0, 0.0, floor_z])
    lab = labels[faces]
    mine, other = points[lab == part], points[lab != part]
    if len(mine) == 0:
        mine = mesh.vertices[np.unique(mesh.faces[labels == part])] - [0.0, 0.0, floor_z]
    low = mine[mine[:, 2] <= HAND_TOP_MIN]
    if len(low) == 0:
        low = mine
    axis = low[:, :2].mean(axis=0)
    radius = float(np.linalg.norm(low[:, :2] - axis, axis=1).max())
    rel = other[:, :2] - axis
    heads = np.full(azimuths, np.inf)
    for k in range(azimuths):
        phi = 2.0 * np.pi * k / azimuths
        d = np.array([np.cos(phi), np.sin(phi)])
        along = rel @ d
        aside = rel @ np.array([-d[1], d[0]])
        inside = (along > 0.0) & (along <= radius + _FOOTPRINT_DEPTH) & \
            (np.abs(aside) <= _FOOTPRINT_HALF_WIDTH)
        if inside.any():
            heads[k] = float(other[inside, 2].min())
    best = int(np.argmax(heads))

    def fin(x: float) -> float | None:
        return round(float(x), 4) if np.isfinite(x) else None

    return {"part_z": [round(float(mine[:, 2].min()), 4), round(float(mine[:, 2].max()), 4)],
            "radius": round(radius, 4), "best_headroom": fin(heads[best]),
            "best_azimuth_deg": round(360.0 * best / azimuths, 1),
            "fits": bool(heads[best] >= HAND_TOP_MIN), "hand_top_min": HAND_TOP_MIN,
            "headroom": [fin(h) for h in heads]}


#: :func:`hand_headroom`'s figures: the lowest hand axis over a floor (wrist sphere radius + the
#: 1 mm support margin), the highest point of the hand held there horizontally (the axis plus the
#: larger of the palm's half width and the wrist sphere's radius), and the footprint behind the
#: contact (palm depth, wrist offset, sphere) and either side (the sphere's radius).
HAND_AXIS_MIN = _core.graspmap.WRIST_SPHERE_RADIUS + 0.001
HAND_TOP_MIN = HAND_AXIS_MIN + max(_core.hand.PALM_DIAMETER / 2,
                                   _core.graspmap.WRIST_SPHERE_RADIUS)
_FOOTPRINT_DEPTH = (_core.hand.PALM_Z + _core.graspmap.WRIST_OFFSET
                    + _core.graspmap.WRIST_SPHERE_RADIUS)
_FOOTPRINT_HALF_WIDTH = max(_core.hand.PALM_DIAMETER / 2, _core.graspmap.WRIST_SPHERE_RADIUS)


# ---------------------------------------------------------------------------------------------
# Baseline: OpenRAVE's bounding-box approach rays
# ---------------------------------------------------------------------------------------------


#: OpenRAVE's BarrettWAM manipulator "arm": tool point 0.16 m along +z of link 7 (the hand's
#: mounting face, H's origin), the approach direction +z (src/robots/barrettwam.robot.xml).
OPENRAVE_TOOL_Z = 0.16
#: OpenRAVE's grasper backs the hand out of the target in steps of 5 cm before approaching
#: (plugins/grasper/grasperplanner.h, ``step_size``).
OPENRAVE_BACKUP_STEP = 0.05


@dataclass(frozen=True)
class BaselineOptions:
    """Parameters of the OpenRAVE-style generator (OpenRAVE's defaults for the BarrettWAM).

    ``clearance`` places the stored pregrasp (the planner's start of the straight approach): the
    open hand's highest point that far outside the ray's hit, on the simulated approach line.
    """

    max_grasps: int = 90
    grid: float = 0.02
    padding: float = 0.01
    rolls: tuple[float, ...] = (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi)
    preshapes: tuple[tuple[float, ...], ...] = tuple(map(tuple, OPENRAVE_PRESHAPES))
    standoffs: tuple[float, ...] = (0.0, 0.025)
    clearance: float = 0.01
    shuffle: bool = False
    friction: float = 0.4
    cone_edges: int = 8
    support_wrist: bool = True


def _grid_coords(ext: float, delta: float) -> np.ndarray:
    """OpenRAVE's grid on one side of a box face: from the padded edge -ext in steps of delta up
    to -delta/4, then 0, then delta, 2·delta, ... below ext (computeBoxApproachRays: not
    symmetric about the face's centre unless ext is a multiple of delta)."""
    return np.concatenate([np.arange(-ext, -0.25 * delta, delta), [0.0],
                           np.arange(delta, ext, delta)])


def box_approach_rays(mesh: Mesh, grid: float = 0.02,
                      padding: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Ray origins and directions from a grid on the faces of the padded bounding box.

    OpenRAVE's ``GraspingModel.computeBoxApproachRays``: faces in its order (+z, -z, +y, -y,
    +x, -x), each ray pointing into the box from the face's plane; on each face the first
    in-plane axis (x for the z faces, x for the y faces, y for the x faces) varies fastest and
    each axis's coordinates are OpenRAVE's (:func:`_grid_coords`: from the padded edge).
    """
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    p = 0.5 * (lo + hi)
    e = 0.5 * (hi - lo) + padding
    origins, dirs = [], []
    for axis in (2, 1, 0):
        for sign in (1.0, -1.0):
            a1, a2 = [k for k in (0, 1, 2) if k != axis]
            XX, YY = np.meshgrid(_grid_coords(e[a1], grid), _grid_coords(e[a2], grid),
                                 indexing="xy")
            o = np.tile(p, (XX.size, 1))
            o[:, axis] += sign * e[axis]
            o[:, a1] += XX.ravel()
            o[:, a2] += YY.ravel()
            d = np.zeros_like(o)
            d[:, axis] = -sign
            origins.append(o)
            dirs.append(d)
    return np.vstack(origins), np.vstack(dirs)


def _openrave_frames(direction: np.ndarray, rolls: np.ndarray) -> np.ndarray:
    """Hand rotations (n, 3, 3) for one approach direction (3,) and n rolls, as OpenRAVE's
    grasper orients the hand: the roll about the manipulator direction z_H first, then the
    shortest rotation taking z_H onto the direction (``quatRotateDirection``; a direction
    opposite to z_H turns about x_H made perpendicular to z_H by π)."""
    from scipy.spatial.transform import Rotation

    z = np.array([0.0, 0.0, 1.0])
    d = direction / np.linalg.norm(direction)
    axis = np.cross(z, d)
    s, c = float(np.linalg.norm(axis)), float(z @ d)
    if s > 0.0:
        R0 = Rotation.from_rotvec(axis / s * math.atan2(s, c)).as_matrix()
    elif c < 0.0:
        R0 = Rotation.from_rotvec(np.array([math.pi, 0.0, 0.0])).as_matrix()
    else:
        R0 = np.eye(3)
    Rz = Rotation.from_rotvec(np.outer(rolls, z)).as_matrix()
    return R0[None] @ Rz


def compute_baseline_grasp_map(mesh: Mesh, face_parts: ArrayLike | None = None, *,
                               part_tags: Sequence[str] | None = None,
                               options: BaselineOptions = BaselineOptions(), seed: int = 0,
                               supports: Iterable[Support] | None = None,
                               part_supports: Mapping[int, Iterable[Support]] | None = None,
                               progress: bool = False) -> GraspMap:
    """OpenRAVE's standard generator on the same simulator, up to `max_grasps` per object.

    Grasps are grouped by the part their contacts vote for (eq. 1–2), so the share of grasps
    on each part can be compared with the part-based map. ``stats`` adds the rays, trials and
    time to the cap.

    Each trial is OpenRAVE's grasper: the tool point (:data:`OPENRAVE_TOOL_Z` along z_H) on the
    ray's hit, the hand backed out of the object in :data:`OPENRAVE_BACKUP_STEP` steps, then
    the approach until contact, the standoff and the closing. The stored standoff puts the
    pregrasp on that collision-free approach line with the open hand's highest point
    ``options.clearance`` outside the hit (or nearer the grasp), as for the part-based map.

    OpenRAVE generates a grasp set with every other body disabled, so its map has grasps whose
    hand meets the floor (the planner screens them out). With `supports` the generator keeps
    only grasps that clear where the object stands, so the cap counts usable grasps — a
    superset of what OpenRAVE's first `max_grasps` would leave after the planner's screen: a
    ray/roll/preshape/standoff combination whose open hand at the pregrasp crosses an approach
    support is not tried (the rays from under the object never are), and a closed grasp whose
    hand (closed, or open at the grasp pose on its approach) crosses a support is dropped
    before its quality is evaluated, exactly the tests of the part-based sampler.
    `part_supports` adds supports for the grasps whose contacts vote for a given part (tested
    after the vote, before the quality). The cap then counts only grasps that clear the
    supports. Unlike the part-based sampler the generator's rays, rolls
    and preshapes are fixed (OpenRAVE's), so nothing is biased toward the supports.
    """
    mesh.check()
    labels, tags = _labels(mesh, face_parts, part_tags)
    sup = _supports(supports)
    extra = {int(k): _supports(v) for k, v in (part_supports or {}).items()}
    if options.max_grasps < 1:
        raise InvalidInputError("max_grasps must be positive")
    t0, c0 = time.perf_counter(), time.process_time()
    closing = ClosingOptions()
    # The support test comes before the quality (the 6-D hull is most of a trial's cost).
    closing.evaluate_quality = False
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    diag = float(np.linalg.norm(hi - lo))
    # OpenRAVE's grasper gives up once the hand's box has passed the target's bounding sphere;
    # from a start backed out of the object that is at most its diameter plus the hand's
    # (~0.3 m across, open) beyond the start's distance, which the travel limit covers.
    closing.max_approach = OPENRAVE_TOOL_Z + 2.0 * (diag + 0.3)
    sim = GraspSimulator(mesh, closing, friction=options.friction, cone_edges=options.cone_edges)
    sampler = PartSampler(mesh, labels, seed=seed)
    origins, dirs = box_approach_rays(mesh, options.grid, options.padding)
    hit, points, normals, _ = sim._sim.raycast(origins, dirs, 2.0 * diag + 4 * options.padding)
    hit = np.asarray(hit, dtype=bool)
    points, normals = np.asarray(points)[hit], np.asarray(normals)[hit]
    order = np.arange(len(points))
    if options.shuffle:
        order = np.random.default_rng(seed).permutation(len(points))
    pre = np.asarray(options.preshapes, dtype=np.float64).reshape(-1, 4)
    # OpenRAVE's loop order per ray: roll, preshape, standoff (itertools.product).
    combos = [(r, k, s) for r in options.rolls for k in range(len(pre)) for s in options.standoffs]
    reach = np.array([_hand_reach(q) for q in pre])
    roll = np.array([c[0] for c in combos])
    kidx = np.array([c[1] for c in combos])
    stand = np.array([c[2] for c in combos])
    # The stored pregrasp: the open hand's highest point `clearance` outside the hit (distance
    # of H's origin from the hit along the approach line), for both generators alike.
    pre_dist = reach[kidx] + options.clearance
    bar = _progress_bar(options.max_grasps, "baseline", progress)
    got: dict[int, _Collected] = {}
    kept = trials = fc = dropped = rejected_support = backups = 0
    wrist = options.support_wrist
    for ri in order:
        if kept >= options.max_grasps:
            break
        n = normals[ri]
        R = _openrave_frames(-n, roll)
        # OpenRAVE's start: the tool point on the ray's hit, then backed out of the object in
        # 5 cm steps along the approach line (only the object: the other bodies are disabled
        # while OpenRAVE generates a grasp set).
        dist = np.full(len(combos), OPENRAVE_TOOL_Z)
        for i in range(len(combos)):
            X_i = np.eye(4)
            X_i[:3, :3] = R[i]
            while True:
                X_i[:3, 3] = points[ri] + dist[i] * n
                if not sim.in_collision(X_i, pre[kidx[i]]):
                    break
                dist[i] += OPENRAVE_BACKUP_STEP
                backups += 1
        X = np.tile(np.eye(4), (len(combos), 1, 1))
        X[:, :3, :3] = R
        X[:, :3, 3] = points[ri] + dist[:, None] * n
        Xpre = X.copy()
        Xpre[:, :3, 3] = points[ri] + pre_dist[:, None] * n
        idx = np.arange(len(combos))
        if sup:
            # The pregrasp's open hand must clear where the object stands (the start itself is
            # OpenRAVE's, in a scene of the object alone).
            free = support_margins(Xpre, pre[kidx], None, sup, approach_only=True,
                                   wrist=wrist) >= 0
            dropped += int((~free).sum())
            idx = idx[free]
            if not idx.size:
                continue
        results = sim.simulate_batch(X[idx], pre[kidx[idx]], stand[idx])
        clear = np.ones(len(results), dtype=bool)
        if sup:
            closed = [j for j, r in enumerate(results) if r.status == ClosingStatus.closed]
            if closed:
                Xc = np.array([results[j].X_OH for j in closed])
                qc = np.array([results[j].joints for j in closed])
                dc = np.array([results[j].distal for j in closed])
                ok = (support_margins(Xc, qc, dc, sup, wrist=wrist) >= 0) & (
                    support_margins(Xc, pre[kidx[idx[closed]]], None, sup, approach_only=True,
                                    wrist=wrist) >= 0)
                clear[np.asarray(closed)[~ok]] = False
        for j, r in enumerate(results):
            if kept >= options.max_grasps:
                break
            trials += 1
            if r.status != ClosingStatus.closed:
                continue
            if not clear[j]:
                rejected_support += 1
                continue
            vote = sampler.vote(r.contact_points)
            more = extra.get(int(vote.part), ())
            if more and (float(support_margins(r.X_OH, r.joints, r.distal, more,
                                               wrist=wrist)[0]) < 0
                         or float(support_margins(r.X_OH, r.joints_pre, None, more,
                                                  approach_only=True, wrist=wrist)[0]) < 0):
                rejected_support += 1
                continue
            quality = sim.evaluate(r.contact_points, r.contact_normals)
            if not quality.force_closure:
                continue
            fc += 1
            i = idx[j]
            # The simulated approach was free of the object from the start to the grasp, so the
            # pregrasp on it is too: the stored standoff is the travel back to the pregrasp
            # distance, at most the simulated travel (and at least the planner's 1 cm).
            travel = float(r.standoff)
            back = travel - (dist[i] - pre_dist[i])
            standoff = min(travel, max(back, 0.01))
            got.setdefault(vote.part, _Collected()).add(r, roll[i], stand[i], vote.part,
                                                        vote.share, quality, standoff)
            kept += 1
            bar(kept)
    bar(options.max_grasps)
    blocks = {pid: c.block(pid, tags[pid] if pid < len(tags) else "") for pid, c in got.items()}
    stats = {"seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
             "rays": int(hit.sum()), "rays_cast": int(len(hit)), "trials": trials,
             "force_closure": fc, "kept": kept, "max_grasps": options.max_grasps,
             "reached_cap": kept >= options.max_grasps,
             "kept_per_part": {str(pid): len(c) for pid, c in got.items()},
             "supports": [s.to_dict() for s in sup],
             "part_supports": {str(k): [x.to_dict() for x in v] for k, v in extra.items()},
             "rejected_support_draw": dropped, "rejected_support": rejected_support,
             "start_backups": backups}
    return GraspMap(mesh.content_hash(), tags, blocks, "baseline", stats)


# ---------------------------------------------------------------------------------------------
# Picture (the paper's Fig. 4)
# ---------------------------------------------------------------------------------------------


def render_grasp_map(mesh: Mesh, face_parts: ArrayLike, gmap: GraspMap,
                     path: str | os.PathLike[str], *, per_part: int = 2, max_panels: int = 6,
                     elev: float = 25.0, azim: float | None = None, dpi: int = 110) -> Path:
    """Draw the hand at a few kept grasps (the best of each block) on the object coloured by
    part; one panel per grasp, the hand in grey with its touching fingers darker.

    ``azim`` (degrees) fixes the view; by default each panel looks at its grasp from the side of
    the object the grasp is on (a cup's handle is not hidden behind its body)."""
    from partgrasp.hand import hand_mesh
    from partgrasp.viz import _pyplot, _save_png, draw_mesh, part_colors

    labels = np.asarray(face_parts, dtype=np.int64)
    picks: list[tuple[int, int]] = []
    for pid, b in sorted(gmap.blocks.items()):
        picks += [(pid, i) for i in range(min(per_part, len(b)))]
    picks = picks[:max_panels]
    plt = _pyplot()
    n = max(1, len(picks))
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.0 * cols, 4.0 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    obj_colors = part_colors(labels)
    if not picks:
        draw_mesh(axes[0, 0], mesh, obj_colors, elev=elev, azim=-60.0 if azim is None else azim)
        axes[0, 0].set_title("no grasps kept")
    centre = 0.5 * (mesh.vertices.min(axis=0) + mesh.vertices.max(axis=0))
    for ax, (pid, i) in zip(axes.ravel(), picks):
        b = gmap.blocks[pid]
        hm, links = hand_mesh(b.X_OH[i], b.joints[i], b.distal[i])
        view = azim
        if view is None:
            # matplotlib's camera sits at azimuth atan2(y, x): 70 degrees round from the hand's
            # side of the object (seen from its centre), so that neither the body nor the palm
            # hides the part (-60 when the hand is above the centre).
            d = b.X_OH[i][:2, 3] - centre[:2]
            view = (float(np.degrees(np.arctan2(d[1], d[0]))) + 70.0 if np.hypot(*d) > 1e-9
                    else -60.0)
        both = Mesh(np.vstack([mesh.vertices, hm.vertices]),
                    np.vstack([mesh.faces, hm.faces + mesh.n_vertices]))
        hand_col = np.where(links[:, None] == 0, 0.45, 0.62) * np.ones((len(links), 3))
        draw_mesh(ax, both, np.vstack([obj_colors, hand_col]), elev=elev, azim=view)
        tag = b.tag or f"part {pid}"
        ax.set_title(f"{tag}: ε={b.epsilon[i]:.3f}", fontsize=9)
    fig.suptitle(f"{gmap.method.replace('_', '-')} grasp map: {len(gmap)} grasps", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, path, dpi)


# ---------------------------------------------------------------------------------------------
# Command line: partgrasp graspmap FILE --parts handle,leg --per-part 20 [--png OUT.png]
# ---------------------------------------------------------------------------------------------


#: Longest extent (m) beyond which a mesh file is almost surely not in metres: the hand is
#: 0.2 m long and the WAM reaches about 1 m, and SHREC'07's models come in units of 1-1000.
_PLAUSIBLE_EXTENT = (0.01, 2.0)


def _placed_mesh(mesh: Mesh, up: str | None, scale: float | None,
                 height: float | None) -> Mesh:
    """The mesh as the command line places it: ``up`` turned to +z, centred on its footprint on
    z = 0 (``partgrasp run``'s rule for mesh files), scaled by ``scale`` or to ``height`` m.
    Without any of the three the file's own frame and units (metres) are kept."""
    if up is None and scale is None and height is None:
        return mesh
    from partgrasp.experiments.runner import stand_upright

    V, ext = stand_upright(mesh.vertices, up or "+z")
    if height is not None:
        if not (math.isfinite(height) and height > 0):
            raise InvalidInputError(f"--height must be a positive length in metres, got {height}")
        if not ext[2] > 0:
            raise InvalidInputError(f"{mesh.source}: the mesh has no height along {up or '+z'}")
        scale = height / float(ext[2])
    if scale is not None and not (math.isfinite(scale) and scale > 0):
        raise InvalidInputError(f"--scale must be a positive factor, got {scale}")
    return Mesh(V * (scale if scale is not None else 1.0), mesh.faces, source=mesh.source)


def _check_standing(mesh: Mesh, args: Any) -> None:
    """``--floor`` is the plane z = 0: refused (before any segmentation) unless the object
    stands on it, which a mesh file placed by ``--up`` / ``--scale`` / ``--height`` does."""
    if not args.floor:
        return
    lowest = float(mesh.vertices[:, 2].min())
    # Relative to the object's size: a file's own frame may be in any unit.
    if abs(lowest) > 1e-6 * max(1.0, float(np.ptp(mesh.vertices))):
        raise InvalidInputError(
            f"{args.file}: --floor needs the object standing on z = 0 (its lowest point is at "
            f"z = {lowest:.4g}); give --up (and --scale or --height) to stand it there")


def _object_with_parts(args: Any) -> tuple[Mesh, np.ndarray, tuple[str, ...], str | None]:
    """A mesh with part labels and tags, and its class: a built-in object's ground truth, or a
    mesh file segmented and recognised (paper §III: ``segment`` + ``recognize``, the class
    forced by ``--class``), the way ``partgrasp run`` perceives a config's object."""
    spec, seed = args.file, args.seed
    if spec.startswith("builtin:"):
        from partgrasp.objects import builtin_from_spec

        if (args.object_class or args.up or args.scale is not None or args.height is not None
                or args.exemplars != "builtin"):
            raise InvalidInputError(f"{spec}: --class, --exemplars, --up, --scale and --height "
                                    "are for mesh files; a built-in object comes with its frame "
                                    "and tags")
        obj = builtin_from_spec(spec)
        mesh = Mesh(obj.vertices, obj.faces, source=spec)
        _check_standing(mesh, args)
        return mesh, np.asarray(obj.face_parts), tuple(obj.part_tags), obj.name
    from partgrasp.mesh import load_mesh
    from partgrasp.recognition import _exemplars_option, recognize
    from partgrasp.segmentation import segment

    mesh = _placed_mesh(load_mesh(spec), args.up, args.scale, args.height)
    mesh.check()
    extent = float(np.max(mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)))
    if not _PLAUSIBLE_EXTENT[0] <= extent <= _PLAUSIBLE_EXTENT[1]:
        print(f"partgrasp: warning: {spec} is {extent:.3g} m across as placed; the hand is "
              f"{_core.hand.PALM_DIAMETER:.3f} m wide (give --scale or --height in metres)",
              file=sys.stderr)
    _check_standing(mesh, args)
    seg = segment(mesh, seed=seed)
    rec = recognize(seg, exemplars=_exemplars_option(args.exemplars),
                    override={"class": args.object_class} if args.object_class else None)
    tags = tuple(rec.tag(k) or "" for k in range(seg.n_parts))
    return mesh, np.asarray(seg.face_labels), tags, rec.object_class


def add_cli(subparsers: Any) -> Any:
    """Register ``partgrasp graspmap`` on the CLI's subparsers object."""
    p = subparsers.add_parser(
        "graspmap", help="part-based grasp map (Algorithm 1) or the OpenRAVE-style baseline",
        description="Compute a BarrettHand grasp map for the parts of interest of an object "
                    "(FILE: a mesh file, segmented and recognised on the fly so that its "
                    "parts can be named by tag, or builtin:NAME[?seed=N] with its ground-truth "
                    "part tags). Lengths are metres.")
    p.add_argument("file")
    p.add_argument("--parts", help="comma-separated part tags (e.g. handle,leg) or part ids")
    p.add_argument("--class", dest="object_class",
                   help="mesh file: the object's class, instead of recognising it (the class "
                        "recognised is printed: give it here when it is wrong)")
    p.add_argument("--exemplars", default="builtin",
                   help="mesh file: exemplars recognition compares with: builtin (partgrasp's "
                        "procedural objects, default), none, or a file written by "
                        "ExemplarSet.save (e.g. of your own annotated meshes)")
    p.add_argument("--up", choices=("+x", "-x", "+y", "-y", "+z", "-z"),
                   help="mesh file: its axis pointing up (a minus sign needs '=': --up=-z); "
                        "the object is then stood on z = 0, centred on its footprint")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--scale", type=float, help="mesh file: metres per mesh unit")
    size.add_argument("--height", type=float, help="mesh file: scale it to this height (m)")
    p.add_argument("--floor", action="store_true",
                   help="the object stands on the floor z = 0: every grasp keeps the hand "
                        "(and the WAM wrist) above it")
    p.add_argument("--per-part", type=int, default=20, help="force-closure grasps per part")
    p.add_argument("--max-trials", type=int, default=4000, help="trial budget per part")
    p.add_argument("--baseline", type=int, metavar="N",
                   help="run OpenRAVE's bounding-box generator up to N grasps instead")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", help="save the map (.npz)")
    p.add_argument("--png", help="picture of kept grasps on the object")
    p.add_argument("--json", help="write the map's statistics as JSON")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=_cmd_graspmap)
    return p


def _cmd_graspmap(args: Any) -> int:
    from partgrasp._io import atomic_write_json

    mesh, labels, tags, cls = _object_with_parts(args)
    supports = [Support.floor(np.eye(4))] if args.floor else None
    if cls is not None:
        named = ", ".join(f"{k}={t}" for k, t in enumerate(tags) if t) or "none"
        print(f"{mesh.source}: {cls}, {len(tags)} parts (tagged: {named})")
    if args.baseline is not None:
        gmap = compute_baseline_grasp_map(
            mesh, labels, part_tags=tags, options=BaselineOptions(max_grasps=args.baseline),
            seed=args.seed, supports=supports, progress=not args.quiet)
    else:
        if not args.parts:
            raise InvalidInputError("--parts is required for a part-based map (or use --baseline)")
        parts = [p.strip() for p in args.parts.split(",") if p.strip()]
        gmap = compute_grasp_map(
            mesh, labels, parts, part_tags=tags, seed=args.seed, supports=supports,
            progress=not args.quiet,
            options=PartBasedOptions(per_part=args.per_part, max_trials_per_part=args.max_trials))
    for pid, b in sorted(gmap.blocks.items()):
        eps = f", best ε {b.epsilon[0]:.3f}" if len(b) else ""
        print(f"part {pid} ({b.tag or 'untagged'}): {len(b)} grasps{eps}")
    print(f"{gmap.method}: {len(gmap)} grasps, {gmap.stats['trials']} trials, "
          f"{gmap.stats['seconds']:.2f} s")
    if args.out:
        gmap.save(args.out)
    if args.png:
        render_grasp_map(mesh, labels, gmap, args.png)
    if args.json:
        atomic_write_json(args.json, gmap.stats)
    return 0
