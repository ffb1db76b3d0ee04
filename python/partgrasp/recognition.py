"""Object recognition by graph matching against the ontology's prototypes (paper §III-A).

The part graph of a segmented object is matched with PATH (:mod:`partgrasp.matching`) to the
prototype of every class; the class is the prototype at the smallest matching cost, and the
permutation found carries the prototype's part tags onto the object's parts.

The paper's match is purely structural, ‖A − Π P Πᵀ‖²_F, and it names the weakness that follows:
classes whose part graphs coincide (a plier and a table are both a centre with four branches) cannot
be told apart. Here the matched function also compares the parts' geometry, the "labelled graph
matching" term of PATH: with node attributes x = (share of the surface, log elongation, mean μ)
normalised by the scales in :data:`ATTRIBUTE_SCALES`, matching object part i to prototype part j
costs the mean absolute difference of their attributes, and leaving a part unmatched (a dummy
node) costs its share of the surface over :data:`DELETION_AREA`. The structural and geometric terms
are mixed with weight α (:func:`recognize`). A table's top covers half its surface and its legs are
thin; a plier's centre is small and its handles are long: the geometric term separates them.

Beside the predefined prototypes, an :class:`ExemplarSet` holds the part graphs of segmented
training models with their classes; with one, a class's score is the smallest cost over its
prototype and its exemplars (nearest neighbour). Exemplars are fitted data: a benchmark that uses
them must never score a model with exemplars built from that same model (the recognition benchmark
holds each model out of the exemplars it is scored with).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp._validation import frozen
from partgrasp.descriptors import descriptor_distance
from partgrasp.errors import InvalidInputError
from partgrasp.matching import match_graphs
from partgrasp.ontology import Ontology, PrototypeGraph, default_ontology, on_loop
from partgrasp.parts import sample_surface
from partgrasp.segmentation import Segmentation

__all__ = [
    "ATTRIBUTE_SCALES",
    "DELETION_AREA",
    "ClassScore",
    "DESCRIPTOR_VERTICES",
    "EQUIVALENT_AREA_RATIO",
    "ExemplarSet",
    "GRAPH_CHANNEL",
    "KERNEL_GAMMAS",
    "KERNEL_LAMBDAS",
    "KernelClassifier",
    "LOOP_PENALTY",
    "builtin_exemplars",
    "channel_distances",
    "fit_kernel_classifier",
    "intrinsic_descriptors",
    "intrinsic_descriptors_of",
    "PartAnnotation",
    "PartGraph",
    "Recognition",
    "match_part_graphs",
    "part_graph",
    "recognize",
    "select_channels",
    "shape_descriptors",
    "TWIN_TOLERANCE",
]

ATTRIBUTE_SCALES: tuple[float, float, float] = (0.1, float(np.log(2.0)), 0.2)
"""Differences of (area share, log elongation, mean μ) that cost 1: a tenth of the surface, a
factor of two in elongation, a fifth of μ's range. Set from what distinguishes parts by eye (a leg
from a top), not fitted to data."""

DELETION_AREA: float = 0.05
"""Leaving unmatched a part of this share of the surface costs as much as one unit attribute
difference: spurious slivers are cheap to drop, a missing table top is not."""

_COST_CAP = 3.0  # one wildly different attribute must not outweigh the other two entirely


@dataclass(frozen=True)
class PartGraph:
    """What recognition sees of a segmented object.

    Attributes
    ----------
    adjacency : (k, k) float
        Junction counts between parts.
    attributes : (k, 3) float
        Per part: share of the surface, elongation, mean normalised μ.
    cycle_rank : int
        Independent loops of the part graph.
    label : str
        Provenance (a file name) for messages.
    descriptors : dict of str to (k,) float
        Whole-shape histograms that exemplar matching compares besides the graph:
        ``mu_hist``, the area-weighted histogram of μ (Hilaga et al. 2001) and ``d2``, the
        shape distribution of distances between surface points scaled by their mean (Osada et
        al. 2002). Both are invariant to pose and scale; μ also to bending. Beside them the
        intrinsic descriptors of :mod:`partgrasp.descriptors` (:func:`intrinsic_descriptors`:
        geodesic distributions, ShapeDNA, heat-kernel and GPS histograms, global scalars) and
        ``sdf_hist``, the area-weighted histogram of CGAL's shape diameter function. Empty for
        graphs built by hand.
    """

    adjacency: np.ndarray
    attributes: np.ndarray
    cycle_rank: int = 0
    label: str = ""
    descriptors: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        a = np.asarray(self.adjacency, dtype=np.float64)
        x = np.asarray(self.attributes, dtype=np.float64)
        if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
            raise InvalidInputError(
                f"part graph {self.label or ''}: adjacency must be a non-empty square matrix, "
                f"got shape {a.shape}".replace("  ", " ")
            )
        if x.shape != (a.shape[0], 3):
            raise InvalidInputError(
                f"part graph {self.label}: attributes must have shape ({a.shape[0]}, 3), got {x.shape}"
            )
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(x))):
            raise InvalidInputError(f"part graph {self.label}: non-finite adjacency or attributes")
        object.__setattr__(self, "adjacency", frozen(a, np.float64))
        object.__setattr__(self, "attributes", frozen(x, np.float64))
        desc = {}
        for name, h in dict(self.descriptors).items():
            arr = np.asarray(h, dtype=np.float64)
            if arr.ndim != 1 or not np.all(np.isfinite(arr)):
                raise InvalidInputError(f"part graph {self.label}: descriptor {name!r} must be a finite (k,) array")
            desc[name] = frozen(arr, np.float64)
        object.__setattr__(self, "descriptors", desc)

    @property
    def n_parts(self) -> int:
        return int(self.adjacency.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form; :meth:`from_dict` inverts it."""
        return {"label": self.label, "cycle_rank": self.cycle_rank,
                "adjacency": self.adjacency.tolist(), "attributes": self.attributes.tolist(),
                "descriptors": {k: v.tolist() for k, v in self.descriptors.items()}}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "part graph") -> PartGraph:
        """Build from :meth:`to_dict` output; errors name ``where``."""
        try:
            return cls(np.asarray(d["adjacency"], dtype=np.float64),
                       np.asarray(d["attributes"], dtype=np.float64),
                       int(d.get("cycle_rank", 0)), str(d.get("label", "")),
                       dict(d.get("descriptors", {})))
        except KeyError as exc:
            raise InvalidInputError(f"{where}: missing field {exc.args[0]!r}") from None
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{where}: {exc}") from None


def part_graph(segmentation: Segmentation, *, descriptors: bool = True) -> PartGraph:
    """The part graph and part attributes of a segmentation.

    Mean μ is area-weighted over each part's faces (μ at a face = mean of its corners).
    With ``descriptors`` (default) the whole-shape descriptors are computed too
    (:func:`shape_descriptors` and :func:`intrinsic_descriptors`, about a second on a large mesh);
    recognition against prototypes alone does not need them.

    Raises
    ------
    InvalidInputError
        For a segmentation without parts.
    """
    if segmentation.n_parts == 0:
        raise InvalidInputError("cannot recognise an object whose segmentation has no parts")
    mesh = segmentation.mesh
    area = mesh.face_areas()
    mu_face = segmentation.mu[mesh.faces].mean(axis=1)
    labels = segmentation.face_labels
    k = segmentation.n_parts
    part_area = np.bincount(labels, weights=area, minlength=k)
    part_mu = np.bincount(labels, weights=area * mu_face, minlength=k) / np.maximum(part_area, 1e-300)
    attrs = np.column_stack([
        [p.relative_area for p in segmentation.parts],
        [p.elongation for p in segmentation.parts],
        part_mu,
    ])
    desc = shape_descriptors(mesh, segmentation.mu, areas=area) if descriptors else {}
    if descriptors:
        desc.update(intrinsic_descriptors(mesh))
    return PartGraph(segmentation.adjacency().astype(np.float64), attrs, segmentation.cycle_rank,
                     str(mesh.source or ""), desc)


DESCRIPTOR_VERTICES = 3000
"""Vertex budget of the copy the intrinsic descriptors are computed on: discrete geodesics and
spectra then see alike resolutions on every model, and the eigen-solve stays well under a second."""

SDF_VERTICES = 1500
"""Vertex budget of the copy CGAL's shape diameter function is computed on (its ray casting
costs a few seconds at 3,000 vertices on this project's 2-core machine)."""


def intrinsic_descriptors(mesh: Any, *, seed: int = 0) -> dict[str, np.ndarray]:
    """The descriptors of :mod:`partgrasp.descriptors` on a copy decimated to
    :data:`DESCRIPTOR_VERTICES` (topology-preserving, so the genus is kept)."""
    from partgrasp.mesh import simplify
    from partgrasp.descriptors import compute_descriptors

    work = _descriptor_copy(mesh)
    out = compute_descriptors(work.vertices, work.faces, seed=seed)
    # Shape diameter function (CGAL, the segmentation baseline's): local thickness, unchanged by
    # bending; CGAL post-processes it to [0, 1] per mesh, so the histogram is scale-free.
    from partgrasp import _core

    # CGAL's SDF casts 25 rays per face: the costliest descriptor, so on a coarser copy.
    coarse = work
    if work.n_vertices > SDF_VERTICES:
        coarse = simplify(work, vertices=SDF_VERTICES).mesh
    sdf = np.asarray(_core.baselines.shape_diameter_function(coarse.vertices, coarse.faces))
    fa = coarse.face_areas()
    h = np.histogram(np.clip(sdf, 0.0, 1.0), bins=HISTOGRAM_BINS, range=(0.0, 1.0), weights=fa)[0]
    out["sdf_hist"] = h / max(float(h.sum()), 1e-300)
    return out


