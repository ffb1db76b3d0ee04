"""Procedural watertight test objects with ground-truth part labels.

Every object is a boolean union (and, for the cup, a difference) of simple
primitives computed with `manifold3d`, so the result is a watertight,
2-manifold, single-component, outward-oriented triangle mesh.  Each
primitive is tagged with a manifold *original ID* before the booleans; the
output mesh keeps, for every triangle, the ID of the primitive whose surface
it lies on, which gives exact per-face part labels for free.

Conventions shared by all objects:

* Units are metres, at the scale of the tabletop objects of the paper's
  experiments (cup 0.08 m tall, table top 0.25 m, chair 0.26 m tall, plier
  0.15 m long, horse 0.2 m long, human 0.19 m tall).
* The object rests on ``z = 0`` (its minimum ``z`` is exactly 0) and its
  axis-aligned bounding box is centred on ``x = y = 0``.  "Front" is ``+x``
  and "left" is ``+y``.
* ``seed = 0`` gives the canonical proportions listed in each builder's
  docstring.  Any other seed multiplies every size parameter by an
  independent factor ``1 + U(-jitter, jitter)`` drawn from
  ``np.random.default_rng(seed)`` in the order the parameters are listed.
  A parameter passed explicitly is used exactly and is never jittered; the
  draw for it is still consumed, so overriding one parameter does not change
  the jitter of the others.
* ``resolution`` is the minimum number of segments of every full circle.
  The mesh is then refined so that no edge is much longer than the edge
  length at which the surface would hold about ``2 * resolution**2``
  vertices; round parts thinner than that keep their ``resolution``
  segments.  At the default (32) objects have 1.4K (sphere) to 6.5K
  (horse) vertices.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import manifold3d as m3d
import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:  # pragma: no cover - typing only
    from partgrasp.mesh import Mesh

__all__ = [
    "BuiltinObject",
    "DEFAULT_JITTER",
    "available_objects",
    "builtin_from_spec",
    "make_object",
    "cup",
    "table",
    "chair",
    "plier",
    "fourleg",
    "human",
    "sphere",
    "cylinder",
    "torus",
    "box",
]

DEFAULT_JITTER = 0.15
"""Default relative jitter of size parameters for ``seed != 0``."""

# A triangle is treated as degenerate if its smallest altitude is below this
# fraction of the bounding-box diagonal (0.1 um for a 0.1 m object).  Where
# three primitives meet, manifold can leave needles 1e-12..1e-9 m thick that
# its own cleanup will not collapse because they separate different original
# IDs.  Features here are millimetres, so removing anything thinner than a
# micron changes no shape, while legitimate slivers are far thicker.
_DEGENERATE_REL_HEIGHT = 1e-6

# Final refinement splits only edges longer than this multiple of the target
# edge length: splitting every edge just above target would quadruple the
# triangle count for no gain in uniformity.
_REFINE_FACTOR = 1.5

# Edges between faces whose normals differ by less than this are flipped to
# Delaunay (see _delaunay_flips): 1 degree moves the surface by about 1% of an
# edge length at most, well inside the tessellation error of the primitives.
_FLIP_DIHEDRAL = math.radians(1.0)

_Manifold = m3d.Manifold


@dataclass(frozen=True, eq=False)
class BuiltinObject:
    """A generated object: a closed triangle mesh with per-face part labels.

    ``eq=False`` because the fields are arrays, for which the generated
    ``__eq__``/``__hash__`` would be ambiguous; the arrays are read-only so
    the object is immutable in fact as well as in name.

    Attributes
    ----------
    name : str
        Builder name, e.g. ``"cup"``.
    object_class : str
        SHREC'07 class name (``"cup"``, ``"table"``, ``"chair"``,
        ``"plier"``, ``"fourleg"``, ``"human"``) or ``"primitive"``.
    vertices : (n, 3) float64
        Vertex positions in metres, C-contiguous, no duplicates.
    faces : (m, 3) int64
        Counter-clockwise (outward) vertex indices, C-contiguous.
    face_parts : (m,) int64
        Part instance of each face, an index into `part_tags`.
    part_tags : tuple of str
        Semantic tag of each part instance, e.g. ``("body", "handle")``.
    params : dict
        The parameters actually used: every size parameter (after jitter)
        plus ``seed``, ``resolution`` and ``jitter``.
    """

    name: str
    object_class: str
    vertices: np.ndarray
    faces: np.ndarray
    face_parts: np.ndarray
    part_tags: tuple[str, ...]
    params: dict = field(default_factory=dict)

    @property
    def vertex_parts(self) -> np.ndarray:
        """(n,) int64 : part of each vertex, by majority of incident faces.

        Ties go to the lowest part id.
        """
        n, k = len(self.vertices), len(self.part_tags)
        counts = np.zeros((n, k), dtype=np.int64)
        np.add.at(counts, (self.faces.ravel(), np.repeat(self.face_parts, 3)), 1)
        return np.argmax(counts, axis=1).astype(np.int64)  # first max = lowest id

    def to_mesh(self) -> Mesh:
        """Return the geometry as a :class:`partgrasp.mesh.Mesh` (which copies it)."""
        from partgrasp.mesh import Mesh  # lazy: objects must not need the compiled core

        return Mesh(self.vertices, self.faces)


# ----------------------------------------------------------------------------
# Geometry helpers
# ----------------------------------------------------------------------------


class _Ctx:
    """Tessellation settings for one build: minimum segments, target edge."""

    def __init__(self, resolution: int, max_edge: float) -> None:
        self.resolution = resolution
        self.max_edge = max_edge

    def n(self, radius: float) -> int:
        """Segments for a full circle of `radius` (a multiple of 4)."""
        n = self.resolution
        if math.isfinite(self.max_edge):
            n = max(n, math.ceil(2.0 * math.pi * radius / self.max_edge))
        # Cap so a tiny max_edge cannot explode a large sphere.
        n = min(n, 4 * self.resolution)
        return 4 * math.ceil(n / 4)

    def n_fillet(self, radius: float) -> int:
        """Segments for small rounding radii, where full resolution is waste."""
        return max(8, self.n(radius) // 2 // 4 * 4)


def _frame(p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(3, 4) transform taking the +z axis segment [0, |p1-p0|] onto p0 -> p1."""
    d = p1 - p0
    d = d / np.linalg.norm(d)
    a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, d)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)  # (u, v, d) is right-handed, so no mirroring
    return np.column_stack([u, v, d, p0])


