"""Segmentation of the built-in objects with μ from each geodesic method and from exact geodesics.

Answers: does a method's segmentation differ from the one the exact μ gives, and where it does,
is the method's μ or the merge filter to blame? For each built-in object (name and seed) and
each of --methods, ``segment`` runs with every default but ``geodesic``; then once more per
method with μ replaced by its exact value for the same bases, μ*(v) = Σ_b g*(v, b)·A*(b) with
MMP distances g* (pygeodesic) and the bases' exact Voronoi-cell areas A* (the ``pipeline_bases``
reference of bench_mu_accuracy.py). Each segmentation is judged by the built-in test's property
(tests/python/test_segmentation.py::test_builtin_objects_keep_their_parts: every expected
ground-truth part has more than half of its area in one part, no two expected parts share one,
a table has 5 parts and a cup 2 with one loop), and compared with its exact-μ counterpart by
part count and by area agreement (the share of the area on which the two partitions match, each
part mapped to its majority part; the smaller of the two directions).

Measured (session 10, main e42853a, all 60 objects: six names, seeds 0-9): the exact μ keeps the
parts of 56 of 60, failing table 8, chair 4 and the two known failures (chair 8, fourleg 1);
``fast_marching_idt`` gives exactly that (the same 56, part count equal to exact on 58 of 60),
``fast_marching`` 58 of 60 (part count equal to exact on 54): it passes table 8 and chair 4
through its own error. Table 8: with exact and iDT μ a 0.2 % piece forms at level 6 where a leg
meets the top's corner, and the region it joins (that corner and the leg's upper end, 3.1 %) is
kept by a crease score of 0.41 against the 0.4 threshold (a sixth part); chair 4: the seat/back
junction scores 0.374 exact, 0.375 iDT and 0.437 with fast marching, so only fast marching keeps
the back.

    python benchmarks/bench_seg_exact_mu.py [--objects table:8,chair:4 | --objects all]
        [--methods fast_marching,fast_marching_idt] [--cache DIR] [--png DIR]

``--shrec IDS`` runs SHREC'07 models of --data instead, each μ source scored against the human
segmentations by the segmentation benchmark (1 − RI per model and overall). Measured on all 95
dev models with human segmentations (session 10): overall 1 − RI fast marching 0.1403, exact μ
at its bases 0.1431, fast marching on the iDT 0.1425, exact μ at its bases 0.1445; the
segmentation equals the exact one at the same bases (part count, 1 − RI within 0.002) on 74
(fast marching) and 76 (iDT) models, and the exact ones at the two base sets agree on 84. So
the filter, whose thresholds were chosen on the solvers' μ, scores better with their errors
than with exact μ: ant 82 0.025 (fast marching) against 0.117 (exact, either bases) and 0.104
(iDT), bearing 345 0.173 against 0.216 (exact and iDT); hand 183 (0.049 -> 0.114) and human 5
(0.196 -> 0.178) change with the bases the iDT picks, not with its distances.

``--cache DIR`` keeps the MMP distance fields (bench_mu_accuracy.py's cache, shared with it).
``--png DIR`` writes one picture per object: a row per μ (each method, then exact μ from the
first method's bases) with μ's level bands, the parts from two views and μ − μ_exact (each
method's against the exact μ at its own bases).
JSON on stdout, progress on stderr. One MMP solve costs about 0.15 s at 4,500 vertices, so
``--objects all`` takes minutes without a warm cache.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_mu_accuracy import _mmp, _MMPCache, _pipeline_reference  # noqa: E402

import partgrasp.segmentation as segmentation  # noqa: E402
from partgrasp import __version__  # noqa: E402
from partgrasp.geodesic import integral_geodesic, vertex_areas  # noqa: E402
from partgrasp.objects import make_object  # noqa: E402

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shrec07-dev"
#: The tags the built-in test expects as distinct parts (test_segmentation.py's _EXPECTED).
EXPECTED = {
    "table": ("top", "leg"), "cup": ("body", "handle"), "chair": ("seat", "back", "leg"),
    "plier": ("handle", "jaw"), "fourleg": ("body", "leg", "head", "tail"),
    "human": ("upper_body", "arm", "leg"),
}


def keeps_parts(obj: Any, seg: Any, area: np.ndarray) -> str:
    """"ok", or why the built-in test's property fails for this segmentation."""
    labels = []
    for gt, tag in enumerate(obj.part_tags):
        if tag not in EXPECTED[obj.name]:
            continue
        mask = obj.face_parts == gt
        counts = np.bincount(seg.face_labels[mask], weights=area[mask])
        share = counts.max() / area[mask].sum()
        if share <= 0.5:
            return f"{tag} (part {gt}): only {share:.0%} in one part"
        labels.append(int(counts.argmax()))
    if len(set(labels)) != len(labels):
        return f"expected parts share a label: {labels}"
    if obj.name == "table" and seg.n_parts != 5:
        return f"table with {seg.n_parts} parts"
    if obj.name == "cup" and not (seg.n_parts == 2 and seg.cycle_rank == 1):
        return f"cup with {seg.n_parts} parts, {seg.cycle_rank} loops"
    return "ok"