def _descriptor_copy(mesh: Any) -> Any:
    from partgrasp.mesh import simplify

    if mesh.n_vertices > DESCRIPTOR_VERTICES:
        return simplify(mesh, vertices=DESCRIPTOR_VERTICES).mesh
    return mesh


def intrinsic_descriptors_of(mesh: Any, names: Sequence[str], *,
                             seed: int = 0) -> dict[str, np.ndarray]:
    """Only the named descriptors of :func:`intrinsic_descriptors`, computed the same way (same
    decimated copy, same seed): how a cache made before a descriptor existed is completed.

    Raises
    ------
    InvalidInputError
        For a name :func:`intrinsic_descriptors` does not compute.
    """
    from partgrasp import descriptors as d

    wanted = list(dict.fromkeys(names))
    groups: list[tuple[tuple[str, ...], Callable[..., dict[str, np.ndarray]]]] = [
        (("g2", "g2_area", "ecc_hist"), d.geodesic_descriptors),
        (("shape_dna", "hks_hist", "gps_d2"), d.spectral_descriptors),
        (("axial", "axial_profile"), d.axial_descriptors),
    ]
    known = {n for g, _ in groups for n in g} | {"scalars", "sdf_hist"}
    unknown = [n for n in wanted if n not in known]
    if unknown:
        raise InvalidInputError(f"intrinsic_descriptors_of: unknown descriptor(s) "
                                f"{', '.join(unknown)} (known: {', '.join(sorted(known))})")
    if "sdf_hist" in wanted:
        return {n: v for n, v in intrinsic_descriptors(mesh, seed=seed).items() if n in wanted}
    work = _descriptor_copy(mesh)
    out: dict[str, np.ndarray] = {}
    for group, fn in groups:
        if any(n in wanted for n in group):
            out.update({n: v for n, v in fn(work.vertices, work.faces, seed=seed).items()
                        if n in wanted})
    if "scalars" in wanted:
        out["scalars"] = d.global_scalars(work.vertices, work.faces)
    return out


HISTOGRAM_BINS = 32