def _arc(cx: float, cz: float, r: float, a0: float, a1: float, n: int) -> list:
    """Points of an arc in the (r, z) half-plane, endpoints included."""
    t = np.linspace(math.radians(a0), math.radians(a1), max(n, 1) + 1)
    return [(cx + r * math.cos(a), cz + r * math.sin(a)) for a in t]


def _revolve(profile: list, n: int, max_edge: float) -> _Manifold:
    """Revolve a closed (r, z) profile whose first and last points lie on the axis.

    Off-axis edges are subdivided to `max_edge` so flat caps get concentric
    rings instead of the long slivers of an ear-clipped polygon.
    """
    pts = []
    for (r0, z0), (r1, z1) in zip(profile[:-1], profile[1:], strict=True):
        k = 1
        if math.isfinite(max_edge):
            k = max(1, math.ceil(math.hypot(r1 - r0, z1 - z0) / max_edge))
        pts.extend((r0 + (r1 - r0) * i / k, z0 + (z1 - z0) * i / k) for i in range(k))
    pts.append(profile[-1])
    poly = np.array(pts, dtype=np.float64)
    # cos(pi/2) is 6e-17, not 0: pin the poles exactly on the axis, or the
    # revolve would make a ring of needles around each of them.
    poly[[0, -1], 0] = 0.0
    # Shoelace: CrossSection's positive fill rule needs counter-clockwise.
    x, y = poly[:, 0], poly[:, 1]
    if np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) < 0:
        poly = poly[::-1].copy()
    return m3d.CrossSection([poly]).revolve(n)


def _rod(p0: ArrayLike, p1: ArrayLike, r0: float, r1: float, ctx: _Ctx,
         rounded: bool = False) -> _Manifold:
    """Frustum from p0 (radius r0) to p1 (radius r1); hemispherical ends if rounded."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    h = float(np.linalg.norm(p1 - p0))
    n = ctx.n(max(r0, r1))
    if rounded:
        q = max(2, n // 4)
        profile = [(0.0, -r0), *_arc(0, 0, r0, -90, 0, q)[1:], *_arc(0, h, r1, 0, 90, q)]
    else:
        profile = [(0.0, 0.0), (r0, 0.0), (r1, h), (0.0, h)]
    return _revolve(profile, n, ctx.max_edge).transform(_frame(p0, p1))


def _ellipsoid(center: ArrayLike, radii: ArrayLike, ctx: _Ctx, rot_y_deg: float = 0.0) -> _Manifold:
    """Ellipsoid with semi-axes `radii`, optionally pitched about +y."""
    s = _Manifold.sphere(1.0, ctx.n(max(radii))).scale(tuple(float(r) for r in radii))
    if rot_y_deg:
        s = s.rotate((0.0, rot_y_deg, 0.0))
    return s.translate(tuple(float(c) for c in center))


def _grid_lines(a0: float, a1: float, max_edge: float, avoid: ArrayLike) -> np.ndarray:
    """About uniform grid lines from a0 to a1, none within a quarter cell of `avoid`.

    `avoid` holds coordinates where another primitive's face will cut this
    one; a grid line close to such a cut would leave a long strip of
    slivers along it after the boolean.
    """
    m = max(1, math.ceil((a1 - a0) / max_edge)) if math.isfinite(max_edge) else 1
    g = np.linspace(a0, a1, m + 1)
    cell = (a1 - a0) / m
    for c in avoid:
        if m < 2 or not a0 < c < a1:
            continue
        i = 1 + int(np.argmin(np.abs(g[1:-1] - c)))
        if abs(g[i] - c) < 0.25 * cell:
            g[i] = c + math.copysign(0.25 * cell, g[i] - c)
    return np.sort(g)


def _rounded_box(lo: ArrayLike, hi: ArrayLike, radius: float, ctx: _Ctx,
                 avoid: tuple = ((), (), ())) -> _Manifold:
    """Axis-aligned box [lo, hi] with all edges and corners rounded by `radius`.

    Built as a structured grid on the box surface whose lines in each edge
    band are placed at ``r * tan(theta)`` for uniform ``theta``, then pushed
    onto the rounded surface (``c + r * unit(p - c)``, ``c`` the nearest
    point of the inner box).  Unlike a convex hull of corner spheres this
    gives well-shaped quads everywhere, with flat faces gridded at about
    ``ctx.max_edge``; ``avoid[a]`` lists coordinates on axis ``a`` that grid
    lines keep away from (see :func:`_grid_lines`).
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    # Keep the fillets from meeting, which would leave zero-width strips.
    r = min(radius, 0.45 * float(np.min(hi - lo)))
    k = max(1, ctx.n_fillet(r) // 8) if r > 0 else 0
    band = r * np.tan(np.linspace(0.0, math.pi / 4, k + 1))[1:]
    axes = []
    for a in range(3):
        a0, a1 = lo[a] + r, hi[a] - r
        middle = _grid_lines(a0, a1, ctx.max_edge, avoid[a])
        axes.append(np.concatenate([a0 - band[::-1], middle, a1 + band]))

    # Grid the six faces in integer (ix, iy, iz) coordinates so vertices shared
    # by neighbouring faces merge exactly.
    keys, tris = [], []
    for a in range(3):
        u, w = (a + 1) % 3, (a + 2) % 3  # (u, w, a) is right-handed
        nu, nw = len(axes[u]), len(axes[w])
        iu, iw = np.meshgrid(np.arange(nu), np.arange(nw), indexing="ij")
        q = (iu[:-1, :-1] * nw + iw[:-1, :-1]).ravel()
        quads = np.column_stack([q, q + nw, q + nw + 1, q + 1])
        for side in (0, len(axes[a]) - 1):
            key = np.empty((nu * nw, 3), dtype=np.int64)
            key[:, a], key[:, u], key[:, w] = side, iu.ravel(), iw.ravel()
            t = np.vstack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]) + sum(map(len, keys))
            tris.append(t if side else t[:, ::-1])
            keys.append(key)
    keys = np.vstack(keys)
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[np.vstack(tris)]
    pts = np.column_stack([axes[a][uniq[:, a]] for a in range(3)])
    if r > 0:
        c = np.clip(pts, lo + r, hi - r)
        d = pts - c
        pts = c + r * d / np.linalg.norm(d, axis=1, keepdims=True)
    mesh = m3d.Mesh64(vert_properties=np.ascontiguousarray(pts),
                      tri_verts=np.ascontiguousarray(faces, dtype=np.uint64))
    return _Manifold(mesh)


