"""Accuracy of the integral geodesic function μ against exact geodesics, as JSON on stdout.

The segmentation target: μ within 2% of the value exact geodesics give, at 10K vertices. The error
measures, per mesh and per geodesic method (each with the pipeline's 32 farthest-point bases):

``rel_max`` / ``rel_mean``
    max and mean over vertices of |μ_raw(v) − μ*_raw(v)| / μ*_raw(v), μ_raw = Σ_b g(v, b)·area(b)
    the unnormalised function (pointwise relative error).
``norm_max`` / ``norm_mean``
    max and mean of |μ(v) − μ*(v)| for μ normalised to [0, 1] (what the Reeb graph quantises: one
    of the 24 default bands is 0.042 wide). Not defined on the sphere, whose μ* is constant.

References μ*:

``exact_same_definition``
    The same definition (32 geodesic farthest-point bases, Voronoi-cell areas) computed with exact
    polyhedral geodesics (MMP, Mitchell-Mount-Papadimitriou, from the optional ``pygeodesic``
    package): the error of the geodesic solver alone.
``exact_integral``
    The integral μ*(v) = ∫_S g(v, p) dS(p) itself: on the unit sphere exactly 2π² for every v
    (great circles); elsewhere MMP distances from --ref-bases farthest-point bases (the quadrature
    error of that reference is reported as ``reference_convergence``: its distance to the same
    reference with half as many bases).

``pipeline_bases``
    What the target is judged by: μ*(v) = Σ_b g*(v, b)·A*(b) with MMP distances g* from the
    method's OWN 32 bases (the ones the pipeline picked with that method) and A*(b) their exact
    Voronoi-cell areas, so only the geodesic error is measured. ``rel_max`` of this is "the max
    relative error" the README quotes.

    python benchmarks/bench_mu_accuracy.py [--data DIR] [--ref-bases 128] [--quick]
    python benchmarks/bench_mu_accuracy.py --models 1,21,101,141,201,381 [--size 10000]

    python benchmarks/bench_mu_accuracy.py --models all --methods fast_marching,fast_marching_fallback \
        --cache /tmp/mmp-cache --summary

``--models`` measures SHREC'07 models of --data (``all``: every one; as shipped, or resampled to
--size vertices with the speed benchmark's subdivision + quadric decimation) with the
``pipeline_bases`` reference only, for each of --methods: ``fast_marching``, ``heat``,
``dijkstra``, ``heat_split`` (the heat method with ``heat_max_edge_ratio=2``) and
``fast_marching_fallback`` (``unfold_obtuse=False``: the edge update at obtuse angles, as before
session 6) and ``fast_marching_idt`` (fast marching on the intrinsic Delaunay triangulation).
``--cache DIR`` keeps every MMP distance field on disk (keyed by a hash of the mesh
and the base vertex), so a rerun or another method with the same bases costs no MMP solve.
``--summary`` adds per-class and overall worst ``rel_max`` per method, the models over 2%, and,
when both fast-marching variants ran, the max |Δμ| of the normalised μ between them.

Runs for minutes (one MMP solve costs about 0.4 s of CPU at 10K vertices); CPU seconds are
reported beside the figures.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from partgrasp import __version__
from partgrasp.geodesic import integral_geodesic, vertex_areas
from partgrasp.mesh import Mesh, load_mesh, simplify

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shrec07-dev"
METHODS = ("fast_marching", "heat", "dijkstra")
MODEL_METHODS = METHODS + ("heat_split", "fast_marching_fallback", "fast_marching_idt")
#: The issue's accuracy target for μ (max pointwise relative error).
TARGET_REL_MAX = 0.02
#: SHREC'07 watertight classes, 20 consecutive ids each (the data set's README).
CLASSES = ("human", "cup", "glasses", "airplane", "ant", "chair", "octopus", "table", "teddy",
           "hand", "plier", "fish", "bird", "spring", "armadillo", "bust", "mech", "bearing",
           "vase", "fourleg")


def _mmp():
    try:
        import pygeodesic.geodesic as pg
    except ImportError:
        return None
    return pg


def _exact_fps(mesh: Mesh, k: int, first: int, pg) -> tuple[np.ndarray, np.ndarray]:
    """k geodesic farthest-point bases from `first` with exact (MMP) distances: (bases, (n, k) d)."""
    algo = pg.PyGeodesicAlgorithmExact(mesh.vertices, mesh.faces.astype(np.int32))
    n = mesh.n_vertices
    dist = np.empty((n, k))
    bases = np.empty(k, dtype=np.int64)
    nearest = np.full(n, np.inf)
    b = first
    for j in range(k):
        d, _ = algo.geodesicDistances(np.array([b], dtype=np.int32), None)
        dist[:, j] = d
        bases[j] = b
        nearest = np.minimum(nearest, d)
        masked = nearest.copy()
        masked[bases[: j + 1]] = -np.inf
        b = int(np.argmax(masked))
    return bases, dist


def _mu_from(dist: np.ndarray, area: np.ndarray) -> np.ndarray:
    """μ_raw from (n, k) distances to k bases, with each base's Voronoi-cell area as weight."""
    cell = np.argmin(dist, axis=1)
    weights = np.bincount(cell, weights=area, minlength=dist.shape[1])
    return dist @ weights


