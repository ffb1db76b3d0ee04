"""The min-cut boundary refinement, C++ against its Python reference, as JSON on stdout.

Two checks, each optional:

* ``--equivalence``: on every SHREC'07 development mesh under --data and the built-in objects
  (cup, table, chair, plier, fourleg, human; seeds 0-9), the labels of
  ``segment(mesh, refine_boundaries=False)`` (limbs extended, the default) are refined by both
  implementations; the face labels, moved-face counts and log lines must be identical. Also
  counted: dual arcs whose angular distance differs (the face order of an edge, which numpy's
  unstable argsort picks, decides the concavity test on faces coplanar to rounding) and arcs
  whose integer capacity differs.
* ``--timing``: segment's ``refine`` stage in CPU seconds, median of --repeat runs, with the
  Python and with the C++ refinement in the same process, on SHREC'07 --models resampled to
  --vertices (benchmarks/bench_segmentation_speed.py's ``_sized``).

    python benchmarks/bench_refine_boundaries.py --equivalence --timing
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import partgrasp.segmentation as segmentation
from partgrasp import boundaries
from partgrasp._core import reeb as core_reeb
from partgrasp.mesh import Mesh, load_mesh
from partgrasp.objects import make_object

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_segmentation_speed import DEFAULT_DATA, _sized  # noqa: E402

NAMES = ("cup", "table", "chair", "plier", "fourleg", "human")


def compare(mesh: Mesh) -> dict:
    """Both refinements on segment's unrefined labels of ``mesh``."""
    labels = segmentation.segment(mesh, refine_boundaries=False).face_labels
    py = boundaries._refine_boundaries_py(mesh.vertices, mesh.faces, labels)
    cpp = boundaries.refine_boundaries(mesh.vertices, mesh.faces, labels)
    g = boundaries.dual_graph(mesh.vertices, mesh.faces)
    gc = core_reeb.dual_graph(mesh.vertices, mesh.faces)
    cap = g.length / (1.0 + g.ang_dist / max(float(g.ang_dist.mean()), 1e-300))
    c = np.maximum(np.rint(cap * (boundaries._CAP_SCALE / max(float(cap.max()), 1e-300))), 1)
    return {
        "identical": bool(np.array_equal(py.face_labels, cpp.face_labels)
                          and py.moved_faces == cpp.moved_faces and py.log == cpp.log),
        "moved_faces": int(cpp.moved_faces),
        "pairs": len(cpp.log),
        "ang_dist_differs": int((g.ang_dist != gc.ang_dist).sum()),
        "ang_dist_max_abs_diff": float(np.abs(g.ang_dist - gc.ang_dist).max()),
        "face_order_swapped": int((g.face_a != gc.face_a).sum()),
        "edges": len(g.length),
        "capacity_differs": int((c.astype(np.int64) != core_reeb.cut_capacities(gc)).sum()),
    }


def equivalence(data: Path) -> dict:
    rows = {}
    for name in NAMES:
        for seed in range(10):
            rows[f"{name}/{seed}"] = compare(make_object(name, seed=seed).to_mesh())
    offs = sorted((data / "off").glob("*.off"), key=lambda p: int(p.stem)) if data else []
    for off in offs:
        try:
            rows[f"shrec/{off.stem}"] = compare(load_mesh(off))
        except Exception as exc:  # noqa: BLE001 - a mesh segment() refuses is reported, not fatal
            rows[f"shrec/{off.stem}"] = {"error": f"{type(exc).__name__}: {exc}"}
    ok = [k for k, r in rows.items() if r.get("identical")]
    return {
        "meshes": len(rows),
        "identical": len(ok),
        "not_identical": [k for k in rows if k not in ok],
        "capacity_differs_total": sum(r.get("capacity_differs", 0) for r in rows.values()),
        "ang_dist_differs_total": sum(r.get("ang_dist_differs", 0) for r in rows.values()),
        "ang_dist_max_abs_diff": max(r.get("ang_dist_max_abs_diff", 0.0) for r in rows.values()),
        "edges_total": sum(r.get("edges", 0) for r in rows.values()),
        "moved_faces_total": sum(r.get("moved_faces", 0) for r in rows.values()),
        "rows": rows,
    }


def timing(data: Path, models: list[int], vertices: int, repeat: int) -> dict:
    out = {}
    impls = {"python": boundaries._refine_boundaries_py, "cpp": boundaries.refine_boundaries}
    for model in models:
        mesh = _sized(load_mesh(data / "off" / f"{model}.off"), vertices)
        cpu: dict[str, list[float]] = {k: [] for k in impls}
        for _ in range(repeat):  # interleaved, so machine noise hits both alike
            for key, fn in impls.items():
                segmentation._refine = fn
                cpu[key].append(segmentation.segment(mesh).cpu_timings["refine"])
        segmentation._refine = boundaries.refine_boundaries
        out[str(model)] = {"vertices": mesh.n_vertices,
                           **{f"{k}_refine_cpu_s": statistics.median(v) for k, v in cpu.items()}}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--equivalence", action="store_true")
    ap.add_argument("--timing", action="store_true")
    ap.add_argument("--models", default="1,141")
    ap.add_argument("--vertices", type=int, default=10000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--rows", action="store_true", help="print every mesh's row")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    report: dict = {}
    if args.timing:
        report["timing"] = timing(args.data, [int(m) for m in args.models.split(",")],
                                  args.vertices, args.repeat)
    if args.equivalence:
        report["equivalence"] = equivalence(args.data if (args.data / "off").is_dir() else None)
        if not args.rows:
            report["equivalence"].pop("rows")
    report["wall_s"] = round(time.perf_counter() - t0, 1)
    json.dump(report, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