def _torus(major: float, minor: float, ctx: _Ctx, degrees: float = 360.0) -> _Manifold:
    """Torus about +z; a partial one starts on +x and turns towards +y."""
    ring = m3d.CrossSection.circle(minor, ctx.n(minor)).translate((major, 0.0))
    return ring.revolve(ctx.n(major + minor), degrees)


def _bar(p0: ArrayLike, p1: ArrayLike, bow: float, w0: float, w1: float, thickness: float,
         ctx: _Ctx) -> _Manifold:
    """Flat bar lying in z = 0 from p0 to p1 (2-D), bowed sideways by `bow`.

    The in-plane width tapers linearly from w0 to w1 and both ends are
    rounded (half-ellipsoids).  It is a revolved unit capsule warped onto the
    bent centreline with an elliptical cross-section kept perpendicular to
    it, so the sweep cannot fold onto itself for a bow small compared to the
    length, and it needs no boolean (which would leave slivers) for the tips.
    """
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = float(np.linalg.norm(d))
    side = np.array([-d[1], d[0]]) / length
    n = ctx.n(0.5 * max(w0, w1))
    c0, c1 = 0.5 * w0 / length, 0.5 * w1 / length  # tip lengths in units of u
    k = max(1, math.ceil(length / ctx.max_edge)) if math.isfinite(ctx.max_edge) else 1
    arc = np.linspace(0.0, math.pi / 2, max(2, n // 4) + 1)
    profile = [(math.sin(a), -c0 * math.cos(a)) for a in arc]
    profile += [(1.0, i / k) for i in range(1, k)]
    profile += [(math.cos(a), 1.0 + c1 * math.sin(a)) for a in arc]
    unit = _revolve(profile, n, math.inf)

    def warp(v: np.ndarray) -> np.ndarray:
        u = v[:, 2:3]
        uc = np.clip(u, 0.0, 1.0)  # the tips continue the end tangents straight
        tangent = d + bow * 4.0 * (1.0 - 2.0 * uc) * side
        centre = p0 + uc * d + bow * 4.0 * uc * (1.0 - uc) * side
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        centre += (u - uc) * length * tangent
        normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
        half_w = 0.5 * (w0 + (w1 - w0) * uc)
        xy = centre + normal * (v[:, 0:1] * half_w)
        return np.column_stack([xy, v[:, 1] * 0.5 * thickness])

    return unit.warp_batch(warp)


# ----------------------------------------------------------------------------
# Parameters, part bookkeeping, final checks
# ----------------------------------------------------------------------------


class _Parts:
    """Part instances and the manifold original IDs that belong to each."""

    def __init__(self) -> None:
        self.tags: list[str] = []
        self.by_id: dict[int, int] = {}

    def new(self, tag: str) -> int:
        self.tags.append(tag)
        return len(self.tags) - 1

    def mark(self, part: int, solid: _Manifold) -> _Manifold:
        """Give `solid` a fresh original ID owned by `part`."""
        solid = solid.as_original()
        self.by_id[solid.original_id()] = part
        return solid

    def add(self, tag: str, *solids: _Manifold) -> list:
        """New part made of `solids`; returns the marked solids."""
        part = self.new(tag)
        return [self.mark(part, s) for s in solids]


def _union(solids: list) -> _Manifold:
    return _Manifold.batch_boolean(solids, m3d.OpType.Add)


def _resolve(name: str, defaults: dict, given: dict, seed: int,
             jitter: float) -> dict:
    """Validated size parameters: explicit values, else jittered defaults."""
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise TypeError(f"{name}() got unknown parameter(s) {', '.join(map(repr, unknown))};"
                        f" valid parameters: {', '.join(defaults)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if not 0.0 <= jitter < 0.5:
        raise ValueError(f"jitter must be in [0, 0.5), got {jitter!r}")
    factors = np.ones(len(defaults))
    if seed != 0:
        factors = 1.0 + np.random.default_rng(int(seed)).uniform(-jitter, jitter, len(defaults))
    out = {}
    for (key, value), f in zip(defaults.items(), factors, strict=True):
        v = float(given[key]) if key in given else float(value) * float(f)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name}(): parameter {key!r} must be positive and finite, got {v!r}")
        out[key] = v
    return out


def _heights(v: np.ndarray, f: np.ndarray) -> tuple:
    """Edge lengths (m, 3) (edge i is opposite corner i) and smallest altitudes (m,)."""
    p = v[f]
    edges = np.linalg.norm(p[:, [2, 0, 1]] - p[:, [1, 2, 0]], axis=2)
    area2 = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    return edges, area2 / np.maximum(edges.max(axis=1), np.finfo(float).tiny)


def _remove_degenerate(v: np.ndarray, f: np.ndarray, face_parts: np.ndarray,
                       min_height: float) -> tuple:
    """Collapse needles and flip caps until no triangle is thinner than `min_height`.

    A needle (one edge much shorter than the others) or a micro-triangle
    (all edges within a few `min_height`) loses its shortest edge; a cap (a
    vertex almost on the opposite edge) has that edge flipped.  Both moves
    keep the mesh closed and 2-manifold: collapses are refused unless the
    link condition holds, flips unless the new edge is absent.  Vertices
    move by at most the collapsed edge's length, about a micron at most.
    """
    for _ in range(1000):
        edges, height = _heights(v, f)
        bad = np.flatnonzero(height < min_height)
        if len(bad) == 0:
            return v, f, face_parts
        t = int(bad[np.argmin(height[bad])])
        tri = f[t]
        k_short, k_long = int(np.argmin(edges[t])), int(np.argmax(edges[t]))
        if edges[t, k_short] < max(1e-3 * edges[t, k_long], 10.0 * min_height):
            a, b = int(tri[(k_short + 1) % 3]), int(tri[(k_short + 2) % 3])
            has_a, has_b = (f == a).any(axis=1), (f == b).any(axis=1)
            shared = np.flatnonzero(has_a & has_b)
            opposite = set(f[shared].ravel().tolist()) - {a, b}
            ring_a = set(f[has_a].ravel().tolist()) - {a}
            ring_b = set(f[has_b].ravel().tolist()) - {b}
            if len(shared) != 2 or (ring_a & ring_b) != opposite:
                raise RuntimeError("cannot collapse a degenerate triangle safely")
            keep = np.ones(len(f), dtype=bool)
            keep[shared] = False
            f = np.where(f == b, a, f)[keep]
            face_parts = face_parts[keep]
            f = f - (f > b)
            v = np.delete(v, b, axis=0)
        else:
            # Edge k_long joins a -> b in t; its twin runs b -> a in face u.
            c = int(tri[k_long])
            a, b = int(tri[(k_long + 1) % 3]), int(tri[(k_long + 2) % 3])
            rolled = [np.roll(f, -i, axis=1) for i in range(3)]
            u = next((int(i) for r in rolled
                      for i in np.flatnonzero((r[:, 0] == b) & (r[:, 1] == a))), None)
            d = int((set(f[u].tolist()) - {a, b}).pop()) if u is not None else None
            if d is None or (((f == c) | (f == d)).sum(axis=1) == 2).any():
                raise RuntimeError("cannot flip a degenerate triangle safely")
            f = f.copy()
            f[t], f[u] = (c, a, d), (c, d, b)
    raise RuntimeError("too many degenerate triangles")


def _delaunay_flips(v: np.ndarray, f: np.ndarray, face_parts: np.ndarray,
                    max_dihedral: float) -> np.ndarray:
    """Flip non-Delaunay edges between nearly coplanar faces of the same part.

    Manifold triangulates each cut face polygon with fans that leave long
    slivers along boolean cuts, and refinement then splits those into more.
    Flipping an edge whose opposite angles sum to more than pi is the
    classic cure; restricting it to faces of one part whose normals differ
    by less than `max_dihedral` (radians) keeps every part boundary and
    moves the surface by far less than the tessellation error.  Returns
    the new faces; vertices and face count are unchanged.
    """
    cos_max = math.cos(max_dihedral)
    m = len(f)
    # Directed edge i of face t runs f[t, i] -> f[t, i+1]; its opposite
    # corner is f[t, i+2].  Twins are found by sorting integer keys.
    tail, head = f.ravel(), np.roll(f, -1, axis=1).ravel()
    n = np.int64(len(v))
    key, twin_key = tail * n + head, head * n + tail
    order = np.argsort(key)
    twin = order[np.searchsorted(key[order], twin_key)]

    def corner_angles(ff: np.ndarray) -> np.ndarray:
        p = v[ff]
        u, w = np.roll(p, -1, axis=1) - p, np.roll(p, -2, axis=1) - p
        return np.arctan2(np.linalg.norm(np.cross(u, w), axis=2), np.sum(u * w, axis=2))

    ang = np.roll(corner_angles(f), -2, axis=1).ravel()  # angle opposite each edge
    nrm = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    t_of = np.repeat(np.arange(m), 3)
    cand = (tail < head) & (ang + ang[twin] > math.pi + 1e-9) \
        & (face_parts[t_of] == face_parts[t_of[twin]]) \
        & (np.sum(nrm[t_of] * nrm[t_of[twin]], axis=1) >= cos_max)
    if not cand.any():
        return f

    # Few edges qualify; flip them one by one with plain Python geometry.
    faces = f.tolist()
    pts = v.tolist()
    where = {}
    for t, (a, b, c) in enumerate(faces):
        where[a, b] = where[b, c] = where[c, a] = t

    def sub(p, q):
        return (p[0] - q[0], p[1] - q[1], p[2] - q[2])

    def cross(p, q):
        return (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])

    def dot(p, q):
        return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]

    def angle(p, q, r):  # at p
        u, w = sub(pts[q], pts[p]), sub(pts[r], pts[p])
        return math.atan2(math.sqrt(dot(*(cross(u, w),) * 2)), dot(u, w))

    def unit_normal(a, b, c):
        nn = cross(sub(pts[b], pts[a]), sub(pts[c], pts[a]))
        ln = math.sqrt(dot(nn, nn))
        return (nn[0] / ln, nn[1] / ln, nn[2] / ln) if ln > 0 else (0.0, 0.0, 0.0)

    def third(t, a, b):
        return next(x for x in faces[t] if x != a and x != b)

    stack = [(int(tail[i]), int(head[i])) for i in np.flatnonzero(cand)]
    for _ in range(100 * len(stack)):  # each flip raises the min angle; bound anyway
        if not stack:
            break
        a, b = stack.pop()
        t1, t2 = where.get((a, b)), where.get((b, a))
        if t1 is None or t2 is None or face_parts[t1] != face_parts[t2]:
            continue
        c, d = third(t1, a, b), third(t2, b, a)
        if c == d or (c, d) in where or (d, c) in where:
            continue
        if angle(c, a, b) + angle(d, b, a) <= math.pi + 1e-9:
            continue
        if dot(unit_normal(*faces[t1]), unit_normal(*faces[t2])) < cos_max:
            continue
        n1, n2 = unit_normal(c, a, d), unit_normal(c, d, b)
        if dot(n1, n2) < cos_max:  # the quad is not convex: flipping would fold it
            continue
        faces[t1], faces[t2] = [c, a, d], [c, d, b]
        del where[a, b], where[b, a]
        where[c, a] = where[a, d] = where[d, c] = t1
        where[c, d] = where[d, b] = where[b, c] = t2
        stack.extend([(a, d), (d, b), (b, c), (c, a)])
    return np.array(faces, dtype=np.int64)


