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
kernel signature), Rustamov 2007 (global point signature and its D2 distribution), Kazhdan, Funkhouser,
Rusinkiewicz 2004 (symmetry descriptors: a shape compared with its own rotations) for the axial
descriptors of surfaces of revolution (vases, cups, bearings).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree
from scipy.sparse.linalg import eigsh

__all__ = [
    "AXIAL_ANGLES",
    "DESCRIPTOR_NAMES",
    "axial_descriptors",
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
    "g2", "g2_area", "ecc_hist", "shape_dna", "hks_hist", "gps_d2", "scalars", "axial",
    "axial_profile")

AXIAL_ANGLES: np.ndarray = 2.0 * np.pi * np.arange(1, 7) / 7.0
"""Rotations a surface of revolution maps onto itself in :func:`axial_descriptors`: multiples of
2π/7, so no box, four-legged table or three-armed shape (discrete symmetries of order 2-6) passes
for a round one; the set is closed under negation, so the sign of the axis does not matter."""

AXIAL_SAMPLES = 12000
"""Surface samples of :func:`axial_descriptors` (on the unit-area copy: about 0.009 apart)."""

AXIAL_TOLERANCE = 0.03
"""A rotated sample lies "on the surface" within this distance of a sample (unit-area units:
about three sample spacings, so sampling alone never breaks a true symmetry)."""

AXIAL_BINS = 16
"""Height bins of the radius profile along the symmetry axis (fixed a priori)."""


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


def _surface_samples(v: np.ndarray, f: np.ndarray, n: int,
                     rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Area-uniform points and their faces' unit normals."""
    fa = _face_areas(v, f)
    face = rng.choice(len(f), size=n, p=fa / fa.sum())
    r1, r2 = np.sqrt(rng.random(n)), rng.random(n)
    t = v[f[face]]
    pts = ((1 - r1)[:, None] * t[:, 0] + (r1 * (1 - r2))[:, None] * t[:, 1]
           + (r1 * r2)[:, None] * t[:, 2])
    nrm = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return pts, nrm / np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)