def agreement(a: np.ndarray, b: np.ndarray, area: np.ndarray) -> float:
    """Share of the area on which partitions a and b match (each part mapped to its majority
    part in the other), the smaller of the two directions."""
    def one(x: np.ndarray, y: np.ndarray) -> float:
        return sum(np.bincount(y[x == lab], weights=area[x == lab]).max()
                   for lab in np.unique(x)) / area.sum()
    return float(min(one(a, b), one(b, a)))


def _exact_integral_geodesic(method: str, pg, cache_root: Path | None):
    """integral_geodesic with the method's bases and its μ replaced by the exact one."""
    def exact(mesh, **kwargs):
        ig = integral_geodesic(mesh, **{**kwargs, "method": method})
        cache = _MMPCache(mesh, pg, cache_root)
        raw = _pipeline_reference(mesh, np.asarray(ig.bases), vertex_areas(mesh), pg, cache)
        mu = (raw - raw.min()) / (raw.max() - raw.min())
        return dataclasses.replace(ig, mu=mu, mu_raw=raw, method=f"exact ({method}'s bases)")
    return exact


def _segment_exact(mesh, method: str, pg, cache_root: Path | None):
    """``segment(mesh)`` with μ from MMP geodesics at `method`'s bases (every other default)."""
    original = segmentation.integral_geodesic
    segmentation.integral_geodesic = _exact_integral_geodesic(method, pg, cache_root)
    try:
        return segmentation.segment(mesh, geodesic=method)
    finally:
        segmentation.integral_geodesic = original