_Builder = Callable[[dict, _Ctx], tuple]


def _build(name: str, seed: int, resolution: int, jitter: float,
           given: dict) -> BuiltinObject:
    builder, object_class, genus, defaults = _REGISTRY[name]
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)) \
            or resolution < 8:
        raise ValueError(f"resolution must be an integer >= 8, got {resolution!r}")
    p = _resolve(name, defaults, given, seed, jitter)
    # Pass 1 only measures the surface area, from which the target edge length
    # for ~2 * resolution**2 vertices follows (V ~ F/2, equilateral triangles).
    coarse, _ = builder(p, _Ctx(int(resolution), math.inf))
    target = 2.0 * resolution ** 2
    max_edge = math.sqrt(2.0 * coarse.surface_area() / (math.sqrt(3.0) * target))
    solid, parts = builder(p, _Ctx(int(resolution), max_edge))
    solid = solid.refine_to_length(_REFINE_FACTOR * max_edge)

    label = f"{name}({', '.join(f'{k}={v:.4g}' for k, v in p.items())})"
    if solid.status() != m3d.Error.NoError:
        raise RuntimeError(f"{label}: manifold error {solid.status()}")
    if len(solid.decompose()) != 1 or solid.genus() != genus:
        raise ValueError(f"{label}: these proportions give {len(solid.decompose())} "
                         f"component(s) of genus {solid.genus()}, expected 1 of genus {genus}")

    mesh = solid.to_mesh64()
    v = np.array(mesh.vert_properties, dtype=np.float64)[:, :3]
    f = np.array(mesh.tri_verts, dtype=np.int64)
    run_ids = list(mesh.run_original_id)
    run_tris = np.diff(np.asarray(mesh.run_index, dtype=np.int64)) // 3
    try:
        run_parts = [parts.by_id[i] for i in run_ids]
    except KeyError as exc:  # a primitive was not marked: a builder bug
        raise RuntimeError(f"{label}: unlabelled primitive {exc}") from None
    face_parts = np.repeat(np.asarray(run_parts, dtype=np.int64), run_tris)

    f = _delaunay_flips(v, f, face_parts, _FLIP_DIHEDRAL)
    diag = float(np.linalg.norm(np.ptp(v, axis=0)))
    try:
        v, f, face_parts = _remove_degenerate(v, f, face_parts, _DEGENERATE_REL_HEIGHT * diag)
    except RuntimeError as exc:
        raise RuntimeError(f"{label}: {exc}") from None

    # Translating in numpy rather than in manifold makes min z exactly 0.
    lo, hi = v.min(axis=0), v.max(axis=0)
    v -= np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])

    for a in (v, f, face_parts):
        a.setflags(write=False)
    params = dict(p, seed=int(seed), resolution=int(resolution), jitter=float(jitter))
    return BuiltinObject(name, object_class, np.ascontiguousarray(v), np.ascontiguousarray(f),
                         face_parts, tuple(parts.tags), params)