def _revolution_axis(p: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The axis whose line complex the surface normals fit best (Pottmann & Randrup 1998).

    Every normal line of a surface of revolution meets the axis, i.e. with the axis's Plücker
    coordinates (a, ā), |a| = 1, each normal (n, p × n) satisfies (p × n)·a + n·ā = 0. Least
    squares over the samples: ā = −C⁻¹Bᵀa eliminates ā, and a is the smallest eigenvector of
    the Schur complement A − B C⁻¹ Bᵀ of M = Σ [p×n; n][p×n; n]ᵀ. Returns the direction and
    the axis's point nearest the origin (a × ā).
    """
    g = np.hstack([np.cross(p, n), n])
    M = g.T @ g / len(g)
    A, B, C = M[:3, :3], M[:3, 3:], M[3:, 3:]
    # C = Σ n nᵀ is well conditioned on any closed surface (normals point every way).
    S = A - B @ np.linalg.solve(C, B.T)
    _, vec = np.linalg.eigh(0.5 * (S + S.T))
    a = vec[:, 0]
    abar = -np.linalg.solve(C, B.T @ a)
    return a, np.cross(a, abar)


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def axial_descriptors(vertices: np.ndarray, faces: np.ndarray, *,
                      seed: int = 0) -> dict[str, np.ndarray]:
    """How much of the surface is a surface of revolution, and the radius profile of that part.

    SHREC'07's vases share little but a turned body (an amphora with handles, a flask, a jug, a
    kylix, a vase on a plinth): no other descriptor here sees that. Following the symmetry
    descriptors of Kazhdan et al. 2004 (a shape compared with its own rotations), the surface is
    sampled on its unit-area copy; candidate axes are the three principal axes through the
    centroid (a symmetry axis is an eigenvector of the inertia, but a near-isotropic inertia, a
    cone's, leaves the eigenvectors arbitrary) and the axis fitted to the normals
    (:func:`_revolution_axis`). About each, every sample is rotated by the angles of
    :data:`AXIAL_ANGLES`; a sample is *symmetric* when every rotated copy lands within
    :data:`AXIAL_TOLERANCE` of the sampled surface. The axis with the largest symmetric share is
    the symmetry axis. Handles, spouts and plinth corners are the non-symmetric rest.

    Returns
    -------
    dict
        ``axial`` : (2,) float — the symmetric share of the surface (0: nothing is round, 1: a
        surface of revolution) and half the log aspect (length along the axis over the largest
        diameter of the symmetric part), so that their L1 difference weighs a factor e² in
        aspect like the whole range of the share.
        ``axial_profile`` : (16,) float — the radius profile of the symmetric part: per height
        bin along the axis, the 90th percentile of the distance to the axis, over its largest
        value (the outer wall of a hollow body; scale-free). :func:`descriptor_distance`
        compares it in both directions along the axis (the axis has no sign).
    """
    f = np.asarray(faces, dtype=np.int64)
    v = _normalise_area(np.asarray(vertices, dtype=np.float64), f)
    p, nrm = _surface_samples(v, f, AXIAL_SAMPLES, np.random.default_rng(seed))
    centre = p.mean(axis=0)
    q = p - centre
    _, axes = np.linalg.eigh(q.T @ q / len(q))
    cands = [(axes[:, k], np.zeros(3)) for k in range(3)]
    fit_axis, fit_point = _revolution_axis(q, nrm)
    cands.append((fit_axis, fit_point))
    tree = cKDTree(q)
    best: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None
    for axis, point in cands:
        ok = np.ones(len(q), dtype=bool)
        for angle in AXIAL_ANGLES:
            # Only still-symmetric samples need testing against the next rotation.
            idx = np.flatnonzero(ok)
            R = _rotation_about(axis, angle)
            d, _ = tree.query((q[idx] - point) @ R.T + point,
                              distance_upper_bound=AXIAL_TOLERANCE)
            ok[idx[~np.isfinite(d)]] = False
        share = float(ok.mean())
        if best is None or share > best[0]:
            best = (share, axis, point, ok)
    assert best is not None
    share, axis, point, ok = best
    q = q - point
    h = q @ axis
    r = np.linalg.norm(q - np.outer(h, axis), axis=1)
    # Too few symmetric samples for a profile (a shape with no round part): the whole surface's,
    # which the share (near 0) then discounts in the comparison anyway.
    hs, rs = (h[ok], r[ok]) if ok.sum() >= 0.05 * len(q) else (h, r)
    lo, hi = np.percentile(hs, [1.0, 99.0])
    b = np.clip(((hs - lo) / max(hi - lo, 1e-12) * AXIAL_BINS).astype(np.int64), 0,
                AXIAL_BINS - 1)
    prof = np.zeros(AXIAL_BINS)
    for j in range(AXIAL_BINS):
        if np.any(b == j):
            prof[j] = np.percentile(rs[b == j], 90.0)
    rmax = max(float(prof.max()), 1e-12)
    aspect = max(hi - lo, 1e-12) / (2.0 * rmax)
    return {"axial": np.array([share, 0.5 * np.log(aspect)]), "axial_profile": prof / rmax}


def compute_descriptors(vertices: np.ndarray, faces: np.ndarray, *, seed: int = 0,
                        ) -> dict[str, np.ndarray]:
    """Every descriptor of :data:`DESCRIPTOR_NAMES` for one closed mesh (seeded, repeatable)."""
    out = geodesic_descriptors(vertices, faces, seed=seed)
    out.update(spectral_descriptors(vertices, faces, seed=seed))
    out["scalars"] = global_scalars(vertices, faces)
    out.update(axial_descriptors(vertices, faces, seed=seed))
    return out


def descriptor_distance(name: str, a: np.ndarray, b: np.ndarray) -> float:
    """The distance recognition compares descriptor ``name`` by.

    L1 for histograms (they sum to one); for the axial profile the mean absolute difference, the
    smaller of the two orientations along the axis; for ShapeDNA the mean absolute log ratio (eigenvalues
    span orders of magnitude; Reuter et al. compare normalised spectra); for the scalars the L1
    difference (genus counts handles; the two logs are already ratios).
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        return float("nan")
    if name == "axial_profile":
        # The symmetry axis has no direction: compare the profiles both ways up.
        return float(min(np.abs(a - b).mean(), np.abs(a - b[::-1]).mean()))
    if name == "shape_dna":
        return float(np.abs(np.log(np.maximum(a, 1e-12)) - np.log(np.maximum(b, 1e-12))).mean())
    return float(np.abs(a - b).sum())