def _errors(mu_raw: np.ndarray, ref_raw: np.ndarray, normalised: bool) -> dict:
    rel = np.abs(mu_raw - ref_raw) / ref_raw
    out = {"rel_max": float(rel.max()), "rel_mean": float(rel.mean())}
    if normalised:
        a = (mu_raw - mu_raw.min()) / (mu_raw.max() - mu_raw.min())
        b = (ref_raw - ref_raw.min()) / (ref_raw.max() - ref_raw.min())
        out["norm_max"] = float(np.abs(a - b).max())
        out["norm_mean"] = float(np.abs(a - b).mean())
    return out


def _sized(base: Mesh, n: int) -> Mesh:
    import trimesh

    m = base
    while m.n_vertices < n:
        v, f = trimesh.remesh.subdivide_loop(m.vertices, m.faces, iterations=1)
        m = Mesh(v, f, source=base.source)
    if m.n_vertices > n:
        m = simplify(m, vertices=n).mesh
    return Mesh(m.vertices, m.faces, source=f"{base.source} @ {m.n_vertices}")


def _meshes(data: Path, quick: bool) -> list[tuple[Mesh, bool]]:
    import trimesh

    from partgrasp.objects import make_object

    level = 4 if quick else 5
    sphere = trimesh.creation.icosphere(subdivisions=level, radius=1.0)
    out = [(Mesh(sphere.vertices, sphere.faces, source=f"icosphere({level})"), True)]
    size = 2500 if quick else 10000
    off = data / "off" / "1.off"
    if off.is_file():
        out.append((_sized(load_mesh(off), size), False))
    out.append((_sized(make_object("table").to_mesh(), size), False))
    return out


class _MMPCache:
    """MMP distance fields from single base vertices, optionally kept on disk (one .npy each)."""

    def __init__(self, mesh: Mesh, pg, root: Path | None):
        self._mesh, self._pg, self._algo = mesh, pg, None
        self.dir = None
        if root is not None:
            h = hashlib.sha1(np.ascontiguousarray(mesh.vertices).tobytes())
            h.update(np.ascontiguousarray(mesh.faces).tobytes())
            self.dir = root / h.hexdigest()[:20]
            self.dir.mkdir(parents=True, exist_ok=True)
        self.solves = 0

    def distance(self, b: int) -> np.ndarray:
        path = self.dir / f"{int(b)}.npy" if self.dir is not None else None
        if path is not None and path.is_file():
            return np.load(path)
        if self._algo is None:
            self._algo = self._pg.PyGeodesicAlgorithmExact(self._mesh.vertices,
                                                           self._mesh.faces.astype(np.int32))
        d = np.asarray(self._algo.geodesicDistances(np.array([b], dtype=np.int32), None)[0])
        self.solves += 1
        if path is not None:
            tmp = path.with_suffix(".tmp.npy")
            np.save(tmp, d)
            tmp.replace(path)  # atomic: an interrupted run leaves no truncated field
        return d


def _pipeline_reference(mesh: Mesh, bases: np.ndarray, area: np.ndarray, pg,
                        cache: _MMPCache | None = None) -> np.ndarray:
    """μ*_raw from MMP distances to the given bases (their exact Voronoi cells as weights)."""
    cache = cache or _MMPCache(mesh, pg, None)
    dist = np.stack([cache.distance(int(b)) for b in bases], axis=1)
    return _mu_from(dist, area)


