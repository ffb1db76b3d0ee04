"""Geodesic solvers and the integral geodesic function: time and accuracy, as JSON on stdout.

For every method (heat on the intrinsic Delaunay triangulation, heat on the input triangulation,
plain Dijkstra, fast marching, fast marching on the intrinsic Delaunay triangulation) and every
mesh, the benchmark reports

* ``build_s``: solver construction (validation + matrix assembly + factorisation for heat),
* ``per_source_median_s`` / ``per_source_min_s`` over --sources single-source queries,
* ``mean_rel_error`` / ``max_rel_error`` of |d − d*| / d* over the vertices farther than 5% of
  the largest distance from the source. The reference d* is the exact polyhedral geodesic
  (MMP, from the optional ``pygeodesic`` package) when it is installed, and otherwise, on the
  spheres only, the great-circle distance,
* for methods in --mu-methods, ``integral_geodesic`` with 32, 64 and 128 bases: the core's own
  total / factorisation / distance times, each the median of --repeat runs.

Meshes: icosphere levels 3-5 (642 / 2,562 / 10,242 vertices), a level-6 icosphere decimated to
2,000, 10,000 and 20,000 vertices (irregular triangulations, as after the pipeline's decimation),
and SHREC'07 model 1 (4,706 vertices) when the data is found under --data.

    python benchmarks/bench_geodesic.py [--data DIR] [--sources 10] [--repeat 3] [--quick]

Timings on a shared machine are noisy: ``per_source_min_s`` is the most robust number, and the
output records the load average; pass --note to say what else was running.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from partgrasp import __version__
from partgrasp.geodesic import DijkstraGeodesicSolver, HeatGeodesicSolver, integral_geodesic
from partgrasp.mesh import Mesh, load_mesh

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shrec07-dev"

SOLVERS = {
    "heat": lambda m: HeatGeodesicSolver(m),
    "heat_direct": lambda m: HeatGeodesicSolver(m, intrinsic_delaunay=False),
    "dijkstra": lambda m: DijkstraGeodesicSolver(m),
    "fast_marching": lambda m: DijkstraGeodesicSolver(m, triangle_updates=True),
    "fast_marching_idt": lambda m: DijkstraGeodesicSolver(m, triangle_updates=True,
                                                          intrinsic_delaunay=True),
}


def _icosphere(level: int) -> Mesh:
    import trimesh

    tm = trimesh.creation.icosphere(subdivisions=level, radius=1.0)
    return Mesh(tm.vertices, tm.faces, source=f"icosphere({level})")


def _meshes(data: Path, quick: bool) -> list[tuple[str, Mesh, bool]]:
    """(name, mesh, is_unit_sphere)."""
    out = [(f"icosphere{lvl}", _icosphere(lvl), True) for lvl in ((3, 4) if quick else (3, 4, 5))]
    fine = _icosphere(6)
    for n in (2000,) if quick else (2000, 10000, 20000):
        out.append((f"sphere_decimated_{n}", fine.simplify(n), True))
    shrec = data / "off" / "1.off"
    if shrec.is_file():
        out.append(("shrec07_1", load_mesh(shrec), False))
    return out


def _exact_reference():
    try:
        import pygeodesic.geodesic as pg
    except ImportError:
        return None

    def exact(mesh: Mesh, source: int) -> np.ndarray:
        algo = pg.PyGeodesicAlgorithmExact(mesh.vertices, mesh.faces.astype(np.int32))
        d, _ = algo.geodesicDistances(np.array([source], dtype=np.int32), None)
        return np.asarray(d, dtype=np.float64)

    return exact


def _great_circle(mesh: Mesh, source: int) -> np.ndarray:
    v = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    return np.arccos(np.clip(v @ v[source], -1.0, 1.0))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA, help="SHREC'07 folder")
    ap.add_argument("--sources", type=int, default=10, help="timed queries per mesh and method")
    ap.add_argument("--error-sources", type=int, default=3, help="sources for the error check")
    ap.add_argument("--mu-methods", default="heat,dijkstra,fast_marching")
    ap.add_argument("--repeat", type=int, default=3, help="runs per integral_geodesic timing")
    ap.add_argument("--quick", action="store_true", help="small meshes only (a smoke run)")
    ap.add_argument("--note", default="", help="free text stored in the output")
    args = ap.parse_args(argv)

    exact = _exact_reference()
    mu_methods = [m for m in args.mu_methods.split(",") if m]
    rng = np.random.default_rng(0)
    results = []
    for name, mesh, is_sphere in _meshes(args.data, args.quick):
        n = mesh.n_vertices
        err_sources = [int(s) for s in rng.choice(n, size=args.error_sources, replace=False)]
        refs: list[np.ndarray] | None = None
        reference = None
        if exact is not None:
            refs, reference = [exact(mesh, s) for s in err_sources], "exact (pygeodesic MMP)"
        elif is_sphere:
            refs = [_great_circle(mesh, s) for s in err_sources]
            reference = "great circle"
        entry: dict = {
            "mesh": name,
            "n_vertices": n,
            "n_faces": mesh.n_faces,
            "reference": reference,
            "methods": {},
        }
        for method, make in SOLVERS.items():
            t = time.perf_counter()
            solver = make(mesh)
            build = time.perf_counter() - t
            times = []
            for s in np.linspace(0, n - 1, args.sources).astype(int):
                t = time.perf_counter()
                solver.distance(int(s))
                times.append(time.perf_counter() - t)
            row: dict = {
                "build_s": build,
                "per_source_median_s": statistics.median(times),
                "per_source_min_s": min(times),
            }
            if refs is not None:
                errs = []
                for s, ref in zip(err_sources, refs, strict=True):
                    d = solver.distance(s)
                    keep = ref > 0.05 * ref.max()
                    errs.append(np.abs(d[keep] - ref[keep]) / ref[keep])
                e = np.concatenate(errs)
                row["mean_rel_error"] = float(e.mean())
                row["max_rel_error"] = float(e.max())
            if method in mu_methods and n <= 25000:
                row["mu_s"] = {}
                for k in (32, 64, 128):
                    runs = [
                        integral_geodesic(mesh, n_bases=k, method=method)  # type: ignore[arg-type]
                        for _ in range(args.repeat)
                    ]
                    row["mu_s"][str(k)] = {
                        "total": statistics.median(r.seconds_total for r in runs),
                        "factorize": statistics.median(r.seconds_factorize for r in runs),
                        "distances": statistics.median(r.seconds_distances for r in runs),
                        "min_total": min(r.seconds_total for r in runs),
                    }
            entry["methods"][method] = row
            print(f"{name:22s} {method:14s} done", file=sys.stderr)
        results.append(entry)

    json.dump(
        {
            "benchmark": "geodesic",
            "partgrasp": __version__,
            "python": platform.python_version(),
            "machine": platform.machine(),
            "cpus": os.cpu_count(),
            "load_average": os.getloadavg(),
            "note": args.note,
            "results": results,
        },
        sys.stdout,
        indent=1,
    )
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
