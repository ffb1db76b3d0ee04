"""The BarrettHand BH8-280: kinematics, collision boxes, URDF, and closing on an object.

The model lives in the C++ core (``partgrasp._core.hand``); this module gives it a Python face.

Frames and joints (shared with the planner)
-------------------------------------------
Hand frame H: origin at the centre of the mounting face, +z the palm normal (the approach
direction), +x from the F1/F2 side of the palm toward F3; H is the WAM's DH frame 7. The palm
surface is the plane ``z = PALM_Z``. Joints are ``(spread, θ1, θ2, θ3)`` in radians: spread in
[0, π] shared by F1 and F2, proximal angles in [0, 140°]; θ = 0 is the finger extended flat
(radially outward in the palm plane), 90° points it along +z, 140° leans it over the palm. Distal
links follow θ/3 + 42° until a blocked proximal link lets them close on alone
(TorqueSwitch breakaway).

Closing (paper §IV-B, Algorithm 1 lines 8–10) uses Bullet collision queries, not a dynamics
simulation: the object is a static BVH triangle mesh, each link a box moved kinematically; the
hand approaches along +z_H until any link touches, backs off by the palm offset, then each
finger closes in 5° steps with bisection to 0.1° onto first contact. Contacts carry the object's
inward face normals and go to the wrench-space quality (:mod:`partgrasp.grasp`).

Examples
--------
>>> import numpy as np
>>> from partgrasp.hand import collision_boxes, PALM_Z
>>> boxes = collision_boxes(np.zeros(4))         # seven boxes, palm first
>>> round(boxes[0].top_z, 3) == round(PALM_Z, 3)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from partgrasp import _core
from partgrasp.errors import InvalidInputError
from partgrasp.mesh import Mesh

__all__ = [
    "A1",
    "A2",
    "A3",
    "AW",
    "DISTAL_MAX",
    "DISTAL_OFFSET",
    "LINK_NAMES",
    "PALM_Z",
    "PROXIMAL_MAX",
    "SPREAD_MAX",
    "ClosingOptions",
    "ClosingResult",
    "ClosingStatus",
    "GraspSimulator",
    "LinkBox",
    "collision_boxes",
    "coupled_distal",
    "hand_mesh",
    "urdf_path",
    "urdf_text",
]

_h = _core.hand
PALM_Z: float = _h.PALM_Z
A1: float = _h.A1
A2: float = _h.A2
A3: float = _h.A3
AW: float = _h.AW
DISTAL_OFFSET: float = _h.DISTAL_OFFSET
DISTAL_MAX: float = _h.DISTAL_MAX
PROXIMAL_MAX: float = _h.PROXIMAL_MAX
SPREAD_MAX: float = _h.SPREAD_MAX
LINK_NAMES: tuple[str, ...] = tuple(_h.link_name(i) for i in range(_h.N_LINKS))

ClosingOptions = _h.ClosingOptions
ClosingResult = _h.ClosingResult
ClosingStatus = _h.ClosingStatus


@dataclass(frozen=True)
class LinkBox:
    """One collision box of the hand.

    Attributes
    ----------
    link : int
        Index into :data:`LINK_NAMES`.
    X_HB : (4, 4) float
        Box centre frame in H (box x along the link, z its inner, closing side).
    half_extents : (3,) float
        Half sizes along the box axes, metres.
    """

    link: int
    X_HB: np.ndarray
    half_extents: np.ndarray

    @property
    def name(self) -> str:
        return LINK_NAMES[self.link]

    @property
    def top_z(self) -> float:
        """Highest z in H of the box (for the palm: the palm surface)."""
        corners = self.corners()
        return float(corners[:, 2].max())

    def corners(self) -> np.ndarray:
        """(8, 3) corners in H."""
        s = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float)
        local = (2.0 * s - 1.0) * self.half_extents
        return local @ self.X_HB[:3, :3].T + self.X_HB[:3, 3]


def _joints(joints: ArrayLike, name: str = "joints") -> np.ndarray:
    q = np.asarray(joints, dtype=np.float64)
    if q.shape != (4,):
        raise InvalidInputError(
            f"{name} must have shape (4,) (spread, θ1, θ2, θ3), got {q.shape}")
    return q


def coupled_distal(joints: ArrayLike) -> np.ndarray:
    """Distal angles θk/3 + 42° (3,) of a joint vector (4,)."""
    return np.asarray(_h.coupled_distal(_joints(joints)))


def collision_boxes(joints: ArrayLike, distal: ArrayLike | None = None) -> list[LinkBox]:
    """The hand's seven collision boxes in H for a joint vector.

    Parameters
    ----------
    joints : (4,) float
        (spread, θ1, θ2, θ3), radians.
    distal : (3,) float, optional
        Distal angles relative to the proximal links; the coupled θ/3 + 42° when omitted.

    Returns
    -------
    list of LinkBox
        Palm, F1 proximal, F1 distal, F2 proximal, F2 distal, F3 proximal, F3 distal.
    """
    q = _joints(joints)
    d = None if distal is None else np.asarray(distal, dtype=np.float64).reshape(3)
    return [LinkBox(int(link), np.asarray(X), np.asarray(h))
            for link, X, h in _h.collision_boxes(q, d)]


_BOX_FACES = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                       [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])


def hand_mesh(X_OH: ArrayLike, joints: ArrayLike,
              distal: ArrayLike | None = None) -> tuple[Mesh, np.ndarray]:
    """The hand's boxes as one triangle mesh in the object frame (for pictures).

    Returns
    -------
    mesh : Mesh
        Eight vertices and twelve faces per link (not one closed surface: boxes overlap).
    face_links : (m,) int
        The link of every face.
    """
    X = np.asarray(X_OH, dtype=np.float64).reshape(4, 4)
    verts, faces, links = [], [], []
    for i, box in enumerate(collision_boxes(joints, distal)):
        c = box.corners() @ X[:3, :3].T + X[:3, 3]
        verts.append(c)
        faces.append(_BOX_FACES + 8 * i)
        links.append(np.full(12, box.link))
    return Mesh(np.vstack(verts), np.vstack(faces)), np.concatenate(links)


def urdf_text() -> str:
    """The hand's URDF, generated from the C++ model (the shipped file is the same text)."""
    return str(_h.urdf())