# ----------------------------------------------------------------------------
# Object builders: each returns (solid, parts) from resolved parameters.
# ----------------------------------------------------------------------------

_CUP = dict(height=0.08, radius=0.035, wall=0.004, bottom=0.006, fillet=0.006,
            handle_reach=0.02, handle_span=0.042, handle_thickness=0.009)


def _build_cup(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    body, handle = parts.new("body"), parts.new("handle")
    h, r, n = p["height"], p["radius"], ctx.n(p["radius"])
    # A fillet much larger than the floor and wall thicknesses would thin the
    # bottom corner through to the cavity.
    fo = min(p["fillet"], 0.5 * p["bottom"] + p["wall"], 0.5 * h)
    outer = [(0.0, 0.0), *_arc(r - fo, fo, fo, -90, 0, n // 4), (r, h), (0.0, h)]
    ri = r - p["wall"]
    fi = min(0.5 * fo, 0.5 * ri)
    # The cavity pokes above the rim so no face of it is coplanar with the rim.
    top = h + p["wall"]
    cavity = [(0.0, p["bottom"]), *_arc(ri - fi, p["bottom"] + fi, fi, -90, 0, n // 4),
              (ri, top), (0.0, top)]
    # Half torus in the xz plane, ends pointing back into the wall: its centre
    # line lies inside the wall, 0.6 of the thickness in from the outside, so
    # the ends bite into the wall but never reach the cavity.
    tube = 0.5 * p["handle_thickness"]
    ring = _torus(p["handle_reach"], tube, ctx, 180.0)
    ring = ring.rotate((0.0, 0.0, -90.0)).rotate((90.0, 0.0, 0.0))
    ring = ring.scale((1.0, 1.0, 0.5 * p["handle_span"] / p["handle_reach"]))
    ring = ring.translate((r - 0.6 * p["wall"], 0.0, 0.55 * h))
    solid = (parts.mark(body, _revolve(outer, n, ctx.max_edge)) + parts.mark(handle, ring)) \
        - parts.mark(body, _revolve(cavity, n, ctx.max_edge))
    return solid, parts


_TABLE = dict(top_length=0.25, top_width=0.18, top_thickness=0.014, height=0.16,
              leg_radius=0.009, leg_inset=0.022, edge_radius=0.004)

# Legs are listed counter-clockwise seen from above, starting at +x +y.
_QUADRANTS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


def _build_table(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    hl, hw, t, h = p["top_length"] / 2, p["top_width"] / 2, p["top_thickness"], p["height"]
    solids = parts.add("top", _rounded_box((-hl, -hw, h - t), (hl, hw, h), p["edge_radius"], ctx))
    for sx, sy in _QUADRANTS:
        x, y = sx * (hl - p["leg_inset"]), sy * (hw - p["leg_inset"])
        # Legs end inside the top (half its thickness) to avoid coplanar faces.
        leg = _rod((x, y, 0.0), (x, y, h - t / 2), p["leg_radius"], p["leg_radius"], ctx)
        solids += parts.add("leg", leg)
    return _union(solids), parts


_CHAIR = dict(seat_length=0.13, seat_width=0.13, seat_thickness=0.012, seat_height=0.12,
              back_height=0.13, back_thickness=0.01, leg_width=0.012, leg_inset=0.012,
              edge_radius=0.003)


def _build_chair(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    hl, hw, t, zs = p["seat_length"] / 2, p["seat_width"] / 2, p["seat_thickness"], p["seat_height"]
    er, bt = p["edge_radius"], p["back_thickness"]
    # The back stands on the rear (-x) edge, set in by twice the edge radius
    # so it cuts the seat's flat top rather than its rounded edge, where the
    # cut would run along the fillet's grid lines and leave slivers.  Inside
    # the seat it stops above the legs' tops so the two never touch along a
    # shared plane.
    x0, bw = -hl + 2.0 * er, hw - 2.0 * er
    lw = p["leg_width"] / 2
    legs_x = [s * (hl - p["leg_inset"]) + d for s in (1, -1) for d in (lw, -lw)]
    legs_y = [s * (hw - p["leg_inset"]) + d for s in (1, -1) for d in (lw, -lw)]
    seat = _rounded_box((-hl, -hw, zs - t), (hl, hw, zs), er, ctx,
                        avoid=((*legs_x, x0, x0 + bt), (*legs_y, bw, -bw), ()))
    solids = parts.add("seat", seat)
    solids += parts.add("back", _rounded_box((x0, -bw, zs - 0.4 * t),
                                             (x0 + bt, bw, zs + p["back_height"]), er, ctx,
                                             avoid=((), (), (zs,))))
    for sx, sy in _QUADRANTS:
        x, y = sx * (hl - p["leg_inset"]), sy * (hw - p["leg_inset"])
        leg = _rounded_box((x - lw, y - lw, 0.0), (x + lw, y + lw, zs - 0.6 * t), er, ctx,
                           avoid=((), (), (zs - t,)))
        solids += parts.add("leg", leg)
    return _union(solids), parts


_PLIER = dict(handle_length=0.095, jaw_length=0.045, handle_spread=0.028, jaw_spread=0.008,
              handle_width=0.012, jaw_width=0.011, bar_thickness=0.008, pivot_radius=0.009,
              pivot_thickness=0.011, handle_bow=0.005)


def _build_plier(p: dict, ctx: _Ctx) -> tuple:
    # Lying flat, jaws towards +x, slightly open so neither the jaws nor the
    # handles touch each other (that would close a loop through the pivot).
    # The pivot is its own part: the part graph is then a star of five nodes,
    # the same graph as a table's, which is the paper's known confusion.
    parts = _Parts()
    solids = []
    for s in (1, -1):
        end = (-p["handle_length"], s * p["handle_spread"])
        bar = _bar((0.0, 0.0), end, s * p["handle_bow"], p["handle_width"],
                   p["handle_width"], p["bar_thickness"], ctx)
        solids += parts.add("handle", bar)
    for s in (1, -1):
        jaw = _bar((0.0, 0.0), (p["jaw_length"], s * p["jaw_spread"]), 0.0, p["jaw_width"],
                   0.4 * p["jaw_width"], p["bar_thickness"], ctx)
        solids += parts.add("jaw", jaw)
    half = 0.5 * max(p["pivot_thickness"], 1.05 * p["bar_thickness"])
    solids += parts.add("pivot", _rod((0, 0, -half), (0, 0, half), p["pivot_radius"],
                                      p["pivot_radius"], ctx))
    return _union(solids), parts


_FOURLEG = dict(body_length=0.12, body_width=0.05, body_height=0.055, leg_length=0.065,
                leg_radius=0.008, neck_length=0.05, neck_radius=0.01, head_length=0.045,
                head_radius=0.011, tail_length=0.045, tail_radius=0.005)


def _build_fourleg(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    a, b, c = p["body_length"] / 2, p["body_width"] / 2, p["body_height"] / 2
    # The body's underside is leg_length up; the legs run on to its centre
    # plane, deep inside it.
    zb = p["leg_length"] + c
    solids = parts.add("body", _ellipsoid((0, 0, zb), (a, b, c), ctx))
    # Leg order: front left, front right, hind left, hind right.
    for sx, sy in _QUADRANTS[0], _QUADRANTS[3], _QUADRANTS[1], _QUADRANTS[2]:
        x, y = sx * 0.64 * a, sy * 0.56 * b
        solids += parts.add("leg", _rod((x, y, 0.0), (x, y, zb), 0.6 * p["leg_radius"],
                                        p["leg_radius"], ctx))
    up = math.radians(50.0)
    n0 = np.array([0.76 * a, 0.0, zb + 0.2 * c])
    n1 = n0 + p["neck_length"] * np.array([math.cos(up), 0.0, math.sin(up)])
    neck = _rod(n0, n1, p["neck_radius"], 0.8 * p["neck_radius"], ctx, rounded=True)
    hx = 0.5 * p["head_length"]
    # The head points forward and 30 degrees down, its back end on the neck.
    nose = math.radians(30.0)
    head = _ellipsoid(n1 + 0.6 * hx * np.array([math.cos(nose), 0.0, -math.sin(nose)]),
                      (hx, p["head_radius"], 1.1 * p["head_radius"]), ctx, rot_y_deg=30.0)
    solids += parts.add("head", neck, head)
    down = math.radians(45.0)
    t0 = np.array([-0.8 * a, 0.0, zb + 0.3 * c])
    t1 = t0 + p["tail_length"] * np.array([-math.cos(down), 0.0, -math.sin(down)])
    solids += parts.add("tail", _rod(t0, t1, p["tail_radius"], 0.5 * p["tail_radius"], ctx,
                                     rounded=True))
    return _union(solids), parts


_HUMAN = dict(leg_length=0.085, leg_radius=0.008, hip_width=0.026, lower_body_width=0.044,
              lower_body_depth=0.028, lower_body_height=0.036, upper_body_width=0.052,
              upper_body_depth=0.032, upper_body_height=0.056, head_radius=0.013,
              neck_length=0.01, arm_length=0.07, arm_radius=0.0055, arm_angle=20.0)


def _build_human(p: dict, ctx: _Ctx) -> tuple:
    # Standing, facing +x, arms hanging in an A-pose (arm_angle degrees from
    # vertical) so they clear the hips: touching them would add a handle.
    parts = _Parts()
    lb = np.array([p["lower_body_depth"], p["lower_body_width"], p["lower_body_height"]]) / 2
    ub = np.array([p["upper_body_depth"], p["upper_body_width"], p["upper_body_height"]]) / 2
    zl = p["leg_length"] + 0.6 * lb[2]
    zu = zl + 0.4 * lb[2] + 0.8 * ub[2]
    solids = parts.add("upper_body", _ellipsoid((0, 0, zu), ub, ctx))
    solids += parts.add("lower_body", _ellipsoid((0, 0, zl), lb, ctx))
    n0, n1 = (0, 0, zu + 0.8 * ub[2]), (0, 0, zu + ub[2] + p["neck_length"])
    neck = _rod(n0, n1, 0.4 * p["head_radius"], 0.4 * p["head_radius"], ctx)
    head = _Manifold.sphere(p["head_radius"], ctx.n(p["head_radius"])).translate(
        (0.0, 0.0, n1[2] + 0.8 * p["head_radius"]))
    solids += parts.add("head", neck, head)
    # Shoulders sit inside the chest surface: 80% of its half-width at 60% of
    # its half-height, so the arm is anchored however the chest is jittered.
    zs = zu + 0.6 * ub[2]
    ys = 0.8 * ub[1] * math.sqrt(1.0 - 0.6 ** 2)
    # Raise the arm (1 degree at a time) until its axis keeps out of the
    # lower body inflated by twice the arm radius: proportions jittered
    # towards narrow shoulders and wide hips would otherwise close a loop.
    lb_fat = lb + 2.0 * p["arm_radius"]
    t = np.linspace(0.0, 1.0, 33)[:, None]
    while p["arm_angle"] < 80.0:
        ang = math.radians(p["arm_angle"])
        axis = np.array([0.0, ys, zs]) + t * p["arm_length"] * np.array(
            [0.0, math.sin(ang), -math.cos(ang)])
        if np.all(np.sum(((axis - (0.0, 0.0, zl)) / lb_fat) ** 2, axis=1) > 1.0):
            break
        p["arm_angle"] += 1.0  # recorded in params: the angle actually used
    ang = math.radians(p["arm_angle"])
    for s in (1, -1):  # left (+y), then right
        s0 = np.array([0.0, s * ys, zs])
        s1 = s0 + p["arm_length"] * np.array([0.0, s * math.sin(ang), -math.cos(ang)])
        solids += parts.add("arm", _rod(s0, s1, p["arm_radius"], 0.8 * p["arm_radius"], ctx,
                                        rounded=True))
    for s in (1, -1):
        y = s * p["hip_width"] / 2
        leg = _rod((0.0, y * 1.15, 0.0), (0.0, y, zl), 0.7 * p["leg_radius"], p["leg_radius"], ctx)
        solids += parts.add("leg", leg)
    return _union(solids), parts


_SPHERE = dict(radius=0.04)
_CYLINDER = dict(radius=0.03, height=0.08)
_TORUS = dict(major_radius=0.04, minor_radius=0.012)
_BOX = dict(length=0.08, width=0.06, height=0.04, edge_radius=0.004)


def _build_sphere(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    return parts.add("body", _Manifold.sphere(p["radius"], ctx.n(p["radius"])))[0], parts


def _build_cylinder(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    rod = _rod((0, 0, 0), (0, 0, p["height"]), p["radius"], p["radius"], ctx)
    return parts.add("body", rod)[0], parts


def _build_torus(p: dict, ctx: _Ctx) -> tuple:
    if p["minor_radius"] >= p["major_radius"]:
        raise ValueError("torus(): minor_radius must be smaller than major_radius")
    parts = _Parts()
    return parts.add("body", _torus(p["major_radius"], p["minor_radius"], ctx))[0], parts


def _build_box(p: dict, ctx: _Ctx) -> tuple:
    parts = _Parts()
    size = np.array([p["length"], p["width"], p["height"]])
    return parts.add("body", _rounded_box(-size / 2, size / 2, p["edge_radius"], ctx))[0], parts


# name -> (builder, SHREC'07 class, genus, canonical parameters in jitter order)
_REGISTRY: dict[str, tuple[_Builder, str, int, dict]] = {
    "cup": (_build_cup, "cup", 1, _CUP),
    "table": (_build_table, "table", 0, _TABLE),
    "chair": (_build_chair, "chair", 0, _CHAIR),
    "plier": (_build_plier, "plier", 0, _PLIER),
    "fourleg": (_build_fourleg, "fourleg", 0, _FOURLEG),
    "human": (_build_human, "human", 0, _HUMAN),
    "sphere": (_build_sphere, "primitive", 0, _SPHERE),
    "cylinder": (_build_cylinder, "primitive", 0, _CYLINDER),
    "torus": (_build_torus, "primitive", 1, _TORUS),
    "box": (_build_box, "primitive", 0, _BOX),
}


# ----------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------


def available_objects() -> tuple[str, ...]:
    """Names accepted by :func:`make_object`.

    Returns
    -------
    names : tuple of str
        In a fixed order: the six SHREC'07 classes, then the primitives.
    """
    return tuple(_REGISTRY)


def builtin_from_spec(spec: str) -> BuiltinObject:
    """The object a ``builtin:NAME[?seed=N&resolution=R]`` spec names (the CLI's mesh specs).

    Raises
    ------
    InvalidInputError
        Naming the spec, for an unknown option, a non-integer value or an unknown object.
    """
    from partgrasp.errors import InvalidInputError

    if not spec.startswith("builtin:"):
        raise InvalidInputError(f"{spec}: not a builtin:NAME spec")
    name, _, query = spec[len("builtin:"):].partition("?")
    kwargs: dict[str, int] = {}
    for item in filter(None, query.split("&")):
        key, _, value = item.partition("=")
        if key not in ("seed", "resolution"):
            raise InvalidInputError(f"{spec}: unknown option {key!r} (use seed or resolution)")
        try:
            kwargs[key] = int(value)
        except ValueError:
            raise InvalidInputError(f"{spec}: {key} must be an integer, got {value!r}") from None
    try:
        return make_object(name, **kwargs)
    except (ValueError, TypeError) as exc:
        raise InvalidInputError(f"{spec}: {exc}") from None


def make_object(name: str, *, seed: int = 0, resolution: int = 32,
                **params: float) -> BuiltinObject:
    """Build a named object.

    Parameters
    ----------
    name : str
        One of :func:`available_objects`.
    seed : int
        0 for canonical proportions, otherwise a seed for the jitter.
    resolution : int
        Minimum segments per full circle (>= 8).
    **params : float
        Size parameters of that object (see its builder, e.g. :func:`cup`)
        and optionally ``jitter``.

    Returns
    -------
    obj : BuiltinObject

    Raises
    ------
    ValueError
        If `name` is unknown (the message lists the valid names), a
        parameter value is invalid, or the proportions do not give one
        component of the object's genus (e.g. legs placed off the top).
    TypeError
        If a parameter name is unknown for that object.
    """
    if name not in _REGISTRY:
        raise ValueError(f"unknown object {name!r}; available: {', '.join(_REGISTRY)}")
    jitter = params.pop("jitter", DEFAULT_JITTER)
    try:
        key = (name, seed, resolution, jitter, tuple(sorted(params.items())))
        hash(key)
    except TypeError:
        key = None  # an unhashable parameter value: _build reports it
    hit = _BUILT.get(key) if key is not None else None
    if hit is None:
        hit = _build(name, seed, resolution, jitter, dict(params))
        if key is not None:
            _BUILT[key] = hit
            while len(_BUILT) > _BUILT_MAX:
                _BUILT.pop(next(iter(_BUILT)))
    # The arrays are read-only and shared; the params dict is the caller's own.
    return replace(hit, params=dict(hit.params))


# A run builds the same objects several times (perception, each demonstration's physics scene,
# the planner's scene): a build is 0.1-0.2 s of boolean operations, a lookup nothing. Objects are
# immutable (read-only arrays), so sharing them is safe.
_BUILT: dict = {}
_BUILT_MAX = 64


def cup(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
        **params: float) -> BuiltinObject:
    """Cup with a handle, opening towards +z, handle towards +x; genus 1.

    The body is a revolved profile (rounded bottom edge) minus a revolved
    cavity; the handle is a half torus in the xz plane, centred at 55% of
    the height, whose ends are sunk into the wall.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``height`` 0.08, ``radius`` 0.035 (outer),
        ``wall`` 0.004, ``bottom`` 0.006 (floor thickness), ``fillet``
        0.006 (outer bottom edge), ``handle_reach`` 0.02 (how far the
        handle's centreline stands out), ``handle_span`` 0.042 (vertical
        distance between its ends), ``handle_thickness`` 0.009.

    Returns
    -------
    obj : BuiltinObject
        Parts ``("body", "handle")``.
    """
    return _build("cup", seed, resolution, jitter, params)


def table(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
          **params: float) -> BuiltinObject:
    """Table: a slab top with rounded edges on four cylindrical legs.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``top_length`` 0.25 (x), ``top_width`` 0.18
        (y), ``top_thickness`` 0.014, ``height`` 0.16 (overall),
        ``leg_radius`` 0.009, ``leg_inset`` 0.022 (top edge to leg axis),
        ``edge_radius`` 0.004.

    Returns
    -------
    obj : BuiltinObject
        Parts ``("top", "leg", "leg", "leg", "leg")``; legs counter-clockwise
        from above, starting at the (+x, +y) corner.
    """
    return _build("table", seed, resolution, jitter, params)


def chair(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
          **params: float) -> BuiltinObject:
    """Chair facing +x: seat slab, solid back slab on the -x edge, four square legs.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``seat_length`` 0.13 (x), ``seat_width``
        0.13 (y), ``seat_thickness`` 0.012, ``seat_height`` 0.12 (top of
        the seat), ``back_height`` 0.13 (above the seat), ``back_thickness``
        0.01, ``leg_width`` 0.012, ``leg_inset`` 0.012 (seat edge to leg
        axis), ``edge_radius`` 0.003.

    Returns
    -------
    obj : BuiltinObject
        Parts ``("seat", "back", "leg", "leg", "leg", "leg")``; legs
        counter-clockwise from above, starting at the (+x, +y) corner.
    """
    return _build("chair", seed, resolution, jitter, params)


def plier(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
          **params: float) -> BuiltinObject:
    """Plier lying flat, jaws towards +x, slightly open.

    Four flat bars radiate from a pivot cylinder (axis z): two long handles
    bowed outwards with rounded ends, two short tapered jaws.  The pivot is
    a part of its own.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``handle_length`` 0.095, ``jaw_length``
        0.045, ``handle_spread`` 0.028 and ``jaw_spread`` 0.008 (|y| of the
        handle ends and jaw tips), ``handle_width`` 0.012, ``jaw_width``
        0.011 (at the pivot; 40% at the tip), ``bar_thickness`` 0.008,
        ``pivot_radius`` 0.009, ``pivot_thickness`` 0.011, ``handle_bow``
        0.005.

    Returns
    -------
    obj : BuiltinObject
        Parts ``("handle", "handle", "jaw", "jaw", "pivot")``, the +y
        member of each pair first.
    """
    return _build("plier", seed, resolution, jitter, params)


def fourleg(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
            **params: float) -> BuiltinObject:
    """Horse-like four-legged animal facing +x.

    Ellipsoid body, four tapered legs with flat hooves on the ground, a
    neck rising at 50 degrees carrying an ellipsoid head (neck and head form
    the "head" part), a tail hanging back at 45 degrees.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``body_length`` 0.12, ``body_width`` 0.05,
        ``body_height`` 0.055, ``leg_length`` 0.065 (ground to the body's
        underside), ``leg_radius`` 0.008 (at the top; 60% at the hoof),
        ``neck_length`` 0.05, ``neck_radius`` 0.01, ``head_length`` 0.045,
        ``head_radius`` 0.011, ``tail_length`` 0.045, ``tail_radius`` 0.005.

    Returns
    -------
    obj : BuiltinObject
        Parts ``("body", "leg", "leg", "leg", "leg", "head", "tail")``;
        legs front left, front right, hind left, hind right.
    """
    return _build("fourleg", seed, resolution, jitter, params)


def human(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
          **params: float) -> BuiltinObject:
    """Standing human figure facing +x, arms in an A-pose.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m unless noted): ``leg_length`` 0.085 (ground to
        the hips; the lower body's centre is 0.6 of its half-height higher),
        ``leg_radius`` 0.008 (70% at the foot), ``hip_width`` 0.026 (between
        leg axes at the top),
        ``lower_body_width`` 0.044, ``lower_body_depth`` 0.028,
        ``lower_body_height`` 0.036, ``upper_body_width`` 0.052,
        ``upper_body_depth`` 0.032, ``upper_body_height`` 0.056,
        ``head_radius`` 0.013, ``neck_length`` 0.01, ``arm_length`` 0.07,
        ``arm_radius`` 0.0055, ``arm_angle`` 20 (degrees from vertical; a
        minimum, raised by whole degrees if the arms would touch the hips,
        and ``params`` records the angle used).

    Returns
    -------
    obj : BuiltinObject
        Parts ``("upper_body", "lower_body", "head", "arm", "arm", "leg",
        "leg")``; left (+y) before right.  The neck belongs to the head.
    """
    return _build("human", seed, resolution, jitter, params)


def sphere(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
           **params: float) -> BuiltinObject:
    """Geodesic sphere.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``radius`` 0.04.

    Returns
    -------
    obj : BuiltinObject
        One part ``("body",)``.
    """
    return _build("sphere", seed, resolution, jitter, params)


def cylinder(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
             **params: float) -> BuiltinObject:
    """Capped cylinder standing on its base.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``radius`` 0.03, ``height`` 0.08.

    Returns
    -------
    obj : BuiltinObject
        One part ``("body",)``.
    """
    return _build("cylinder", seed, resolution, jitter, params)


def torus(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
          **params: float) -> BuiltinObject:
    """Torus lying flat (axis z); genus 1.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``major_radius`` 0.04, ``minor_radius`` 0.012.

    Returns
    -------
    obj : BuiltinObject
        One part ``("body",)``.
    """
    return _build("torus", seed, resolution, jitter, params)


def box(*, seed: int = 0, resolution: int = 32, jitter: float = DEFAULT_JITTER,
        **params: float) -> BuiltinObject:
    """Box with rounded edges and corners.

    Parameters
    ----------
    seed, resolution, jitter
        See :func:`make_object` and the module docstring.
    **params : float
        Canonical values (m): ``length`` 0.08 (x), ``width`` 0.06 (y),
        ``height`` 0.04, ``edge_radius`` 0.004.

    Returns
    -------
    obj : BuiltinObject
        One part ``("body",)``.
    """
    return _build("box", seed, resolution, jitter, params)
