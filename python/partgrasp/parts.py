"""Which part a set of contacts touches: the voting rule of the paper's eq. (1)–(2).

A uniform sample X of the object's surface carries the part label of the face each sample lies on.
Every contact votes for the part of its nearest sample (eq. 1), and the grasped part k* is the part
with most votes (eq. 2). Nearest-sample voting rather than nearest-face lookup is the paper's
choice: it is insensitive to how finely the mesh is triangulated, and a single stray contact on a
neighbouring part cannot outvote the fingers on the intended one. Both the demonstration side
(virtual-hand contacts, §IV-A) and the grasp maps (which part a robot grasp actually touched,
§IV-B) use this one module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from partgrasp._validation import as_vertices, frozen
from partgrasp.errors import InvalidInputError
from partgrasp.mesh import Mesh

__all__ = ["PartSampler", "PartVote", "sample_surface", "vote_part"]


def sample_surface(mesh: Mesh, n: int, rng: np.random.Generator,
                   areas: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points uniform over the surface (area-weighted faces, then uniform barycentric
    coordinates by the square-root trick of Osada et al. 2002).

    Parameters
    ----------
    mesh : Mesh
    n : int
    rng : numpy.random.Generator
        Drawn from in a fixed order (faces, then two uniforms), so a seed fixes the sample.
    areas : (m,) float, optional
        ``mesh.face_areas()`` when the caller has it already.

    Returns
    -------
    points : (n, 3) float
    faces : (n,) int
        The face each point lies on.

    Raises
    ------
    InvalidInputError
        For a mesh of zero area.
    """
    area = mesh.face_areas() if areas is None else areas
    total = float(area.sum())
    if not total > 0:
        raise InvalidInputError("the mesh has zero surface area; nothing to sample")
    face = rng.choice(len(area), size=n, p=area / total)
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    w = np.stack([1 - s, s * (1 - r2), s * r2], axis=1)
    return np.einsum("nk,nkd->nd", w, mesh.vertices[mesh.faces[face]]), face


@dataclass(frozen=True)
class PartVote:
    """Outcome of eq. (1)–(2) for one contact set.

    Attributes
    ----------
    part : int
        The winning part label k* (-1 when there were no contacts).
    votes : dict[int, int]
        Votes per part label.
    contact_parts : (c,) int
        The part each contact voted for.
    share : float
        Fraction of the votes the winner got (0 without contacts).
    """

    part: int
    votes: dict[int, int]
    contact_parts: np.ndarray
    share: float


class PartSampler:
    """A uniform, seeded surface sample X of a mesh with the part label of each sample.

    Build it once per object and reuse it for every grasp (the k-d tree is the precomputation).

    Parameters
    ----------
    mesh : Mesh
        The object, in the frame the contacts will be given in.
    face_labels : (m,) int
        Part label of every face (a segmentation's ``face_labels`` or a ground truth).
    n_samples : int
        Size of X. 10000 samples put hundreds on a cup's handle (about 4% of the area), so sample
        spacing (about 2 mm on a 20 cm object) is far below finger-contact noise.
    seed : int
        Seed of the sampling.
    """

    def __init__(self, mesh: Mesh, face_labels: ArrayLike, n_samples: int = 10000,
                 seed: int = 0) -> None:
        labels = np.asarray(face_labels)
        if labels.shape != (mesh.n_faces,):
            raise InvalidInputError(
                f"face_labels must have one label per face ({mesh.n_faces}), got shape {labels.shape}"
            )
        if n_samples < 1:
            raise InvalidInputError(f"n_samples must be positive, got {n_samples}")
        points, face = sample_surface(mesh, n_samples, np.random.default_rng(seed))
        self.points: np.ndarray = frozen(points, np.float64)
        self.labels: np.ndarray = frozen(labels[face].astype(np.int64), np.int64)
        self._tree = cKDTree(points)

    def distance(self, points: ArrayLike) -> np.ndarray:
        """Distance of each point to its nearest sample of X (same frame as the mesh).

        Parameters
        ----------
        points : (c, 3) float

        Returns
        -------
        (c,) float
        """
        pts = as_vertices(points, "points")
        d, _ = self._tree.query(pts, k=1)
        return np.asarray(d, dtype=np.float64)

    def vote(self, contacts: ArrayLike) -> PartVote:
        """Apply eq. (1)–(2) to contact points given in the mesh's frame.

        Parameters
        ----------
        contacts : (c, 3) float
            Contact positions.

        Returns
        -------
        PartVote
        """
        pts = as_vertices(contacts, "contacts")
        if not np.all(np.isfinite(pts)):
            raise InvalidInputError("contacts contain a non-finite coordinate")
        if len(pts) == 0:
            return PartVote(-1, {}, np.zeros(0, dtype=np.int64), 0.0)
        _, idx = self._tree.query(pts)
        parts = self.labels[idx]
        ids, counts = np.unique(parts, return_counts=True)
        # Ties go to the smaller label so the result does not depend on contact order.
        winner = int(ids[np.argmax(counts)])
        votes = {int(i): int(c) for i, c in zip(ids, counts)}
        return PartVote(winner, votes, parts, votes[winner] / len(pts))


def vote_part(mesh: Mesh, face_labels: ArrayLike, contacts: ArrayLike, n_samples: int = 10000,
              seed: int = 0) -> PartVote:
    """One-off eq. (1)–(2); build a :class:`PartSampler` instead when voting many contact sets."""
    return PartSampler(mesh, face_labels, n_samples, seed).vote(contacts)
