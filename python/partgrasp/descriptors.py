"""Whole-shape descriptors for recognition, invariant to pose and uniform scale (paper §III-A).

The part graph alone cannot separate classes whose graphs coincide (the paper's plier vs table);
recognition with exemplars therefore also compares whole-shape signatures. SHREC'07's watertight
track is an *articulated* set (bent limbs, opened jaws), so the descriptors here are intrinsic
(built from geodesic or spectral quantities of the surface, unchanged by bending) wherever
possible, and every one is normalised by the surface area or by its own mean, so a scaled copy
gives the same numbers.

Each function takes a closed triangle mesh as arrays ``vertices : (n, 3) float`` and
``faces : (m, 3) int``; :func:`compute_descriptors` computes them all on one decimated copy
(a fixed vertex budget makes the discrete quantities comparable across models of very different
resolution) and returns a ``{name: (k,) float}`` dict of the kind
:attr:`partgrasp.recognition.PartGraph.descriptors` holds.

References: Osada et al. 2002 (shape distributions: D2, and the G2 variant with geodesic
distances; Hamza & Krim 2003 "geodesic shape distributions"), Reuter, Wolter, Peinecke 2006
(ShapeDNA: the Laplace-Beltrami spectrum, area-normalised), Sun, Ovsjanikov, Guibas 2009 (heat
kernel signature), Rustamov 2007 (global point signature and its D2 distribution).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
from scipy.sparse.linalg import eigsh

__all__ = [
    "DESCRIPTOR_NAMES",
    "compute_descriptors",
    "cotangent_laplacian",
    "descriptor_distance",
    "geodesic_descriptors",
    "global_scalars",
    "spectral_descriptors",
]

BINS = 32
"""Histogram bins of every distribution descriptor (fixed a priori, like the existing mu_hist)."""

N_EIGEN = 40
"""Laplace-Beltrami eigenvalues kept for ShapeDNA (Reuter et al. use 10-50)."""

DESCRIPTOR_NAMES: tuple[str, ...] = (
    "g2", "g2_area", "ecc_hist", "shape_dna", "hks_hist", "gps_d2", "scalars")


def _face_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def _vertex_areas(v: np.ndarray, f: np.ndarray, fa: np.ndarray | None = None) -> np.ndarray:
    fa = _face_areas(v, f) if fa is None else fa
    return np.bincount(f.ravel(), weights=np.repeat(fa / 3.0, 3), minlength=len(v))


def cotangent_laplacian(vertices: np.ndarray,
                        faces: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """The cotangent stiffness matrix (positive semi-definite) and the lumped mass (vertex areas).

    Returns
    -------
    L : (n, n) sparse float
        ``L[i, j] = -(cot α + cot β) / 2`` for an edge, rows summing to zero.
    mass : (n,) float
        A third of the area of the faces around each vertex.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    n = len(v)
    rows, cols, vals = [], [], []
    for k in range(3):
        i, j, o = f[:, (k + 1) % 3], f[:, (k + 2) % 3], f[:, k]
        a, b = v[i] - v[o], v[j] - v[o]
        cross = np.linalg.norm(np.cross(a, b), axis=1)
        # Degenerate (zero-area) corners would give infinite cotangents; a tiny floor keeps the
        # matrix finite, and such faces carry no area so their weight is irrelevant anyway.
        cot = np.einsum("ij,ij->i", a, b) / np.maximum(cross, 1e-300)
        w = 0.5 * cot
        rows += [i, j]
        cols += [j, i]
        vals += [-w, -w]
    r, c, x = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    W = sp.coo_matrix((x, (r, c)), shape=(n, n)).tocsr()
    L = W - sp.diags(np.asarray(W.sum(axis=1)).ravel())
    return L.tocsr(), _vertex_areas(v, f)


def _normalise_area(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    area = float(_face_areas(v, f).sum())
    c = v.mean(axis=0)
    return (v - c) / np.sqrt(max(area, 1e-300))


def _hist(x: np.ndarray, lo: float, hi: float, weights: np.ndarray | None = None) -> np.ndarray:
    h = np.histogram(np.clip(x, lo, hi - 1e-12), bins=BINS, range=(lo, hi), weights=weights)[0]
    h = h.astype(np.float64)
    return h / max(float(h.sum()), 1e-300)


def geodesic_descriptors(vertices: np.ndarray, faces: np.ndarray, *, n_sources: int = 128,
                         seed: int = 0) -> dict[str, np.ndarray]:
    """Geodesic shape distributions from edge-graph geodesics between sampled vertices.

    Returns ``g2`` (distances between sample pairs over their mean: articulation invariant,
    unlike D2), ``g2_area`` (the log of the same distances over √area: keeps how long the shape
    is relative to its surface) and ``ecc_hist`` (each vertex's mean geodesic distance to the
    samples over the smallest such mean, area-weighted: Hilaga's μ without min-max scaling).
    Edge-graph (Dijkstra) distances overestimate geodesics by a few percent; the bias is alike on
    every model decimated to the same budget, so it cancels in comparisons.
    """
    v = _normalise_area(np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.int64))
    f = np.asarray(faces, dtype=np.int64)
    n = len(v)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    w = np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1)
    G = sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    va = _vertex_areas(v, f)
    rng = np.random.default_rng(seed)
    src = rng.choice(n, size=min(n_sources, n), replace=False, p=va / va.sum())
    D = dijkstra(G, directed=False, indices=src)
    D[~np.isfinite(D)] = 0.0  # one component is validated upstream; guard anyway
    iu = np.triu_indices(len(src), 1)
    pair = D[:, src][iu]
    g2 = _hist(pair / max(float(pair.mean()), 1e-300), 0.0, 3.0)
    g2_area = _hist(np.log(np.maximum(pair, 1e-6)), -3.0, 1.5)
    ecc = D.mean(axis=0)
    ecc_hist = _hist(ecc / max(float(ecc.min()), 1e-300), 1.0, 3.0, weights=va)
    return {"g2": g2, "g2_area": g2_area, "ecc_hist": ecc_hist}