def urdf_path() -> Path:
    """Path of the URDF shipped in the package (``partgrasp/data/barrett_bh8_280.urdf``)."""
    return Path(str(resources.files("partgrasp") / "data" / "barrett_bh8_280.urdf"))


class GraspSimulator:
    """An object in a Bullet collision world, for approaching and closing the hand on it.

    Parameters
    ----------
    mesh : Mesh
        The object in its frame O; must be watertight and outward-oriented.
    options : ClosingOptions, optional
        Step sizes and contact tolerances.
    friction : float
        Coulomb coefficient of the contacts (OpenRAVE's default 0.4).
    cone_edges : int
        Edges of each linearised friction cone (OpenRAVE's default 8).

    Notes
    -----
    Torques are taken about the object's volume centroid and normalised by its largest vertex
    distance from it. Not thread-safe; build one per thread.
    """

    def __init__(self, mesh: Mesh, options: ClosingOptions | None = None, *,
                 friction: float = 0.4, cone_edges: int = 8) -> None:
        self.mesh = mesh
        self.options = options if options is not None else ClosingOptions()
        self._sim = _h.GraspSimulator(mesh.vertices, mesh.faces, self.options, friction,
                                      cone_edges)

    @property
    def friction(self) -> float:
        return float(self._sim.friction)

    @property
    def cone_edges(self) -> int:
        return int(self._sim.cone_edges)

    @property
    def center(self) -> np.ndarray:
        """(3,) torque origin: the object's volume centroid."""
        return np.asarray(self._sim.center)

    @property
    def torque_scale(self) -> float:
        return float(self._sim.torque_scale)

    def evaluate(self, contact_points: ArrayLike, contact_normals: ArrayLike) -> Any:
        """Quality (force closure, ε, volume) of contacts (c, 3) with inward normals (c, 3),
        with this simulator's friction, cone edges, centre and torque scale."""
        return _core.grasp.evaluate_contacts(
            np.ascontiguousarray(contact_points, dtype=np.float64).reshape(-1, 3),
            np.ascontiguousarray(contact_normals, dtype=np.float64).reshape(-1, 3),
            self.friction, self.cone_edges, self.center, self.torque_scale)

    def simulate(self, X_OH_start: ArrayLike, joints_pre: ArrayLike,
                 offset: float = 0.0) -> ClosingResult:
        """Approach along +z_H from `X_OH_start` (4, 4), back off `offset` m, close, evaluate."""
        return self._sim.simulate(np.asarray(X_OH_start, dtype=np.float64),
                                  _joints(joints_pre, "joints_pre"), float(offset))

    def simulate_batch(self, X_OH_start: ArrayLike, joints_pre: ArrayLike,
                       offsets: ArrayLike) -> list[ClosingResult]:
        """:meth:`simulate` for n trials: (n, 4, 4), (n, 4), (n,); the GIL is released."""
        return self._sim.simulate_batch(np.asarray(X_OH_start, dtype=np.float64),
                                        np.asarray(joints_pre, dtype=np.float64),
                                        np.asarray(offsets, dtype=np.float64))

    def close(self, X_OH: ArrayLike, joints_pre: ArrayLike) -> ClosingResult:
        """Close at a fixed hand pose (4, 4) from `joints_pre` (4,) and evaluate."""
        return self._sim.close(np.asarray(X_OH, dtype=np.float64),
                               _joints(joints_pre, "joints_pre"))

    def contacts(self, X_OH: ArrayLike, joints: ArrayLike, distal: ArrayLike | None = None,
                 max_distance: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contacts of the hand at a fixed configuration, nothing moved: points (c, 3), inward
        normals (c, 3) and link indices (c,) of every link within `max_distance` (default the
        closing's ``contact_distance``) of the object, as the closing reports them."""
        d = None if distal is None else np.asarray(distal, dtype=np.float64).reshape(3)
        points, normals, links = self._sim.contacts(np.asarray(X_OH, dtype=np.float64),
                                                    _joints(joints), d, max_distance)
        return np.asarray(points), np.asarray(normals), np.asarray(links)

    def in_collision(self, X_OH: ArrayLike, joints: ArrayLike,
                     distal: ArrayLike | None = None) -> bool:
        """Whether any link of the hand touches the object."""
        d = None if distal is None else np.asarray(distal, dtype=np.float64).reshape(3)
        return bool(self._sim.in_collision(np.asarray(X_OH, dtype=np.float64), _joints(joints),
                                           d))
