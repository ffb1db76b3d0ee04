"""Segmentation time per stage against vertex count, as JSON on stdout (not a timed test).

Sizes: the paper's 2,011, 8,653 and ~20K vertices (one SHREC'07 model decimated or subdivided to
each; a built-in object when the data set is absent) and every development model under --data.
Each configuration runs --repeat times; medians are reported, per stage, in wall seconds and in
CPU seconds of the process (the one-core cost: the pipeline is single-threaded, and CPU time is
what a busy shared machine does not inflate), for the default (no decimation below 30,000
vertices) and for --analysis-vertices given on the command line. The 10K row says whether the
target (under 0.5 s of one core, decimation included) is met.

The paper (Intel 2.16 GHz): 11.8 s for 2,011 vertices, 243 s for 8,653, about 5 min for 20K.

    python benchmarks/bench_segmentation_speed.py [--data DIR] [--repeat 3] [--limit N]
    python benchmarks/bench_segmentation_speed.py --geodesic fast_marching --models 1,141 \
        --sizes 10000 --limit 0 --no-dev

``--geodesic`` passes segment's geodesic method (default: segment's own default); ``--models``
resamples each of these SHREC'07 models to every one of ``--sizes``; ``--no-dev`` skips the
per-model rows of the development set.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from partgrasp import __version__
from partgrasp.mesh import Mesh, load_mesh, simplify
from partgrasp.objects import make_object
from partgrasp.segmentation import segment

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shrec07-dev"
PAPER_SECONDS = {2011: 11.8, 8653: 243.0, 10000: None, 20000: 300.0}
#: The target: under 0.5 s of one core for a 10K-vertex mesh, decimation included.
TARGET = {"vertices": 10000, "cpu_s": 0.5}


def _sized(base: Mesh, n: int) -> Mesh:
    import trimesh

    m = base
    while m.n_vertices < n:  # loop subdivision roughly quadruples the count
        v, f = trimesh.remesh.subdivide_loop(m.vertices, m.faces, iterations=1)
        m = Mesh(v, f, source=base.source)
    if m.n_vertices > n:
        m = simplify(m, vertices=n).mesh
    return Mesh(m.vertices, m.faces, source=f"{base.source} @ {m.n_vertices}")


def _run(mesh: Mesh, repeat: int, **kw) -> dict:
    runs = [segment(mesh, **kw) for _ in range(repeat)]
    stages = runs[0].timings.keys()
    return {
        "vertices": mesh.n_vertices,
        "n_parts": runs[0].n_parts,
        "median_s": {k: statistics.median(r.timings[k] for r in runs) for k in stages},
        # CPU seconds of this process per stage: the one-core cost, robust on a busy machine.
        "median_cpu_s": {k: statistics.median(r.cpu_timings[k] for r in runs) for k in stages},
        "params": {k: runs[0].params[k] for k in ("analysis_vertices", "analysis_vertices_used",
                                                   "n_bases", "levels", "geodesic")},
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--limit", type=int, default=0, help="at most this many dev models (0: all)")
    ap.add_argument("--analysis-vertices", type=int, default=3000,
                    help="second configuration: decimate to this size for μ")
    ap.add_argument("--geodesic", default=None,
                    help="segment's geodesic method (default: segment's default)")
    ap.add_argument("--models", default="1", help="SHREC'07 ids to resample to --sizes (1)")
    ap.add_argument("--sizes", default=",".join(map(str, PAPER_SECONDS)),
                    help="comma-separated vertex counts")
    ap.add_argument("--no-dev", action="store_true", help="skip the development-set rows")
    args = ap.parse_args(argv)
    kw = {"geodesic": args.geodesic} if args.geodesic else {}

    off = args.data / "off"
    bases = []
    for mid in args.models.split(","):
        path = off / f"{mid.strip()}.off"
        bases.append(load_mesh(path) if path.is_file() else make_object("human").to_mesh())
    t0 = time.perf_counter()
    sized = []
    for base, n in [(b, int(n)) for b in bases for n in args.sizes.split(",")]:
        mesh = _sized(base, n)
        row = {"mesh": mesh.source, "target_vertices": n, "paper_s": PAPER_SECONDS.get(n),
               "default": _run(mesh, args.repeat, **kw),
               "decimated": _run(mesh, args.repeat, analysis_vertices=args.analysis_vertices,
                                 **kw)}
        if PAPER_SECONDS.get(n):
            row["speedup_vs_paper_default"] = (PAPER_SECONDS[n]
                                               / row["default"]["median_cpu_s"]["total"])
        if n == TARGET["vertices"]:
            row["target_cpu_s"] = TARGET["cpu_s"]
            row["target_met"] = row["default"]["median_cpu_s"]["total"] < TARGET["cpu_s"]
        sized.append(row)
        print(f"{mesh.n_vertices} vertices: {row['default']['median_cpu_s']['total']:.2f} s CPU, "
              f"{row['default']['median_s']['total']:.2f} s wall "
              f"(decimated {row['decimated']['median_cpu_s']['total']:.2f} s CPU)", file=sys.stderr)

    dev = []
    paths = sorted(off.glob("*.off"), key=lambda p: int(p.stem)) if off.is_dir() else []
    if args.no_dev:
        paths = []
    if args.limit:
        paths = paths[: args.limit]
    for i, p in enumerate(paths):
        mesh = load_mesh(p)
        dev.append({"model": p.stem, **_run(mesh, 1, **kw)})
        print(f"[{i + 1}/{len(paths)}] {p.stem}: {dev[-1]['median_s']['total']:.2f} s", file=sys.stderr)
    totals = np.array([d["median_cpu_s"]["total"] for d in dev]) if dev else np.array([])
    out = {
        "benchmark": "segmentation_speed",
        "partgrasp": __version__,
        "repeat": args.repeat,
        "sizes": sized,
        "dev_models": len(dev),
        "dev_median_total_cpu_s": float(np.median(totals)) if dev else None,
        "dev_max_total_cpu_s": float(totals.max()) if dev else None,
        "dev": dev,
        "wall_s": time.perf_counter() - t0,
    }
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