def _class_of(source: str) -> str:
    stem = Path(source.split(" @ ")[0]).stem
    i = int(stem) if stem.isdigit() else 0
    return CLASSES[(i - 1) // 20] if 1 <= i <= 20 * len(CLASSES) else "other"


def _mu(mesh: Mesh, method: str, bases: int):
    if method == "heat_split":
        return integral_geodesic(mesh, n_bases=bases, method="heat", heat_max_edge_ratio=2.0)
    if method == "fast_marching_fallback":
        return integral_geodesic(mesh, n_bases=bases, method="fast_marching", unfold_obtuse=False)
    return integral_geodesic(mesh, n_bases=bases, method=method)


def _summary(rows: list[dict], methods: list[str]) -> dict:
    """Per class and overall: worst and mean rel_max per method; the models over the target."""
    out: dict = {"target_rel_max": TARGET_REL_MAX, "per_method": {}}
    for method in methods:
        vals = [(r["mesh"], _class_of(r["mesh"]), r["methods"][method]["pipeline_bases"])
                for r in rows if method in r["methods"]]
        per_class: dict = {}
        for _, cls, e in vals:
            per_class.setdefault(cls, []).append(e["rel_max"])
        worst = max(vals, key=lambda t: t[2]["rel_max"])
        out["per_method"][method] = {
            "models": len(vals),
            "worst": {"mesh": worst[0], "rel_max": worst[2]["rel_max"]},
            "mean_rel_max": float(np.mean([e["rel_max"] for _, _, e in vals])),
            "over_target": sorted(((m, e["rel_max"]) for m, _, e in vals
                                   if e["rel_max"] >= TARGET_REL_MAX), key=lambda t: -t[1]),
            "per_class": {c: {"worst_rel_max": float(max(v)), "mean_rel_max": float(np.mean(v))}
                          for c, v in per_class.items()},
        }
    deltas = [(r["mesh"], r["fast_marching_vs_fallback"]["norm_max"]) for r in rows
              if "fast_marching_vs_fallback" in r]
    if deltas:
        worst = max(deltas, key=lambda t: t[1])
        out["fast_marching_vs_fallback"] = {
            "max_norm_delta": {"mesh": worst[0], "value": worst[1]},
            "mean_of_max_norm_delta": float(np.mean([d for _, d in deltas]))}
    return out


def _models(args: argparse.Namespace, pg) -> int:
    """--models: each SHREC'07 model, each method, against MMP from the method's own bases."""
    methods = [m.strip() for m in args.methods.split(",")]
    for m in methods:
        if m not in MODEL_METHODS:
            raise SystemExit(f"--methods: unknown method {m!r} (one of {', '.join(MODEL_METHODS)})")
    if args.models.strip() == "all":
        ids = sorted(int(p.stem) for p in (args.data / "off").glob("*.off"))
    else:
        ids = [int(m) for m in args.models.split(",")]
    rows = []
    for i, mid in enumerate(ids):
        mesh = load_mesh(args.data / "off" / f"{mid}.off")
        if args.size:
            mesh = _sized(mesh, args.size)
        area = vertex_areas(mesh)
        cache = _MMPCache(mesh, pg, args.cache)
        row: dict = {"mesh": mesh.source, "vertices": mesh.n_vertices, "methods": {}}
        mus = {}
        for method in methods:
            c = time.process_time()
            ig = _mu(mesh, method, args.bases)
            entry: dict = {"cpu_s": time.process_time() - c}
            ref = _pipeline_reference(mesh, np.asarray(ig.bases), area, pg, cache)
            entry["pipeline_bases"] = _errors(np.asarray(ig.mu_raw), ref, True)
            rel = np.abs(np.asarray(ig.mu_raw) - ref) / ref
            worst = int(np.argmax(rel))
            # Where the worst error sits: a base vertex, or how far (in the exact μ's normalised
            # range) from the extremes, to tell a degenerate base from a smooth-region error.
            entry["worst_vertex"] = {
                "vertex": worst, "is_base": bool(np.isin(worst, ig.bases)),
                "mu_exact_normalised": float((ref[worst] - ref.min()) / (ref.max() - ref.min()))}
            row["methods"][method] = entry
            mus[method] = np.asarray(ig.mu)
        if "fast_marching" in mus and "fast_marching_fallback" in mus:
            delta = np.abs(mus["fast_marching"] - mus["fast_marching_fallback"])
            row["fast_marching_vs_fallback"] = {"norm_max": float(delta.max()),
                                                "norm_mean": float(delta.mean())}
        row["mmp_solves"] = cache.solves
        rows.append(row)
        brief = {m: round(e["pipeline_bases"]["rel_max"], 5) for m, e in row["methods"].items()}
        print(f"[{i + 1}/{len(ids)}] {mesh.source} ({mesh.n_vertices}): {json.dumps(brief)}",
              file=sys.stderr, flush=True)
    out: dict = {"benchmark": "mu_accuracy", "partgrasp": __version__,
                 "exact_geodesics": "pygeodesic (MMP)", "bases": args.bases,
                 "size": args.size or None}
    if args.summary:
        out["summary"] = _summary(rows, methods)
    out["meshes"] = rows
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--bases", type=int, default=32, help="bases of the μ under test (32)")
    ap.add_argument("--ref-bases", type=int, default=128, help="bases of the integral reference")
    ap.add_argument("--quick", action="store_true", help="2.5K-vertex meshes, 64 reference bases")
    ap.add_argument("--models", help="comma-separated SHREC'07 ids of --data (e.g. 1,21,101)")
    ap.add_argument("--size", type=int, default=0,
                    help="with --models: resample each to this many vertices (0: as shipped)")
    ap.add_argument("--methods", default="fast_marching,heat,dijkstra,heat_split",
                    help=f"with --models: comma-separated, of {', '.join(MODEL_METHODS)}")
    ap.add_argument("--cache", type=Path, default=None,
                    help="with --models: keep MMP distance fields in this directory")
    ap.add_argument("--summary", action="store_true",
                    help="with --models: per-class and overall worst figures per method")
    args = ap.parse_args(argv)
    ref_bases = 64 if args.quick else args.ref_bases
    pg = _mmp()
    if args.models:
        if pg is None:
            ap.error("--models needs the optional pygeodesic package (pip install pygeodesic)")
        return _models(args, pg)
    rows = []
    t0 = time.perf_counter()
    for mesh, is_sphere in _meshes(args.data, args.quick):
        area = vertex_areas(mesh)
        row: dict = {"mesh": mesh.source, "vertices": mesh.n_vertices, "methods": {}}
        results = {}
        for method in METHODS:
            c = time.process_time()
            ig = integral_geodesic(mesh, n_bases=args.bases, method=method)
            results[method] = ig
            row["methods"][method] = {"cpu_s": time.process_time() - c}
        exact_same = exact_int = None
        if pg is not None:
            c = time.process_time()
            first = int(results["fast_marching"].bases[0])  # the pipeline's start vertex
            bases, dist = _exact_fps(mesh, max(ref_bases, args.bases), first, pg)
            row["mmp_cpu_s"] = time.process_time() - c
            exact_same = _mu_from(dist[:, : args.bases], area)
            if not is_sphere:
                exact_int = _mu_from(dist, area)
                half = _mu_from(dist[:, : max(1, dist.shape[1] // 2)], area)
                row["reference_convergence"] = _errors(half, exact_int, True)
                row["reference_bases"] = int(dist.shape[1])
        if is_sphere:
            # ∫ over the unit sphere of the great-circle distance from any point: 2π ∫ θ sin θ dθ.
            exact_int = np.full(mesh.n_vertices, 2 * math.pi ** 2)
            row["reference"] = "2π² (great circles on the unit sphere)"
        for method, ig in results.items():
            mu_raw = np.asarray(ig.mu_raw)
            entry = row["methods"][method]
            if exact_same is not None:
                entry["exact_same_definition"] = _errors(mu_raw, exact_same, not is_sphere)
            if exact_int is not None:
                entry["exact_integral"] = _errors(mu_raw, exact_int, not is_sphere)
        rows.append(row)
        fm = row["methods"]["fast_marching"]
        print(f"{mesh.source}: fast marching {json.dumps({k: v for k, v in fm.items()})}",
              file=sys.stderr)
    json.dump({"benchmark": "mu_accuracy", "partgrasp": __version__,
               "exact_geodesics": "pygeodesic (MMP)" if pg is not None else None,
               "bases": args.bases, "meshes": rows, "wall_s": time.perf_counter() - t0},
              sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