def shape_descriptors(mesh: Any, mu: np.ndarray, *, n_points: int = 3000, n_pairs: int = 20000,
                      seed: int = 0, areas: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The whole-shape histograms of :attr:`PartGraph.descriptors` (seeded, so repeatable).

    Parameters
    ----------
    mesh : Mesh
    mu : (n,) float
        The normalised integral geodesic at the vertices.
    areas : (m,) float, optional
        ``mesh.face_areas()`` when the caller has it already.
    """
    area = mesh.face_areas() if areas is None else areas
    total = float(area.sum())
    mu_hist = np.histogram(np.asarray(mu)[mesh.faces].mean(axis=1), bins=HISTOGRAM_BINS,
                           range=(0.0, 1.0), weights=area)[0] / max(total, 1e-300)
    rng = np.random.default_rng(seed)
    pts, _ = sample_surface(mesh, n_points, rng, area)
    i, j = rng.integers(0, n_points, n_pairs), rng.integers(0, n_points, n_pairs)
    d = np.linalg.norm(pts[i] - pts[j], axis=1)
    # Distances over their mean: scale-free; 3 mean distances cover every shape's range.
    d2 = np.histogram(d / max(float(d.mean()), 1e-300), bins=HISTOGRAM_BINS, range=(0.0, 3.0))[0]
    return {"mu_hist": mu_hist, "d2": d2 / max(d2.sum(), 1)}


def _normalised(x: np.ndarray) -> np.ndarray:
    s = np.asarray(ATTRIBUTE_SCALES)
    return np.column_stack([x[:, 0] / s[0], np.log(np.maximum(x[:, 1], 1.0)) / s[1], x[:, 2] / s[2]])


@dataclass(frozen=True)
class _Match:
    permutation: np.ndarray  # object part -> node of the other graph, -1 unmatched
    structural: float
    geometric: float
    score: float


MATCH_OPTIONS: dict[str, float] = {"fw_tol": 1e-2}
"""PATH settings for recognition: a 1% Frank-Wolfe duality gap rather than matching's default
0.1% cuts the iterations fivefold on part graphs; the permutations found barely change."""


def match_part_graphs(obj: PartGraph, other: PartGraph | PrototypeGraph,
                      alpha: float = 0.5) -> _Match:
    """Match an object's part graph to a prototype or another part graph (PATH + attributes).

    Returns the permutation (object part → node, −1 for unmatched), the structural distance
    ‖A − Π P Πᵀ‖²_F, the geometric cost (matched attribute differences plus deleted parts) and the
    score (1 − α)·structural + α·geometric that classes are ranked by.
    """
    return _match(obj, other, alpha)


LOOP_PENALTY = 1e3
"""Node cost added, in the tagging match, to giving a ``loop = true`` prototype part to an object
part on no loop, or a member of an equivalence class to a part unlike its other members (see
:data:`EQUIVALENT_AREA_RATIO`): far above any attribute (≤ 3) or deletion (≤ 20) cost, so it acts
as a constraint wherever the object has another part to give instead."""

EQUIVALENT_AREA_RATIO = 4.0
"""Parts of one equivalence class (a table's four legs, a human's arms) are alike: in the tagging
match an object part more than this factor larger or smaller (by area share) than the median of
the parts given that class is not one of them. A factor of four is far outside what the legs of
one table or animal differ by, and far inside what separates a leg from a top or a torso."""

_EQUIVALENCE_ROUNDS = 3  # re-matches for equivalence outliers (each forbids what it found)

TWIN_TOLERANCE = 0.1
"""Two leaves of the part graph hanging from the same part whose attributes (in the units of
:data:`ATTRIBUTE_SCALES`) all differ by less than this are twins -- a pair of legs, of arms, the
mirror images a symmetric object is made of -- and get one equivalence class in the tagging
match. The SHREC'07 dev fourlegs' leg pairs differ by 0.01-0.03 units; a leg and a tail or a head
by 0.3 and more."""


def _node_costs(xa: np.ndarray, xb: np.ndarray) -> np.ndarray:
    """(n, m) cost of matching each row of attributes ``xa`` to each row of ``xb``: the mean over
    the three attributes of their difference in the units of :data:`ATTRIBUTE_SCALES`, each
    capped at :data:`_COST_CAP` (the node term of the labelled match, :func:`_match`)."""
    a, b = _normalised(np.asarray(xa)), _normalised(np.asarray(xb))
    return np.minimum(np.abs(a[:, None, :] - b[None, :, :]), _COST_CAP).mean(axis=2)


def _match(obj: PartGraph, other: PartGraph | PrototypeGraph, alpha: float,
           extra: np.ndarray | None = None, fold_deletion: bool = True) -> _Match:
    """:func:`match_part_graphs`, with ``extra`` (n, m) added to the node costs PATH minimises
    (not to the reported geometric cost), and without deletion costs in what PATH minimises when
    not ``fold_deletion``."""
    A = obj.adjacency
    B = other.adjacency
    n, m = A.shape[0], B.shape[0]
    C = _node_costs(obj.attributes, other.attributes)
    del_a = obj.attributes[:, 0] / DELETION_AREA
    del_b = other.attributes[:, 0] / DELETION_AREA
    # Only the larger graph's nodes can be left unmatched (the smaller is padded with dummies,
    # whose cost column is zero): fold the deletion cost into C so that matching a node costs
    # C − del; up to the constant Σ del, the minimised cost is then matched C plus deleted del.
    if not fold_deletion:
        C_eff = C
    elif n > m:
        C_eff = C - del_a[:, None]
    elif m > n:
        C_eff = C - del_b[None, :]
    else:
        C_eff = C
    if extra is not None:
        C_eff = C_eff + extra
    res = match_graphs(A, B, C_eff, alpha, **MATCH_OPTIONS)
    perm = np.asarray(res.permutation)
    matched = perm >= 0
    geometric = float(C[np.flatnonzero(matched), perm[matched]].sum())
    if n > m:
        geometric += float(del_a[~matched].sum())
    elif m > n:
        unmatched = np.setdiff1d(np.arange(m), perm[matched])
        geometric += float(del_b[unmatched].sum())
    score = (1 - alpha) * res.distance + alpha * geometric
    return _Match(perm, float(res.distance), geometric, float(score))


KERNEL_GAMMAS: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 4.0)
"""Kernel widths :func:`fit_kernel_classifier` chooses from: at the training set's median fused
distance the kernel is exp(-1/γ), from 0.02 (only near neighbours count) to 0.78 (nearly every
exemplar counts). The grid is fixed a priori; the choice within it is made by leave-one-out on
the training exemplars."""

KERNEL_LAMBDAS: tuple[float, ...] = (1e-3, 1e-2, 1e-1, 1.0)
"""Ridge terms :func:`fit_kernel_classifier` chooses from (the kernel's diagonal is 1)."""


@dataclass(frozen=True)
class KernelClassifier:
    """Kernel ridge regression over the exemplars' fused channel distances.

    A regularised least-squares classifier (one-vs-rest targets +1 / −1/(C−1), Rifkin &
    Lippert 2007; LS-SVM, Suykens & Vandewalle 1999) on the kernel
    K(a, b) = exp(−d̄(a, b)/γ), where d̄ is the mean over :attr:`channels` of the symmetrised
    distance (d(a, b) + d(b, a))/2 divided by that channel's median over the training pairs
    (:attr:`scales`). Unlike the nearest neighbour it weighs every exemplar of a class, so a
    class whose few members are each unlike the others (SHREC'07's vases: an amphora, a vase on
    a plinth, a flask, a kylix, a jug) is still pulled together by what they share. Fitted by
    :func:`fit_kernel_classifier`; an :class:`ExemplarSet` carries one for :func:`recognize`.

    Attributes
    ----------
    channels : tuple of str
    scales : (c,) float
        Per channel, the median symmetrised distance over the training pairs.
    gamma, lam : float
        Kernel width and ridge term.
    classes : tuple of str
        The classes, in the column order of :attr:`coef`.
    coef : (n, C) float
        Dual coefficients, one row per exemplar of the set it was fitted on.
    loo_accuracy : float
        Leave-one-out accuracy on the training exemplars at (gamma, lam).
    """

    channels: tuple[str, ...]
    scales: np.ndarray
    gamma: float
    lam: float
    classes: tuple[str, ...]
    coef: np.ndarray
    loo_accuracy: float = float("nan")

    def __post_init__(self) -> None:
        object.__setattr__(self, "channels", tuple(str(c) for c in self.channels))
        object.__setattr__(self, "classes", tuple(str(c) for c in self.classes))
        scales = np.asarray(self.scales, dtype=np.float64)
        coef = np.asarray(self.coef, dtype=np.float64)
        if not self.channels or scales.shape != (len(self.channels),):
            raise InvalidInputError("kernel classifier: needs one scale per channel "
                                    f"({len(self.channels)} channels, scales {scales.shape})")
        if coef.ndim != 2 or coef.shape[1] != len(self.classes) or len(self.classes) < 2:
            raise InvalidInputError(f"kernel classifier: coef must have shape (n, "
                                    f"{len(self.classes)}) for two or more classes, got "
                                    f"{coef.shape}")
        if not (np.all(np.isfinite(scales)) and np.all(scales > 0) and np.all(np.isfinite(coef))
                and self.gamma > 0 and self.lam > 0):
            raise InvalidInputError("kernel classifier: scales, gamma and lam must be positive, "
                                    "coef finite")
        object.__setattr__(self, "scales", frozen(scales, np.float64))
        object.__setattr__(self, "coef", frozen(coef, np.float64))
        object.__setattr__(self, "gamma", float(self.gamma))
        object.__setattr__(self, "lam", float(self.lam))

    def decision(self, table: np.ndarray) -> np.ndarray:
        """Decision value per class (higher is better) of one query.

        Parameters
        ----------
        table : (n, c) float
            The query's symmetrised distance to every exemplar, per channel; NaN (a descriptor
            one side lacks) counts as typical (the channel's median).
        """
        t = np.asarray(table, dtype=np.float64)
        if t.shape != (self.coef.shape[0], len(self.channels)):
            raise InvalidInputError(f"kernel classifier: expected distances of shape "
                                    f"{(self.coef.shape[0], len(self.channels))}, got {t.shape}")
        return _kernel_of(_mean_scaled(t, self.scales), self.gamma) @ self.coef

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form; :meth:`from_dict` inverts it."""
        return {"kind": "kernel_ridge", "channels": list(self.channels),
                "scales": self.scales.tolist(), "gamma": self.gamma, "lambda": self.lam,
                "classes": list(self.classes), "coef": self.coef.tolist(),
                "loo_accuracy": self.loo_accuracy}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "classifier") -> KernelClassifier:
        """Build from :meth:`to_dict` output; errors name ``where``."""
        if not isinstance(d, Mapping) or d.get("kind") != "kernel_ridge":
            raise InvalidInputError(f"{where}: kind must be 'kernel_ridge'")
        try:
            return cls(tuple(d["channels"]), np.asarray(d["scales"], dtype=np.float64),
                       float(d["gamma"]), float(d["lambda"]), tuple(d["classes"]),
                       np.asarray(d["coef"], dtype=np.float64),
                       float(d.get("loo_accuracy", float("nan"))))
        except KeyError as exc:
            raise InvalidInputError(f"{where}: missing field {exc.args[0]!r}") from None
        except InvalidInputError as exc:
            raise InvalidInputError(f"{where}: {exc}") from None
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{where}: {exc}") from None


def _mean_scaled(table: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """Mean over the last axis of distances over their channel's scale (NaN: 1, typical)."""
    r = table / scales
    return np.where(np.isnan(r), 1.0, r).mean(axis=-1)


def _kernel_of(fused: np.ndarray, gamma: float) -> np.ndarray:
    return np.exp(-fused / gamma)


def _ridge_held_out(K: np.ndarray, target: np.ndarray,
                    lam: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Leave-one-out predictions of kernel ridge regression and the dual coefficients.

    With G = (K + λI)⁻¹ and α = G t, the fit without row i predicts t_i − α_i / G_ii for row i
    (the closed form of the hat matrix). None when K + λI is singular (an indefinite K).
    """
    try:
        G = np.linalg.solve(K + lam * np.eye(K.shape[0]), np.eye(K.shape[0]))
    except np.linalg.LinAlgError:
        return None
    coef = G @ target
    held_out = target - coef / np.diag(G)[:, None]
    if not (np.all(np.isfinite(coef)) and np.all(np.isfinite(held_out))):
        return None
    return held_out, coef


def fit_kernel_classifier(distances: Mapping[str, np.ndarray], classes: Sequence[str],
                          members: Sequence[int] | None = None,
                          channels: Sequence[str] | None = None, *,
                          gammas: Sequence[float] = KERNEL_GAMMAS,
                          lambdas: Sequence[float] = KERNEL_LAMBDAS) -> KernelClassifier:
    """Fit a :class:`KernelClassifier` on training exemplars, choosing (γ, λ) by leave-one-out.

    The leave-one-out residuals of kernel ridge regression come in closed form from the inverse
    G = (K + λI)⁻¹: the fit without exemplar i predicts t_i − α_i / G_ii for it, α = G t
    (Rifkin & Lippert 2007, Cawley & Talbot 2004), so every grid point is scored on the training
    members alone. Ties go to the smoother model (larger γ, then larger λ). The graph channel's
    match is no metric, so K need not be positive semi-definite; a grid point where K + λI is
    singular is skipped. (A linear solve, not an eigen-decomposition: on this machine's
    multithreaded OpenBLAS a 99 x 99 ``eigh`` took about 0.1 s CPU under load, a solve 0.5 ms.)

    Parameters
    ----------
    distances : mapping of str to (n, n) float
        From :func:`channel_distances` over a set containing the members.
    classes : sequence of str
        Class of each of the n models.
    members : sequence of int, optional
        The training models (default: all n); the coefficients follow their order.
    channels : sequence of str, optional
        Channels to fuse (default: every key of ``distances``).
    gammas, lambdas : sequence of float
        The grid (defaults :data:`KERNEL_GAMMAS`, :data:`KERNEL_LAMBDAS`).

    Raises
    ------
    InvalidInputError
        Fewer than two members or classes, an unknown channel, an empty or non-positive grid.
    """
    names = list(dict.fromkeys(channels if channels is not None else distances))
    idx = np.arange(len(classes)) if members is None else np.asarray(members, dtype=np.int64)
    if idx.size < 2 or not names:
        raise InvalidInputError("fit_kernel_classifier needs at least two members and a channel")
    unknown = [c for c in names if c not in distances]
    if unknown:
        raise InvalidInputError(f"fit_kernel_classifier: no distances for channel(s) "
                                f"{', '.join(map(repr, unknown))}")
    if not gammas or not lambdas or min(gammas) <= 0 or min(lambdas) <= 0:
        raise InvalidInputError("fit_kernel_classifier: gammas and lambdas must be non-empty "
                                "and positive")
    y = [str(classes[i]) for i in idx]
    labels = tuple(sorted(set(y)))
    if len(labels) < 2:
        raise InvalidInputError("fit_kernel_classifier needs members of at least two classes")
    col = {c: k for k, c in enumerate(labels)}
    yk = np.array([col[c] for c in y])
    m = idx.size
    target = np.full((m, len(labels)), -1.0 / (len(labels) - 1))
    target[np.arange(m), yk] = 1.0
    table = np.empty((m, m, len(names)))
    scales = np.ones(len(names))
    upper = np.triu_indices(m, 1)
    for k, c in enumerate(names):
        sub = np.asarray(distances[c], dtype=np.float64)[np.ix_(idx, idx)]
        sym = 0.5 * (sub + sub.T)
        table[:, :, k] = sym
        v = sym[upper]
        v = v[np.isfinite(v) & (v > 0)]
        if v.size:
            scales[k] = float(np.median(v))
    fused = _mean_scaled(table, scales)
    np.fill_diagonal(fused, 0.0)
    best: tuple[tuple[float, float, float], np.ndarray] | None = None
    for gamma in gammas:
        K = _kernel_of(fused, float(gamma))
        for lam in lambdas:
            fit = _ridge_held_out(K, target, float(lam))
            if fit is None:
                continue
            acc = float(np.mean(fit[0].argmax(axis=1) == yk))
            key = (acc, float(gamma), float(lam))
            if best is None or key > best[0]:
                best = (key, fit[1])
    if best is None:
        raise InvalidInputError("fit_kernel_classifier: the kernel matrix plus every ridge term "
                                "of the grid is singular")
    (acc, gamma, lam), coef = best
    return KernelClassifier(tuple(names), scales, gamma, lam, labels, coef, acc)


@dataclass(frozen=True)
class ExemplarSet:
    """Segmented training models with their classes (fitted data; see the module docstring).

    Attributes
    ----------
    graphs : tuple of PartGraph
    classes : tuple of str
    channels : tuple of str, optional
        The channels :func:`recognize` fuses with this set when the caller names none (chosen
        on the set itself by :func:`select_channels`); None: the graph and every descriptor.
    classifier : KernelClassifier, optional
        When present (and the caller names no channels), :func:`recognize` ranks the classes by
        this classifier's decision values instead of by the nearest exemplar. Its coefficients
        belong to exactly these exemplars, so :meth:`without` and ``+`` drop it.
    """

    graphs: tuple[PartGraph, ...]
    classes: tuple[str, ...]
    channels: tuple[str, ...] | None = None
    classifier: KernelClassifier | None = None

    def __post_init__(self) -> None:
        if len(self.graphs) != len(self.classes):
            raise InvalidInputError("ExemplarSet needs one class per graph")
        if self.channels is not None:
            object.__setattr__(self, "channels", tuple(str(c) for c in self.channels))
        kc = self.classifier
        if kc is not None:
            if kc.coef.shape[0] != len(self.graphs):
                raise InvalidInputError(f"ExemplarSet: the classifier has {kc.coef.shape[0]} "
                                        f"coefficient rows for {len(self.graphs)} exemplars")
            missing = sorted(set(kc.classes) - set(self.classes))
            if missing:
                raise InvalidInputError(f"ExemplarSet: the classifier's class(es) "
                                        f"{', '.join(missing)} have no exemplar")

    def without(self, label: str) -> ExemplarSet:
        """The set minus every exemplar whose label is ``label`` (hold one model out); the
        classifier, fitted with that exemplar, is dropped."""
        keep = [i for i, g in enumerate(self.graphs) if g.label != label]
        return ExemplarSet(tuple(self.graphs[i] for i in keep),
                           tuple(self.classes[i] for i in keep), self.channels)

    def __add__(self, other: ExemplarSet) -> ExemplarSet:
        channels = self.channels if self.channels == other.channels else None
        return ExemplarSet(self.graphs + other.graphs, self.classes + other.classes, channels)

    def __len__(self) -> int:
        return len(self.graphs)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"format": "partgrasp-exemplars", "version": 1}
        if self.channels is not None:
            d["channels"] = list(self.channels)
        if self.classifier is not None:
            d["classifier"] = self.classifier.to_dict()
        d["exemplars"] = [{"class": c, **g.to_dict()} for g, c in zip(self.graphs, self.classes)]
        return d

    def save(self, path: str | Path) -> Path:
        """Write the set as JSON (atomically)."""
        from partgrasp._io import atomic_write_json

        return atomic_write_json(path, self.to_dict())

    @classmethod
    def load(cls, path: str | Path) -> ExemplarSet:
        """Read a set written by :meth:`save`; errors name the file and the entry."""
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise InvalidInputError(f"{path}: cannot read exemplar file: {exc.strerror}") from None
        except json.JSONDecodeError as exc:
            raise InvalidInputError(f"{path}: not valid JSON: {exc}") from None
        if not isinstance(data, dict) or data.get("format") != "partgrasp-exemplars":
            raise InvalidInputError(f"{path}: not a partgrasp exemplar file (format field)")
        graphs, classes = [], []
        for k, e in enumerate(data.get("exemplars", [])):
            where = f"{path.name}: exemplars[{k}]"
            if not isinstance(e, dict) or not isinstance(e.get("class"), str):
                raise InvalidInputError(f"{where}: needs a string 'class'")
            graphs.append(PartGraph.from_dict(e, where))
            classes.append(e["class"])
        channels = data.get("channels")
        if channels is not None and (not isinstance(channels, list)
                                     or not all(isinstance(c, str) for c in channels)):
            raise InvalidInputError(f"{path.name}: channels must be a list of names")
        classifier = data.get("classifier")
        if classifier is not None:
            classifier = KernelClassifier.from_dict(classifier, f"{path.name}: classifier")
        try:
            return cls(tuple(graphs), tuple(classes),
                       None if channels is None else tuple(channels), classifier)
        except InvalidInputError as exc:
            raise InvalidInputError(f"{path.name}: {exc}") from None


def _exemplars_option(spec: str) -> ExemplarSet | None:
    """The exemplars a command line's ``--exemplars`` names: ``builtin`` (:func:`builtin_exemplars`),
    ``none`` (the prototypes alone) or a file written by :meth:`ExemplarSet.save`."""
    if spec == "builtin":
        return builtin_exemplars()
    if spec == "none":
        return None
    return ExemplarSet.load(spec)


def builtin_exemplars() -> ExemplarSet:
    """Part graphs of partgrasp's own procedural objects (cup, table, chair, plier, fourleg, human;
    seeds 0-4), segmented with the default settings; regenerate with tools/build_exemplars.py."""
    from importlib import resources

    return ExemplarSet.load(Path(str(resources.files("partgrasp.ontology") / "exemplars.json")))


@dataclass(frozen=True)
class ClassScore:
    """How well one class matches.

    Attributes
    ----------
    name : str
    score : float
        The ranking value (lower is better).
    distance : float
        ‖A − Π P Πᵀ‖²_F against the class prototype.
    geometric : float
        Attribute cost against the prototype.
    permutation : tuple of (str or None)
        For each object part, the prototype part it matched (None: unmatched).
    via : str
        ``"prototype"``, the label of the exemplar that gave the score, or ``"kernel"`` (the
        exemplar set's :class:`KernelClassifier`).
    """

    name: str
    score: float
    distance: float
    geometric: float
    permutation: tuple[str | None, ...]
    via: str = "prototype"


@dataclass(frozen=True)
class PartAnnotation:
    """The tag a part of the object received.

    Attributes
    ----------
    part : int
        Part id in the segmentation.
    prototype_part : str or None
        The prototype node it matched (None: no counterpart, tag ``None``).
    tag : str or None
    equivalence : str or None
        Its equivalence class (the tag when the ontology lists none).
    inherited : bool
        True when the part had no counterpart in the prototype (the object has more parts than
        the prototype) and took its tag from another part: one more member of a repeated class
        it is attached and sized like (a table's fifth leg), else the neighbour it shares most
        junctions with (a body cut in two).
    """

    part: int
    prototype_part: str | None
    tag: str | None
    equivalence: str | None
    inherited: bool = False


@dataclass(frozen=True)
class Recognition:
    """The result of :func:`recognize`.

    Attributes
    ----------
    object_class : str
    ranking : tuple of ClassScore
        Every class, best first.
    parts : tuple of PartAnnotation
        One per object part, in part order.
    override : dict
        The user override applied (empty when none), recorded for reproducibility.
    seconds : float
    missing : tuple of str
        Prototype parts no object part matched: the object has fewer parts than the prototype,
        or a ``loop = true`` part (a cup's handle) found no object part on a loop of the part
        graph — a tumbler has no handle, and none is invented.
    """

    object_class: str
    ranking: tuple[ClassScore, ...]
    parts: tuple[PartAnnotation, ...]
    override: Mapping[str, Any] = field(default_factory=dict)
    seconds: float = 0.0
    missing: tuple[str, ...] = ()

    @property
    def distances(self) -> dict[str, float]:
        """Structural distance to every prototype."""
        return {c.name: c.distance for c in self.ranking}

    def tag(self, part: int) -> str | None:
        """Tag of object part ``part``."""
        return self.parts[part].tag

    def parts_tagged(self, tag: str) -> list[int]:
        """Object parts carrying ``tag`` (or whose equivalence class is ``tag``)."""
        return [p.part for p in self.parts if tag in (p.tag, p.equivalence)]

    def part_of(self, prototype_part: str) -> int | None:
        """The object part matched to a prototype part id (``"leg3"``)."""
        for p in self.parts:
            if p.prototype_part == prototype_part:
                return p.part
        return None

    def to_dict(self) -> dict[str, Any]:
        return {
            "class": self.object_class,
            "ranking": [
                {"class": c.name, "score": c.score, "distance": c.distance,
                 "geometric": c.geometric, "via": c.via, "permutation": list(c.permutation)}
                for c in self.ranking
            ],
            "parts": [
                {"part": p.part, "prototype_part": p.prototype_part, "tag": p.tag,
                 "equivalence": p.equivalence, "inherited": p.inherited}
                for p in self.parts
            ],
            "override": dict(self.override),
            "seconds": self.seconds,
            "missing": list(self.missing),
        }


def _host(graph: PartGraph, i: int, candidates: Iterable[int]) -> int:
    """The neighbour among ``candidates`` a part left out of the match is a piece of: the one it
    shares most junctions with, then the largest, then the lowest id."""
    area = graph.attributes[:, 0]
    return int(max(candidates, key=lambda j: (graph.adjacency[i, j], area[j], -j)))


def _annotate(proto: PrototypeGraph, perm: Sequence[str | None],
              graph: PartGraph) -> list[PartAnnotation]:
    out: list[PartAnnotation] = []
    for i, pid in enumerate(perm):
        if pid is None:
            out.append(PartAnnotation(i, None, None, None))
        else:
            tag = proto.part_tags[proto.part_ids.index(pid)]
            out.append(PartAnnotation(i, pid, tag, proto.equivalence_class(pid)))
    # An over-segmented object (more parts than the prototype) leaves parts without a
    # counterpart; such a part is almost always a piece of the neighbour it is most strongly
    # attached to (a cup body cut into inside and outside), so it inherits that neighbour's tag.
    # Repeated so chains of unmatched parts are reached; parts with no tagged neighbour stay None.
    # A loop part's tag (a handle) goes only to parts on a loop too: a handle cut in two lies on
    # the loop whole, a sliver of the body off the loop is no piece of it.
    area = graph.attributes[:, 0]
    cyclic = on_loop(graph.adjacency)
    loop_tag = [pid is not None and pid in proto.loop_parts for pid in perm]
    # More repeated parts than the prototype has (a table with eight legs, the prototype four):
    # an unmatched part attached where members of a repeated equivalence class are attached, and
    # of their size (within EQUIVALENT_AREA_RATIO of their median area), is one more of them,
    # rather than a piece of the neighbour it hangs from. "Where they are attached" is the
    # members' neighbours and the unmatched parts, too large to be members, that continue them
    # (the second half of a table top cut in two, holding the other four legs).
    adj = graph.adjacency > 0
    x = _normalised(graph.attributes)
    for eq in sorted({a.equivalence for a in out if a.equivalence is not None}):
        members = [a.part for a in out if a.equivalence == eq and a.prototype_part is not None]
        if len(members) < 2 or len(proto.equivalence.get(eq, ())) < 2:
            continue
        med = float(np.median(area[members]))
        unmatched = np.array([a.tag is None for a in out])
        parents = adj[members].any(axis=0)
        parents[members] = False
        while True:
            more = (unmatched & ~parents & adj[:, parents].any(axis=1)
                    & (area > EQUIVALENT_AREA_RATIO * med))
            if not more.any():
                break
            parents |= more
        # Shaped like them too: every attribute (area, elongation, mean μ, in the units of
        # ATTRIBUTE_SCALES) within half a unit of the range the members span, and on a loop only
        # if one of them is. The range, not the median: a table leg's mean μ varies with where
        # it stands (1.9-3.9 units on SHREC'07 table 142). Half a unit, chosen on the SHREC'07
        # dev tables, chairs and fourlegs: it takes table 142's fifth and sixth legs (0.2 units
        # outside) and leaves chair 102's bump on the seat rim (0.6-0.8 units less elongated
        # and lower in μ than its legs) and fourleg 385's head beside its front legs (1.3 units
        # less elongated) to their neighbours.
        lo, hi = x[members].min(axis=0), x[members].max(axis=0)
        loops_ok = bool(cyclic[members].any())
        tag = out[members[0]].tag
        for i, a in enumerate(out):
            if (a.tag is None and (adj[i] & parents).any()
                    and med / EQUIVALENT_AREA_RATIO <= area[i] <= med * EQUIVALENT_AREA_RATIO
                    and bool(np.all(np.abs(x[i] - np.clip(x[i], lo, hi)) <= 0.5))
                    and (loops_ok or not cyclic[i])):
                out[i] = PartAnnotation(i, None, tag, eq, inherited=True)
    changed = True
    while changed:
        changed = False
        for i, a in enumerate(out):
            if a.tag is not None:
                continue
            cands = [j for j in range(len(out))
                     if graph.adjacency[i, j] > 0 and out[j].tag is not None
                     and (cyclic[i] or not loop_tag[j])]
            if cands:
                j = _host(graph, i, cands)
                out[i] = PartAnnotation(i, None, out[j].tag, out[j].equivalence, inherited=True)
                loop_tag[i] = loop_tag[j]
                changed = True
    return out


def _equivalence_outliers(graph: PartGraph, proto: PrototypeGraph,
                          perm: Sequence[str | None]) -> list[tuple[int, str]]:
    """Object parts given a member of a repeated equivalence class (three or more object parts
    share it: a table's legs) whose area share is more than :data:`EQUIVALENT_AREA_RATIO` times
    larger or smaller than the median of that class's parts."""
    area = graph.attributes[:, 0]
    groups: dict[str, list[int]] = {}
    for i, pid in enumerate(perm):
        if pid is not None:
            groups.setdefault(proto.equivalence_class(pid), []).append(i)
    out = []
    for eq, members in groups.items():
        if len(members) < 3:
            continue
        med = float(np.median(area[members]))
        out += [(i, eq) for i in members
                if area[i] > EQUIVALENT_AREA_RATIO * med or area[i] * EQUIVALENT_AREA_RATIO < med]
    return out


def _exchange_outliers(graph: PartGraph, proto: PrototypeGraph,
                       perm: Sequence[str | None]) -> list[tuple[int, str]]:
    """Object parts given a member of a repeated equivalence class that would rather exchange
    tags with a part the match left out: a pairwise-swap (2-opt) test of the tagging.

    PATH's dummy-node formulation (Zaslavskiy et al. 2009, :mod:`partgrasp.matching`) is
    one-to-one: with more object parts than prototype parts, some are matched to dummies, and the
    class match prices that as deleting them (their area over :data:`DELETION_AREA`), so the
    parts it leaves out are small ones. In the tagging nothing is deleted: a part left out takes
    a tag from a neighbour (:func:`_annotate`). Where the deletion cost alone decides which part
    is left out, the tagging can end with a member of a repeated class that is unlike it while a
    part like it, left out, inherits another tag. SHREC'07 horse 382 (body in three pieces, no
    tail part: eight object parts for the prototype's seven) is the case: its head and neck
    (20 % of the surface, elongation 1.6) was matched to a leg, a hind leg (6 %) left out
    inherited "head" from the body piece it hangs from, because leaving a body piece out instead
    costs 4.3 against 1.3 (PATH's match is the exact optimum of its objective there: no
    exchange of the match's own costs improves it).

    This test judges an exchange on the tags the two parts carry, not on deletion: the cost of part
    p carrying tag t is the match's node cost (:func:`_node_costs`) against the nearest prototype
    part tagged t. A member i of a repeated class L (tag t_i) and a part k left out of the match
    (tag t_k: the one it inherited; if it was admitted as one more member of L, the one it carries
    as a piece of the part it hangs from, what the match's leaving it out meant -- the admission's
    likeness test spans the members, the odd one included) form a *blocking pair* when each would
    rather carry the other's tag: cost(i, t_k) < cost(i, t_i) and cost(k, t_i) < cost(k, t_k). Both
    inequalities, not only their sum (the exchange's gain): for two parts with equal attributes the
    two preferences are exactly opposite, so a member is not displaced by a part like itself (two
    legs) on a small difference of their costs unless both are all but indifferent between the two
    tags. k must also be attached as the members are (every neighbour of k is a part a member of L
    hangs from, and k has i's degree), since equivalent prototype parts are attached alike. Each
    member and each candidate enter one pair at most, the pairs taken by decreasing gain. A member
    in a blocking pair is an outlier of L, like an area outlier (:func:`_equivalence_outliers`): the
    tagging match forbids it L and is made again, and that match decides what it and the part left
    out become. No threshold: on horse 382 the head prefers "head" by 0.93 units and the hind leg
    "leg" by 0.39; on the other SHREC'07 dev models of the tagged classes (cup, table, chair, plier,
    fourleg, human; as the grasp benchmark perceives them) and the built-in objects (seeds 0-9) no
    pair has both preferences positive. On the 25 dev tables, cups, chairs, pliers and fourlegs
    as loaded (unscaled) it fires on fourleg 385 alone, whose head was matched to a leg there, and
    the head is tagged "head".

    Not caught: a member that is no leaf of the part graph with a part of the class hanging from
    it as its piece (no exchange partner). PATH's match on 382 sits among near-ties (the four
    identical legs of the prototype are automorphisms): on 200 copies of its graph with the
    attributes perturbed by a relative 1e-6, 1e-4, 1e-3 or 1e-2 (Gaussian, seed 0), 17-27 % of
    the tagging matches give the hindquarters (21 %, 3.8 times the legs' median area, under
    :data:`EQUIVALENT_AREA_RATIO`) a leg, the hind leg hanging from it inheriting "leg" as its
    piece; the other 73-83 % end with the four legs (without this test 1-2 %).
    """
    ann = _annotate(proto, perm, graph)
    cost = _node_costs(graph.attributes, proto.attributes)
    tags = list(proto.part_tags)

    def tag_cost(part: int, tag: str) -> float:
        return float(min(cost[part, j] for j, t in enumerate(tags) if t == tag))

    adj = graph.adjacency > 0
    degree = adj.sum(axis=1)
    out: list[tuple[int, str]] = []
    for eq, ids in proto.equivalence.items():
        if len(ids) < 2:
            continue
        members = [i for i, pid in enumerate(perm)
                   if pid is not None and proto.equivalence_class(pid) == eq]
        if not members:
            continue
        parents = adj[members].any(axis=0)
        parents[members] = False
        left_out: dict[int, str] = {}  # part left out of the match -> the tag it carries there
        for k, a in enumerate(ann):
            if perm[k] is not None or a.tag is None or not adj[k].any():
                continue
            if not parents[adj[k]].all():
                continue
            tk: str | None = a.tag
            if a.equivalence == eq:
                # Admitted as one more member by _annotate, whose likeness test spans the
                # members, the odd one included: left out of the match, it is a piece of the
                # part it hangs from (most junctions, then the largest: _annotate's rule).
                j = _host(graph, k, np.flatnonzero(adj[k]))
                tk = ann[j].tag if ann[j].equivalence != eq else None
            if tk is not None:
                left_out[k] = tk
        pairs = []
        for i in members:
            ti = ann[i].tag
            assert ti is not None
            for k, tk in left_out.items():
                if degree[k] != degree[i]:
                    continue
                gain_i = tag_cost(i, ti) - tag_cost(i, tk)
                gain_k = tag_cost(k, tk) - tag_cost(k, ti)
                if gain_i > 0 and gain_k > 0:
                    pairs.append((gain_i + gain_k, i, k))
        used: set[int] = set()
        for _, i, k in sorted(pairs, reverse=True):
            if i not in used and k not in used:
                used |= {i, k}
                out.append((i, eq))
    return out


def _tagging_match(graph: PartGraph, proto: PrototypeGraph, perm: list[str | None],
                   alpha: float) -> list[str | None]:
    """The tagging permutation, made again under two constraints the class match does not need.

    Loops: a part declared ``loop = true`` (a cup's handle) closes a loop of the part graph, so
    its counterpart must lie on a loop of the object's part graph (:func:`on_loop`). PATH's match
    sees junction counts and attributes but no loops, and on SHREC'07's cups gave the handle to
    a body piece (the inside, the lower half) while the real handle, on the loop, inherited
    "body". :data:`LOOP_PENALTY` goes on every forbidden pair, and a loop part that still has no
    counterpart on a loop (the object has no loop: a tumbler) is left unmatched rather than
    invented.

    Equivalent parts are alike: an object part given one member of a repeated equivalence class
    (a leg) while its area is more than :data:`EQUIVALENT_AREA_RATIO` from the median of the
    parts given that class is forbidden the whole class (the same penalty) and the match made
    again, up to :data:`_EQUIVALENCE_ROUNDS` times. On SHREC'07 table 142 (an oval top cut in two
    halves over eight legs) the second half, 36 % of the surface, was a "leg" beside legs of 1 %,
    and on fourleg 383 the front of the body and head (36 %) a leg beside legs of 3-4 %: their
    grasp maps then searched a table top and a torso for leg grasps. A member that would rather
    exchange tags with a part the match left out (:func:`_exchange_outliers`) is forbidden its
    class the same way: horse 382's head and neck, 3.6 times the legs' median area (inside the
    ratio), was a leg while a hind leg inherited "head".

    When a constraint applies the match is made without the deletion costs (the ``perm`` given is
    replaced). Only this tagging match changes: class scores come from the unconstrained match.
    Last, repeated leaves are checked in mirror pairs (:func:`_mirror_pairs`) and twins
    (:func:`_twins_agree`).
    """
    cyclic = on_loop(graph.adjacency)
    loop_nodes = np.array([pid in proto.loop_parts for pid in proto.part_ids])
    forbid = np.zeros((graph.n_parts, proto.n_parts), dtype=bool)
    if proto.loop_parts:
        forbid |= ~cyclic[:, None] & loop_nodes[None, :]
    perm = list(perm)
    for round_ in range(_EQUIVALENCE_ROUNDS + 1):
        if forbid.any():
            mt = _match(graph, proto, alpha, LOOP_PENALTY * forbid.astype(np.float64),
                        fold_deletion=False)
            perm = [proto.part_ids[j] if j >= 0 and not forbid[i, j] else None
                    for i, j in enumerate(mt.permutation)]
        bad = _equivalence_outliers(graph, proto, perm)
        bad += [b for b in _exchange_outliers(graph, proto, perm) if b not in bad]
        if not bad or round_ == _EQUIVALENCE_ROUNDS:
            break
        for i, eq in bad:
            forbid[i] |= np.array([proto.equivalence_class(pid) == eq for pid in proto.part_ids])
    return _twins_agree(graph, proto, _mirror_pairs(graph, proto, perm))


def _mirrors(graph: PartGraph) -> dict[int, int]:
    """Mirror pairs of leaves: each leaf of the part graph to its mirror, if it has one.

    Two leaves are mirrors when each is the other's nearest leaf -- over every leaf of the graph,
    in the match's own node cost (:func:`_node_costs`) -- and they hang from the same parts.
    Mutual nearest neighbours: no tolerance, so a pair of legs unlike each other by more than
    :data:`TWIN_TOLERANCE` (a pig's front legs, one segmented longer than the other) is still
    a pair when each is the likest part the other has; and two leaves that only share a
    parent (a leg and the tail on one piece of a body cut in three) are none when either has
    a likelier partner anywhere else."""
    adj = graph.adjacency > 0
    leaves = np.flatnonzero(adj.sum(axis=1) == 1)
    if len(leaves) < 2:
        return {}
    x = graph.attributes[leaves]
    cost = _node_costs(x, x)
    np.fill_diagonal(cost, np.inf)
    nearest = cost.argmin(axis=1)
    out: dict[int, int] = {}
    for a, b in enumerate(nearest):
        if nearest[b] == a and np.array_equal(adj[leaves[a]], adj[leaves[b]]):
            out[int(leaves[a])] = int(leaves[b])
    return out


def _mirror_pairs(graph: PartGraph, proto: PrototypeGraph,
                  perm: list[str | None]) -> list[str | None]:
    """Parts repeated an even number of times come in mirror pairs, and a pair is one class.

    A fourleg's, a chair's, a bird's repeated leaves are mirror images two by two (bilateral
    symmetry): four legs are two pairs, two wings one, while a head, a tail or a chair's back,
    the prototype's single leaves, have no mirror. PATH matches parts one by one on their
    attributes, and where a prototype's single leaf is likelier to one of the object's legs than
    the prototype's leg is (the fourleg prototype's legs, from the project's procedural animals,
    are 5.9 times longer than wide; SHREC'07's, 1.8-4.1), it gives that leaf one leg of a pair.
    With the trunk in one part (``segment(merge_body=True)``), SHREC'07 cow 381 and horse 382,
    which have no tail part, had a leg tagged "tail" and three legs; pig 383 a front leg "tail"
    and its small curled tail a leg; and wolf 384, before ``limb_hold`` gave its hind legs
    back their thighs, a hind leg "tail" and its bushy tail a leg.

    Where an object leaf ``j`` given a single leaf ``S`` of the prototype and a leaf ``i`` given a
    member of a repeated class ``L`` with an even number of members are mirrors
    (:func:`_mirrors`), ``j`` is a member of L too:

    - if a leaf given a member of L has no mirror (the odd one out among L's parts), it and
      ``j`` exchange their prototype parts -- of several, the one likest the prototype's ``S``.
      Pig 383's and wolf 384's tails were those members.
    - else, if a member of L went to no object part, ``j`` takes it and ``S`` is left without an
      object part (:attr:`Recognition.missing`): a missing tail is a part deleted, not a leg
      renamed. Cow 381 and horse 382.
    - else nothing changes.

    Only where a mirror pair can tell ``S`` from L: L's members and ``S`` are leaves hanging from
    one prototype part, no other repeated class hangs there beside them (an armadillo's arms and
    legs: a mirror pair may be an arm and a leg, SHREC'07 armadillo 282's are), and ``j`` is
    likelier to ``i`` than the prototype's ``S`` is, both to L's members (in :func:`_node_costs`
    units: a fourleg's tail is 0.72 from its legs, its head 0.93, a bird's tail 0.77 from its
    wings; a hand's thumb only 0.11 from its fingers, closer than the thumb and little finger of
    SHREC'07 hand 185 are, 0.21) and to ``i`` itself (the built-in chair of seed 9 with
    ``merge_body``: its back and a squat piece of the seat given a leg are each other's nearest
    leaves, both large, but 0.84 apart, and the prototype's back is 0.80 from that piece). Each
    side of each test is a cost of the same match; no tolerance is set. The margins are thin
    where the evidence is: wolf 384 before ``limb_hold``, 0.283 against 0.286; chair 9, 0.837
    against 0.796 (under 1 % Gaussian noise on its attributes, seed 0, 2 of 200 copies get
    their back exchanged with a leg; none without this rule).

    On the SHREC'07 dev models as loaded, with their class given, it changes the tags of fourlegs
    382 and 383 with ``merge_body`` (their legs as above) and of bird 241 (its tail was a wing and
    a wing the tail), with ``merge_body`` or without; and hand 181's, where both are wrong (the
    thumb is a finger either way, and "thumb" moves from the little finger to the index). As the
    grasp benchmark perceives its 25 models (upright and sized), fourlegs 381-383 with
    ``merge_body`` only; on the built-in objects (cup, table, chair, plier, fourleg, human,
    seeds 0-9, with and without ``merge_body``, class given or recognised) nothing.
    """
    mirror = _mirrors(graph)
    if not mirror:
        return perm
    perm = list(perm)
    leaf = (graph.adjacency > 0).sum(axis=1) == 1
    padj = proto.adjacency > 0
    pidx = {pid: n for n, pid in enumerate(proto.part_ids)}
    cost = _node_costs(graph.attributes, proto.attributes)
    pcost = _node_costs(proto.attributes, proto.attributes)
    pair = {i: float(_node_costs(graph.attributes[[i]], graph.attributes[[j]])[0, 0])
            for i, j in mirror.items()}

    def eq_of(i: int) -> str | None:
        return None if perm[i] is None else proto.equivalence_class(perm[i])

    for eq, ids in sorted(proto.equivalence.items()):
        if len(ids) < 2 or len(ids) % 2:
            continue
        nodes = [pidx[pid] for pid in ids]
        if not all(padj[n].sum() == 1 for n in nodes):
            continue
        parent = padj[nodes[0]]
        if not all(np.array_equal(padj[n], parent) for n in nodes):
            continue
        siblings = [n for n in range(proto.n_parts)
                    if padj[n].sum() == 1 and np.array_equal(padj[n], parent)]
        if any(proto.equivalence_class(proto.part_ids[n]) != eq
               and proto.equivalents(proto.part_ids[n]) for n in siblings):
            continue  # two repeated classes side by side: a mirror pair may hold one of each
        # How far the prototype's single sibling leaves are from L's members: a mirror closer
        # than that to a member is no such single part.
        apart = {proto.part_ids[n]: float(pcost[n, nodes].min()) for n in siblings
                 if proto.equivalence_class(proto.part_ids[n]) != eq}
        for i in sorted(mirror):
            j = mirror[i]
            s = perm[j]
            if (eq_of(i) != eq or s not in apart or pair[i] >= apart[s]
                    or pair[i] >= cost[i, pidx[s]]):
                continue
            unpaired = [k for k in range(graph.n_parts)
                        if leaf[k] and eq_of(k) == eq and k not in mirror]
            missing = [pid for pid in ids if pid not in perm]
            if unpaired:
                k = min(unpaired, key=lambda u: (cost[u, pidx[s]], u))
                perm[j], perm[k] = perm[k], s
            elif missing:
                perm[j] = missing[0]
    return perm


def _twins_agree(graph: PartGraph, proto: PrototypeGraph,
                 perm: list[str | None]) -> list[str | None]:
    """Twins (:data:`TWIN_TOLERANCE`) given a repeated class and a single part apart get the class.

    PATH matches parts one by one, so where a prototype's single part looks like an object's leg
    it can take one leg of a pair: SHREC'07 pig 383's front legs (3.4 % of the area, elongation
    2.2) are the fourleg prototype's tail to a hair (4.8 %, 2.2), and its real tail, small and
    curled, took the leg's place. When one twin holds a member of a repeated equivalence class
    and the other a part of its own, the other twin swaps with the member of that class least
    like the class (farthest, in attribute units, from the median of the members and the twin;
    a leaf, as the single part it takes was):
    the twins are both members, and the single part goes to the odd one out (the twins, mirror
    images, are not it, whatever their attributes: a pig's front legs sit lower in μ than its
    hind legs).
    """
    adj = graph.adjacency > 0
    degree = adj.sum(axis=1)
    x = _normalised(graph.attributes)
    perm = list(perm)

    def eq_of(i: int) -> str | None:
        return None if perm[i] is None else proto.equivalence_class(perm[i])

    def repeated(eq: str | None) -> bool:
        return eq is not None and len(proto.equivalence.get(eq, ())) >= 2

    leaves = [i for i in range(graph.n_parts) if degree[i] == 1]
    for a in leaves:
        for b in leaves:
            if b <= a or not np.array_equal(adj[a], adj[b]):
                continue
            if np.max(np.abs(x[a] - x[b])) >= TWIN_TOLERANCE:
                continue
            ea, eb = eq_of(a), eq_of(b)
            if ea == eb or eb is None or ea is None:
                continue
            if repeated(ea) and not repeated(eb):
                holder, single, eq = a, b, ea
            elif repeated(eb) and not repeated(ea):
                holder, single, eq = b, a, eb
            else:
                continue
            members = [i for i in range(graph.n_parts) if eq_of(i) == eq]
            others = [i for i in members if i != holder]
            if not others:
                continue
            med = np.median(x[members + [single]], axis=0)
            far = np.max(np.abs(x[others] - med), axis=1)
            odd = others[int(np.argmax(far))]
            if degree[odd] != 1:
                continue
            perm[single], perm[odd] = perm[odd], perm[single]
    return perm


def _apply_override(proto: PrototypeGraph, perm: list[str | None],
                    assign: Mapping[str, int]) -> list[str | None]:
    """Move prototype parts onto the object parts the user names, swapping with their holders."""
    perm = list(perm)
    for pid, part in assign.items():
        if pid not in proto.part_ids:
            raise InvalidInputError(
                f"override: {proto.name!r} has no part {pid!r} (parts: {', '.join(proto.part_ids)})"
            )
        if isinstance(part, bool) or not isinstance(part, (int, np.integer)) or not 0 <= part < len(perm):
            raise InvalidInputError(
                f"override: {pid!r} = {part!r} is not a part of the object (0..{len(perm) - 1})"
            )
        if pid in perm:
            current = perm.index(pid)
            perm[current], perm[part] = perm[part], pid
        else:
            perm[part] = pid
    return perm


GRAPH_CHANNEL = "graph"
"""Name of the part-graph match among the fused channels (the others are descriptor names)."""


def _channels_of(graph: PartGraph, channels: Sequence[str] | None) -> list[str]:
    """The channels a query is compared by: the graph match and, by default, every descriptor
    the query carries (equal weights: nothing chosen from data)."""
    if channels is None:
        return [GRAPH_CHANNEL, *graph.descriptors]
    out = list(dict.fromkeys(channels))
    if not out:
        raise InvalidInputError("channels: name at least one (graph or a descriptor)")
    for name in out:
        if name != GRAPH_CHANNEL and name not in graph.descriptors:
            known = ", ".join([GRAPH_CHANNEL, *graph.descriptors])
            raise InvalidInputError(f"channels: unknown channel {name!r} for part graph "
                                    f"{graph.label or '(unnamed)'} (it has: {known})")
    return out


def _channel_distance(name: str, query: PartGraph, other: PartGraph, alpha: float) -> float:
    if name == GRAPH_CHANNEL:
        return match_part_graphs(query, other, alpha).score
    if name not in query.descriptors or name not in other.descriptors:
        return float("nan")
    return descriptor_distance(name, query.descriptors[name], other.descriptors[name])


def _median_scale(table: np.ndarray) -> np.ndarray:
    """Per column, the median of the positive finite values (1 for a column without any).

    A zero distance says nothing about the scale, and a missing descriptor (NaN) neither.
    """
    med = np.ones(table.shape[1])
    for k in range(table.shape[1]):
        col = table[:, k]
        col = col[np.isfinite(col) & (col > 0)]
        if col.size:
            med[k] = float(np.median(col))
    return med


def _fuse(table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fused distance per row of a (candidates, channels) table, and the column scales.

    Each channel's distance is divided by its median over this query's candidates, and the
    quotients are added: a rank-like fusion that needs no weights or units. A missing value
    counts as typical (1, the median).
    """
    med = _median_scale(table)
    scaled = table / med
    return np.where(np.isnan(scaled), 1.0, scaled).sum(axis=1), med


def _fused_scores(graph: PartGraph, exemplars: ExemplarSet, proto_match: Mapping[str, _Match],
                  alpha: float, classes: set[str],
                  channels: Sequence[str] | None = None) -> dict[str, tuple[float, str]]:
    """Class scores from exemplars: graph match and whole-shape descriptors, fused (:func:`_fuse`).

    A prototype has no descriptors; its descriptor terms count as typical (1 each, the median),
    so a prototype beats the exemplars only by a clearly better graph match (and takes part
    only through the graph channel). A class's score is its best (smallest) candidate.
    """
    names = _channels_of(graph, channels)
    rows = []
    for g, c in zip(exemplars.graphs, exemplars.classes):
        if c not in classes:
            continue
        rows.append((c, g.label or "exemplar",
                     [_channel_distance(n, graph, g, alpha) for n in names]))
    return _scores_from_rows(names, rows, proto_match)


def _scores_from_rows(names: Sequence[str], rows: Sequence[tuple[str, str, Sequence[float]]],
                      proto_match: Mapping[str, _Match]) -> dict[str, tuple[float, str]]:
    """The fusion of :func:`_fused_scores` from the exemplars' distances per channel (class,
    label, one distance per name); a benchmark with the distances at hand calls it directly."""
    if not rows:
        return {n: (m.score, "prototype") for n, m in proto_match.items()}
    fused, med = _fuse(np.array([r[2] for r in rows], dtype=np.float64))
    if GRAPH_CHANNEL in names:
        k = names.index(GRAPH_CHANNEL)
        out = {n: (m.score / med[k] + len(names) - 1, "prototype") for n, m in proto_match.items()}
    else:
        out = {n: (float(len(names)), "prototype") for n in proto_match}
    for (c, label, _), value in zip(rows, fused):
        if value < out[c][0]:
            out[c] = (float(value), label)
    return out


def _symmetric_distance(name: str, a: PartGraph, b: PartGraph, alpha: float) -> float:
    """(d(a, b) + d(b, a))/2: the graph match differs by direction (deletion costs, PATH's
    local optimum), every descriptor distance is symmetric already."""
    if name == GRAPH_CHANNEL:
        return 0.5 * (match_part_graphs(a, b, alpha).score + match_part_graphs(b, a, alpha).score)
    return _channel_distance(name, a, b, alpha)


def _kernel_scores(graph: PartGraph, exemplars: ExemplarSet, proto_match: Mapping[str, _Match],
                   alpha: float) -> dict[str, tuple[float, str]]:
    """Class scores from the exemplar set's :class:`KernelClassifier`."""
    kc = exemplars.classifier
    assert kc is not None
    names = _channels_of(graph, kc.channels)
    table = np.array([[_symmetric_distance(n, graph, g, alpha) for n in names]
                      for g in exemplars.graphs], dtype=np.float64).reshape(len(exemplars),
                                                                            len(names))
    return _scores_from_decision(kc, kc.decision(table), proto_match)


def _scores_from_decision(kc: KernelClassifier, values: np.ndarray,
                          proto_match: Mapping[str, _Match]) -> dict[str, tuple[float, str]]:
    """Scores (lower is better) 1 − decision value for the classes the classifier knows; the
    ontology's other classes rank after all of them, among themselves by their prototype match
    (they have no exemplar to be learnt from)."""
    trained = {c: 1.0 - float(v) for c, v in zip(kc.classes, values) if c in proto_match}
    worst = max(trained.values(), default=0.0)
    return {n: (trained[n], "kernel") if n in trained else (worst + 1.0 + m.score, "prototype")
            for n, m in proto_match.items()}


def channel_distances(exemplars: ExemplarSet, channels: Sequence[str], *, alpha: float = 0.5,
                      progress: Callable[[int, int], None] | None = None) -> dict[str, np.ndarray]:
    """Pairwise distances between the exemplars, per channel: ``D[name][i, j]`` is what
    :func:`recognize` computes for query ``i`` against exemplar ``j`` (so the graph channel is
    not symmetric). The diagonal is zero. Input of :func:`select_channels`."""
    n = len(exemplars)
    out = {c: np.zeros((n, n)) for c in channels}
    for i, gi in enumerate(exemplars.graphs):
        for j, gj in enumerate(exemplars.graphs):
            if i != j:
                for c in channels:
                    out[c][i, j] = _channel_distance(c, gi, gj, alpha)
        if progress is not None:
            progress(i + 1, n)
    return out


def select_channels(distances: Mapping[str, np.ndarray], classes: Sequence[str],
                    members: Sequence[int] | None = None,
                    candidates: Sequence[str] | None = None) -> tuple[tuple[str, ...], float]:
    """Choose the channels to fuse by leave-one-out accuracy on training exemplars alone.

    Every non-empty subset of ``candidates`` is scored by leave-one-out over ``members`` (each
    member recognised, as :func:`recognize` would with ``channels=subset``, against the other
    members by nearest neighbour of the fused distance). Ties go to the larger subset (more
    channels average out more noise), then to the earlier one in ``candidates`` order. This is
    the only data-driven choice in recognition; a benchmark must make it without the model it
    scores (``members`` = the training models: nested cross-validation).

    Parameters
    ----------
    distances : mapping of str to (n, n) float
        From :func:`channel_distances` over a set containing the members.
    classes : sequence of str
        Class of each of the n models.
    members : sequence of int, optional
        The training models (default: all n).
    candidates : sequence of str, optional
        Channels to choose from (default: every key of ``distances``).

    Returns
    -------
    channels : tuple of str
    accuracy : float
        Their leave-one-out accuracy over the members.
    """
    from itertools import combinations

    cands = list(candidates if candidates is not None else distances)
    idx = np.arange(len(classes)) if members is None else np.asarray(members, dtype=np.int64)
    if idx.size < 2 or not cands:
        raise InvalidInputError("select_channels needs at least two members and one channel")
    y = np.asarray(classes, dtype=object)[idx]
    m = idx.size
    # scaled[c][a, b]: channel c's distance of member a to member b over a's median to the other
    # members (the median recognize would use with the members minus a as exemplars).
    scaled = np.empty((len(cands), m, m))
    for k, c in enumerate(cands):
        sub = np.asarray(distances[c], dtype=np.float64)[np.ix_(idx, idx)]
        for a in range(m):
            row = np.delete(sub[a], a)
            med = _median_scale(row[:, None])[0]
            r = sub[a] / med
            scaled[k, a] = np.where(np.isnan(r), 1.0, r)
        scaled[k][np.arange(m), np.arange(m)] = np.inf
    best: tuple[tuple[float, int, int], tuple[int, ...]] | None = None
    order = 0
    for r in range(len(cands), 0, -1):
        for sub in combinations(range(len(cands)), r):
            total = scaled[list(sub)].sum(axis=0)
            acc = float(np.mean(y[total.argmin(axis=1)] == y))
            key = (acc, r, -order)
            order += 1
            if best is None or key > best[0]:
                best = (key, sub)
    assert best is not None
    return tuple(cands[k] for k in best[1]), best[0][0]


def recognize(
    segmentation: Segmentation | PartGraph,
    ontology: Ontology | None = None,
    *,
    alpha: float = 0.5,
    exemplars: ExemplarSet | str | None = "builtin",
    override: Mapping[str, Any] | None = None,
    channels: Sequence[str] | None = None,
) -> Recognition:
    """Recognise the class of a segmented object and tag its parts.

    Parameters
    ----------
    segmentation : Segmentation or PartGraph
        The object (``partgrasp.segment(mesh)``), or its part graph.
    ontology : Ontology, optional
        Class prototypes; :func:`partgrasp.ontology.default_ontology` when omitted.
    alpha : float in [0, 1]
        Weight of the geometric term (0: the paper's purely structural match).
    exemplars : ExemplarSet, "builtin" or None
        Segmented training models: classes are then ranked by a fused distance to the exemplars
        (graph match plus whole-shape histograms, see :func:`_fused_scores`), the prototypes
        taking part with their graph match. Tags always come from the prototype match. ``"builtin"`` (default) uses
        :func:`builtin_exemplars`, the project's procedural objects; ``None`` uses the prototypes
        alone (the paper's setting).
    override : mapping, optional
        ``{"class": name}`` forces the class; ``{"parts": {"arm1": 4, ...}}`` puts prototype part
        ``arm1`` on object part 4 (swapping with whichever part held it) — how a user resolves a
        symmetric ambiguity such as which arm is the left one. Recorded in the result.
    channels : sequence of str, optional
        What exemplar ranking fuses: ``"graph"`` (the match score) and descriptor names of
        :attr:`PartGraph.descriptors`. Default: the exemplar set's own ``channels`` if it has
        them, else the graph and every descriptor of the query, at equal weight.
        :func:`select_channels` chooses a subset from training exemplars. When no channels
        are named and the exemplar set carries a :class:`KernelClassifier`
        (:func:`fit_kernel_classifier`), classes are ranked by its decision values instead (score
        1 − value, ``via`` ``"kernel"``) over its own channels.

    Returns
    -------
    Recognition

    Raises
    ------
    InvalidInputError
        For an object without parts, a bad ``alpha``, or an override naming an unknown class,
        prototype part or object part.
    """
    start = time.perf_counter()
    onto = ontology if ontology is not None else default_ontology()
    if not 0.0 <= float(alpha) <= 1.0:
        raise InvalidInputError(f"alpha must be in [0, 1], got {alpha!r}")
    if isinstance(exemplars, str):
        if exemplars != "builtin":
            raise InvalidInputError(f"exemplars must be an ExemplarSet, 'builtin' or None; got {exemplars!r}")
        exemplars = builtin_exemplars()
    if isinstance(segmentation, PartGraph):
        graph = segmentation
    else:
        # Descriptors cost about a second; only exemplars that carry some can use them (the
        # built-in exemplars carry none).
        wanted = exemplars is not None and any(g.descriptors for g in exemplars.graphs)
        graph = part_graph(segmentation, descriptors=wanted)
    override = dict(override or {})
    unknown = sorted(set(override) - {"class", "parts"})
    if unknown:
        raise InvalidInputError(f"override: unknown key(s) {', '.join(unknown)} (use class, parts)")
    proto_match = {name: match_part_graphs(graph, proto, alpha) for name, proto in onto.items()}
    best: dict[str, tuple[float, str]] = {n: (m.score, "prototype") for n, m in proto_match.items()}
    if exemplars is not None and len(exemplars):
        if channels is None and exemplars.classifier is not None:
            best = _kernel_scores(graph, exemplars, proto_match, alpha)
        else:
            best = _fused_scores(graph, exemplars, proto_match, alpha, set(onto),
                                 channels if channels is not None else exemplars.channels)
    scores = []
    for name, proto in onto.items():
        mt = proto_match[name]
        perm = tuple(proto.part_ids[j] if j >= 0 else None for j in mt.permutation)
        scores.append(ClassScore(name, best[name][0], mt.structural, mt.geometric, perm,
                                 best[name][1]))
    scores.sort(key=lambda c: (c.score, c.name))
    chosen = scores[0]
    if "class" in override:
        forced = override["class"]
        match = [c for c in scores if c.name == forced]
        if not match:
            raise InvalidInputError(f"override: no class {forced!r} in the ontology ({', '.join(onto)})")
        chosen = match[0]
    proto = onto[chosen.name]
    perm = _tagging_match(graph, proto, list(chosen.permutation), alpha)
    if "parts" in override:
        if not isinstance(override["parts"], Mapping):
            raise InvalidInputError("override: parts must map prototype part ids to object parts")
        perm = _apply_override(proto, perm, override["parts"])
    missing = tuple(pid for pid in proto.part_ids if pid not in perm)
    return Recognition(chosen.name, tuple(scores), tuple(_annotate(proto, perm, graph)), override,
                       time.perf_counter() - start, missing)