def _picture(path: Path, obj: Any, seed: int, mesh: Any, rows: list[tuple[str, Any, Any]],
             area: np.ndarray) -> None:
    """One row per (caption, segmentation, its exact-μ counterpart)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from partgrasp.viz import draw_mesh, part_colors

    views = ((20.0, -60.0), (20.0, 120.0))
    fig, axes = plt.subplots(len(rows), 4, figsize=(12.8, 3.4 * len(rows)), squeeze=False)
    cmap = plt.get_cmap("coolwarm")
    for i, (label, seg, exact) in enumerate(rows):
        band = np.floor(seg.mu[mesh.faces].mean(axis=1) * seg.reeb.levels).astype(int)
        shades = np.where((band % 2)[:, None] == 0, [[0.95, 0.8, 0.3]], [[0.35, 0.45, 0.85]])
        draw_mesh(axes[i][0], mesh, shades, elev=views[0][0], azim=views[0][1])
        axes[i][0].set_title(f"{label}: μ bands ({seg.reeb.levels})", fontsize=8)
        for j, (elev, azim) in enumerate(views):
            draw_mesh(axes[i][1 + j], mesh, part_colors(seg.face_labels), elev=elev, azim=azim)
            axes[i][1 + j].set_title(f"{seg.n_parts} parts: {keeps_parts(obj, seg, area)}",
                                     fontsize=7)
        delta = seg.mu - exact.mu
        lim = 0.01
        colors = cmap(np.clip(delta[mesh.faces].mean(axis=1) / lim * 0.5 + 0.5, 0, 1))[:, :3]
        draw_mesh(axes[i][3], mesh, colors, elev=views[0][0], azim=views[0][1])
        axes[i][3].set_title(f"μ − μ_exact (±{lim}), max |·| {np.abs(delta).max():.4f}",
                             fontsize=8)
    fig.suptitle(f"built-in {obj.name} seed {seed}: μ per method and exact (MMP)", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _shrec(args: argparse.Namespace, methods: list[str], pg) -> int:
    """--shrec: 1 − RI (and the other metrics) of each μ source against the human segmentations,
    through the segmentation benchmark's own scoring (partgrasp bench segmentation)."""
    from partgrasp.benchmarks.segmentation import run_segmentation_benchmark

    def own(method: str):
        return lambda mesh: segmentation.segment(mesh, geodesic=method).face_labels

    def exact(method: str):
        return lambda mesh: _segment_exact(mesh, method, pg, args.cache).face_labels

    sources: dict[str, Any] = {}
    for method in methods:
        sources[method] = own(method)
        sources[f"exact ({method}'s bases)"] = exact(method)
    ids = [int(i) for i in args.shrec.split(",")]
    result = run_segmentation_benchmark(args.data, sources, ids=ids, progress=True)
    per_model = {k: {"class": v["class"],
                     **{n: {"n_segments": e["n_segments"],
                            "rand_index_error": round(e["rand_index_error"], 4)}
                        for n, e in v["methods"].items()}}
                 for k, v in result["models"].items()}
    json.dump({"benchmark": "seg_exact_mu", "partgrasp": __version__,
               "exact_geodesics": "pygeodesic (MMP)",
               "overall_rand_index_error": {n: round(e["rand_index_error"], 4)
                                            for n, e in result["overall"].items()},
               "models": per_model}, sys.stdout, indent=2)
    print()
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", default="table:8,chair:4",
                    help="comma-separated name:seed, or 'all' (six objects, seeds 0-9)")
    ap.add_argument("--methods", default="fast_marching,fast_marching_idt")
    ap.add_argument("--cache", type=Path, default=None, help="keep MMP fields in this directory")
    ap.add_argument("--png", type=Path, default=None, help="write one picture per object here")
    ap.add_argument("--shrec", help="instead of built-ins: these SHREC'07 ids of --data, scored "
                    "against their human segmentations (e.g. 82,183,345)")
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    args = ap.parse_args(argv)
    pg = _mmp()
    if pg is None:
        ap.error("needs the optional pygeodesic package (pip install pygeodesic)")
    methods = [m.strip() for m in args.methods.split(",")]
    if args.shrec:
        return _shrec(args, methods, pg)
    if args.objects.strip() == "all":
        objects = [(n, s) for n in EXPECTED for s in range(10)]
    else:
        objects = [(o.split(":")[0], int(o.split(":")[1])) for o in args.objects.split(",")]
    rows = []
    for name, seed in objects:
        obj = make_object(name, seed=seed)
        mesh = obj.to_mesh()
        area = mesh.face_areas()
        row: dict[str, Any] = {"object": name, "seed": seed, "vertices": mesh.n_vertices}
        pictured: list[tuple[str, Any, Any]] = []
        for method in methods:
            seg = segmentation.segment(mesh, geodesic=method)
            exact = _segment_exact(mesh, method, pg, args.cache)
            row[method] = {
                "n_parts": seg.n_parts, "keeps_parts": keeps_parts(obj, seg, area),
                "exact_n_parts": exact.n_parts, "exact_keeps_parts": keeps_parts(obj, exact, area),
                "agreement_with_exact": round(agreement(seg.face_labels, exact.face_labels,
                                                        area), 4),
                "mu_norm_max_vs_exact": round(float(np.abs(seg.mu - exact.mu).max()), 5),
            }
            pictured.append((method, seg, exact))
        if args.png is not None:
            _picture(args.png / f"{name}_{seed}.png", obj, seed, mesh,
                     pictured + [(f"exact ({methods[0]}'s bases)", pictured[0][2],
                                  pictured[0][2])], area)
        rows.append(row)
        brief = {m: f"{row[m]['n_parts']}:{row[m]['keeps_parts']} | exact "
                 f"{row[m]['exact_n_parts']}:{row[m]['exact_keeps_parts']}" for m in methods}
        print(f"{name} {seed}: {json.dumps(brief)}", file=sys.stderr, flush=True)
    summary = {m: {"keeps_parts": sum(r[m]["keeps_parts"] == "ok" for r in rows),
                   "exact_keeps_parts": sum(r[m]["exact_keeps_parts"] == "ok" for r in rows),
                   "n_parts_as_exact": sum(r[m]["n_parts"] == r[m]["exact_n_parts"] for r in rows),
                   "objects": len(rows)} for m in methods}
    json.dump({"benchmark": "seg_exact_mu", "partgrasp": __version__,
               "exact_geodesics": "pygeodesic (MMP)", "summary": summary, "objects": rows},
              sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