def spectral_descriptors(vertices: np.ndarray, faces: np.ndarray, *, k: int = N_EIGEN,
                         n_pairs: int = 20000, seed: int = 0) -> dict[str, np.ndarray]:
    """ShapeDNA, heat-kernel-signature histogram and GPS D2 from one eigen-decomposition.

    On the mesh scaled to unit area, the generalised problem L φ = λ M φ (cotangent L, lumped M)
    gives the first ``k`` non-zero eigenvalues. ``shape_dna`` is λ_i / (4π i): Weyl's law makes
    these tend to 1, so the vector compares like shapes term by term (Reuter et al. 2006).
    ``hks_hist``: area-weighted histograms of log HKS(x, t) at four times from 0.1/λ₁ to 4/λ₁
    (Sun et al. 2009 sample t over [4 ln 10/λ_max, 4 ln 10/λ₁]; with 40 modes only the coarse
    end is resolved), each HKS over its mean. ``gps_d2``: distances between random surface
    vertices in the global-point-signature embedding φ_i/√λ_i (Rustamov 2007), over their mean.
    """
    f = np.asarray(faces, dtype=np.int64)
    v = _normalise_area(np.asarray(vertices, dtype=np.float64), f)
    n = len(v)
    k = int(min(k, n - 2))
    L, mass = cotangent_laplacian(v, f)
    M = sp.diags(mass)
    # Shift-invert about a small negative value: L is singular (constants), L - σM is not.
    lam, phi = eigsh(L, k=k + 1, M=M, sigma=-1e-3, which="LM")
    order = np.argsort(lam)
    lam, phi = lam[order][1:], phi[:, order][:, 1:]
    lam = np.maximum(lam, 1e-12)
    dna = lam / (4.0 * np.pi * np.arange(1, k + 1))
    hks = []
    for c in (0.1, 0.4, 1.0, 4.0):
        t = c / lam[0]
        h = (phi ** 2 * np.exp(-lam * t)).sum(axis=1) + 1.0  # +1: the constant mode (unit area)
        hks.append(_hist(np.log(h / np.average(h, weights=mass)), -1.5, 1.5, weights=mass))
    gps = phi / np.sqrt(lam)
    rng = np.random.default_rng(seed)
    i = rng.choice(n, size=n_pairs, p=mass / mass.sum())
    j = rng.choice(n, size=n_pairs, p=mass / mass.sum())
    d = np.linalg.norm(gps[i] - gps[j], axis=1)
    gps_d2 = _hist(d / max(float(d.mean()), 1e-300), 0.0, 3.0)
    return {"shape_dna": dna, "hks_hist": np.concatenate(hks), "gps_d2": gps_d2}


def global_scalars(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(genus, log sphericity, log hull-volume ratio): topology and bulk, scale invariant.

    Sphericity 36πV²/A³ is 1 for a ball and small for thin shapes; the ratio of the volume to
    its convex hull's separates compact busts and vases from spread-out limbs. Neither is
    articulation invariant; genus (from the Euler characteristic of the closed mesh) is.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    e = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1),
                  axis=0)
    chi = len(np.unique(f)) - len(e) + len(f)
    genus = max(0.0, (2 - chi) / 2.0)
    area = float(_face_areas(v, f).sum())
    c = v.mean(axis=0)
    vol = abs(float(np.einsum("ij,ij->i", v[f[:, 0]] - c,
                              np.cross(v[f[:, 1]] - c, v[f[:, 2]] - c)).sum()) / 6.0)
    from scipy.spatial import ConvexHull

    hull = ConvexHull(v).volume
    sph = 36.0 * np.pi * vol ** 2 / max(area ** 3, 1e-300)
    return np.array([genus, np.log(max(sph, 1e-12)), np.log(max(vol / max(hull, 1e-300), 1e-12))])


def compute_descriptors(vertices: np.ndarray, faces: np.ndarray, *, seed: int = 0,
                        ) -> dict[str, np.ndarray]:
    """Every descriptor of :data:`DESCRIPTOR_NAMES` for one closed mesh (seeded, repeatable)."""
    out = geodesic_descriptors(vertices, faces, seed=seed)
    out.update(spectral_descriptors(vertices, faces, seed=seed))
    out["scalars"] = global_scalars(vertices, faces)
    return out


def descriptor_distance(name: str, a: np.ndarray, b: np.ndarray) -> float:
    """The distance recognition compares descriptor ``name`` by.

    L1 for histograms (they sum to one); for ShapeDNA the mean absolute log ratio (eigenvalues
    span orders of magnitude; Reuter et al. compare normalised spectra); for the scalars the L1
    difference (genus counts handles; the two logs are already ratios).
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        return float("nan")
    if name == "shape_dna":
        return float(np.abs(np.log(np.maximum(a, 1e-12)) - np.log(np.maximum(b, 1e-12))).mean())
    return float(np.abs(a - b).sum())

