"""Per-class part properties of ``segment`` on real meshes, checked against human segmentations.

Issue 3 asks, on the SHREC'07 development models: a human splits into torso (upper + lower body),
two arms and two legs (head may be its own part); a table into a top and four legs; a cup into a
body and a handle; a plier into its handles and jaws; a four-legged animal into body, four legs,
head/neck and tail. The human segmentations of the Princeton Segmentation Benchmark carry no part
names, so the check is defined from their geometry alone, fixed BEFORE it was first run:

For one human segmentation H of a model (a ``seg/<id>/<id>_<n>.seg`` file) and our face labels
P (``partgrasp.segment(partgrasp.load_mesh(off))`` with every default):

1. *Significant* human segments are those covering at least ``MIN_SHARE`` = 2 % of the surface
   area (smaller ones -- a finger, an eye, a hinge pin -- are not parts the issue names).
2. *Coverage*: every significant segment S must have more than half of its area in one of our
   parts, its *majority part* m(S). Otherwise S is reported as ``split`` (our boundary cuts
   across a part the person drew), with its best part and that part's share of S.
3. *Separation*: the significant segments must reach at least ``min(E, n_sig)`` distinct
   majority parts, where n_sig is their count and E the issue's minimum part count for the class
   (``EXPECTED``: human 5 = torso + 2 arms + 2 legs, the head may join the torso; table 5 = top +
   4 legs; cup 2 = body + handle; plier 4 = 2 handles + 2 jaws, the hinge may join either;
   fourleg 7 = body + 4 legs + head/neck + tail). This is how "no two segments share a part
   unless the issue allows it" reads when segments are unnamed: a person who splits an arm into
   upper arm, forearm and hand (most human .seg files do) may see all three in our one arm part,
   and a 6-segment human (head, torso, arms, legs) may see head and torso joined, but not more
   joins than that. When it fails, every group of significant segments sharing one of our parts
   is reported (``merged``: our part -> the human segments and their area shares).

H passes if both 2 and 3 hold; a model passes if MORE than half of its .seg files pass. Our part
count is reported beside the issue's expected range (``EXPECTED_RANGE``) but does not decide.
Known blind spot of 3: it counts parts, so a join the issue forbids (an arm into the torso) can
be offset by a split the issue allows (the head on its own) when the person drew few segments.

    python benchmarks/bench_seg_parts.py [--data DIR] [--classes human,table,cup,plier,fourleg]
        [--models 1,141] [--geodesic {default,heat,fast_marching,fast_marching_idt,dijkstra}]
        [--refine-boundaries {default,on,off}] [--band-width W]
        [--junction-test {default,isoline,cut}] [--merge-body {default,on,off}] [--json-only]

``--geodesic`` passes that method to ``segment``; ``default`` (the default) passes nothing, so
the check measures ``segment``'s own default. ``--refine-boundaries`` likewise turns the
minimum-cut boundary refinement on or off (``default``: segment's own default), and
``--band-width`` sets its ``refine_band_width``, ``--junction-test`` its ``junction_test``,
``--merge-body`` its ``merge_body``.

Prints one JSON document on stdout (per model: pass/fail, our part count, per .seg file the
offending segments) followed by a markdown table per class (unless --json-only); progress on
stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp.benchmarks.segmentation import class_of, find_models
from partgrasp.mesh import load_mesh
from partgrasp.metrics import read_seg
from partgrasp.segmentation import segment

__all__ = [
    "CLASSES",
    "EXPECTED",
    "EXPECTED_RANGE",
    "MIN_SHARE",
    "check_model",
    "check_one",
    "main",
    "to_markdown",
]

DEFAULT_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "shrec07-dev"

#: Human segments below this share of the surface area are not parts the issue names.
MIN_SHARE = 0.02
#: The classes the issue names, in its order.
CLASSES: tuple[str, ...] = ("human", "table", "cup", "plier", "fourleg")
#: The issue's minimum number of distinct parts per class (see the module docstring).
EXPECTED: dict[str, int] = {"human": 5, "table": 5, "cup": 2, "plier": 4, "fourleg": 7}
#: The issue's part count per class, as (fewest, most): the human's head may be its own part.
EXPECTED_RANGE: dict[str, tuple[int, int]] = {
    "human": (5, 6), "table": (5, 5), "cup": (2, 2), "plier": (4, 4), "fourleg": (7, 7)}


def check_one(ours: np.ndarray, human: np.ndarray, areas: np.ndarray, expected: int,
              *, min_share: float = MIN_SHARE) -> dict[str, Any]:
    """Check our face labels against one human segmentation (the module docstring's 1-3).

    Parameters
    ----------
    ours : (m,) int
        Our part label per face.
    human : (m,) int
        The human segment id per face.
    areas : (m,) float
        Face areas.
    expected : int
        The class's minimum number of distinct parts E.
    min_share : float
        Significance threshold as a share of the total area.

    Returns
    -------
    dict
        ``passed``, ``n_significant``, ``n_distinct`` (distinct majority parts), ``required``
        (min(E, n_significant)), ``split`` (segments without a majority part) and ``merged``
        (our parts holding several significant segments; filled only when separation fails).
    """
    ours = np.asarray(ours).reshape(-1)
    human = np.asarray(human).reshape(-1)
    areas = np.asarray(areas, dtype=np.float64).reshape(-1)
    if not (ours.shape == human.shape == areas.shape):
        raise ValueError(f"label/area shapes differ: ours {ours.shape}, human {human.shape}, "
                         f"areas {areas.shape}")
    total = float(areas.sum())
    _, o = np.unique(ours, return_inverse=True)
    h_ids, h = np.unique(human, return_inverse=True)
    overlap = np.zeros((len(h_ids), int(o.max()) + 1))
    np.add.at(overlap, (h, o), areas)
    seg_area = overlap.sum(axis=1)
    our_ids = np.unique(ours)
    split: list[dict[str, Any]] = []
    majority: dict[int, int] = {}
    significant = [i for i in range(len(h_ids)) if seg_area[i] >= min_share * total]
    for i in significant:
        best = int(np.argmax(overlap[i]))
        share = float(overlap[i, best] / seg_area[i])
        if share > 0.5:
            majority[i] = best
        else:
            split.append({"segment": int(h_ids[i]), "area_share": round(seg_area[i] / total, 4),
                          "best_part": int(our_ids[best]), "best_part_share": round(share, 3)})
    distinct = len(set(majority.values()))
    required = min(expected, len(significant))
    merged: dict[str, list[dict[str, Any]]] = {}
    if distinct < required:
        for i, part in majority.items():
            merged.setdefault(str(int(our_ids[part])), []).append(
                {"segment": int(h_ids[i]), "area_share": round(seg_area[i] / total, 4)})
        merged = {k: v for k, v in merged.items() if len(v) > 1}
    return {"passed": not split and distinct >= required, "n_significant": len(significant),
            "n_distinct": distinct, "required": required, "split": split, "merged": merged}


def check_model(off: Path, segs: Sequence[Path], cls: str,
                labels: np.ndarray | None = None, *,
                segment_options: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Segment one model (unless ``labels`` are given) and check it against all its .seg files.

    ``segment_options`` are keyword arguments of ``segment`` (default: none, its defaults).

    Returns
    -------
    dict
        ``passed`` (more than half of the .seg files pass), ``n_parts``, ``expected_parts``,
        ``n_passed`` / ``n_seg``, ``cpu_s`` (segmentation CPU seconds) and ``per_seg``.
    """
    mesh = load_mesh(off)
    cpu = None
    if labels is None:
        t0 = time.process_time()
        labels = np.asarray(segment(mesh, **dict(segment_options or {})).face_labels).reshape(-1)
        cpu = time.process_time() - t0
    areas = mesh.face_areas()
    per_seg = {}
    for p in segs:
        per_seg[p.stem] = check_one(labels, read_seg(p, n_faces=mesh.n_faces), areas,
                                    EXPECTED[cls])
    n_passed = sum(r["passed"] for r in per_seg.values())
    return {"class": cls, "passed": n_passed * 2 > len(per_seg), "n_passed": n_passed,
            "n_seg": len(per_seg), "n_parts": int(len(np.unique(labels))),
            "expected_parts": list(EXPECTED_RANGE[cls]), "cpu_s": cpu, "per_seg": per_seg}


def _why(result: Mapping[str, Any]) -> str:
    """A one-line reason for a model's result: the failure kinds over its .seg files."""
    failing = [r for r in result["per_seg"].values() if not r["passed"]]
    n_split = sum(1 for r in failing if r["split"])
    n_sep = sum(1 for r in failing if r["n_distinct"] < r["required"])
    short = [r["required"] - r["n_distinct"] for r in failing if r["n_distinct"] < r["required"]]
    parts = []
    if n_split:
        parts.append(f"{n_split} with a segment split")
    if n_sep:
        parts.append(f"{n_sep} with too few distinct parts (short by {min(short)}-{max(short)})")
    return "; ".join(parts) or "-"


def to_markdown(results: Mapping[str, Mapping[str, Any]]) -> str:
    """One markdown table per class: per model pass/fail, .seg files passing, part counts."""
    out = []
    for cls in CLASSES:
        rows = [(k, r) for k, r in results.items() if r["class"] == cls]
        if not rows:
            continue
        lo, hi = EXPECTED_RANGE[cls]
        n_ok = sum(r["passed"] for _, r in rows)
        out.append(f"### {cls}: {n_ok}/{len(rows)} models pass (expected parts "
                   f"{lo if lo == hi else f'{lo}-{hi}'})\n")
        out.append("| model | result | .seg passing | our parts | failing .seg files |")
        out.append("|---|---|---|---|---|")
        for k, r in rows:
            out.append(f"| {k} | {'pass' if r['passed'] else 'FAIL'} | {r['n_passed']}/"
                       f"{r['n_seg']} | {r['n_parts']} | {_why(r)} |")
        out.append("")
    return "\n".join(out)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the check over the chosen classes; JSON then markdown on stdout."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", type=Path, default=DEFAULT_DATA,
                   help="folder with off/<id>.off and seg/<id>/<id>_<n>.seg")
    p.add_argument("--classes", default=",".join(CLASSES),
                   help=f"comma-separated subset of {','.join(CLASSES)}")
    p.add_argument("--models", default=None, help="comma-separated model ids (within --classes)")
    p.add_argument("--geodesic", default="default",
                   choices=("default", "heat", "fast_marching", "fast_marching_idt", "dijkstra"),
                   help="geodesic method of segment (default: segment's own default)")
    p.add_argument("--refine-boundaries", default="default", choices=("default", "on", "off"),
                   help="minimum-cut boundary refinement of segment (default: its own default)")
    p.add_argument("--band-width", type=float, default=None,
                   help="refine_band_width of segment (default: its own default)")
    p.add_argument("--junction-test", default="default", choices=("default", "isoline", "cut"),
                   help="junction_test of segment (default: its own default)")
    p.add_argument("--merge-body", default="default", choices=("default", "on", "off"),
                   help="merge_body of segment (default: its own default)")
    p.add_argument("--json-only", action="store_true", help="omit the markdown tables")
    args = p.parse_args(argv)
    classes = [c.strip() for c in args.classes.split(",") if c.strip()]
    bad = [c for c in classes if c not in EXPECTED]
    if bad:
        p.error(f"--classes: unknown class {bad[0]!r} (choose from {', '.join(CLASSES)})")
    wanted = None if args.models is None else {s.strip() for s in args.models.split(",")}
    models = [(i, off, segs) for i, off, segs in find_models(args.data)
              if class_of(i) in classes and (wanted is None or i in wanted)]
    if not models:
        p.error(f"--data {args.data}: no model of classes {classes} with .seg files")
    options: dict[str, Any] = {} if args.geodesic == "default" else {"geodesic": args.geodesic}
    if args.refine_boundaries != "default":
        options["refine_boundaries"] = args.refine_boundaries == "on"
    if args.band_width is not None:
        options["refine_band_width"] = args.band_width
    if args.junction_test != "default":
        options["junction_test"] = args.junction_test
    if args.merge_body != "default":
        options["merge_body"] = args.merge_body == "on"
    results: dict[str, dict[str, Any]] = {}
    for k, (model_id, off, segs) in enumerate(models, 1):
        r = check_model(off, segs, class_of(model_id), segment_options=options)
        results[model_id] = r
        print(f"[{k}/{len(models)}] {model_id} ({r['class']}): "
              f"{'pass' if r['passed'] else 'FAIL'} {r['n_passed']}/{r['n_seg']}, "
              f"{r['n_parts']} parts, {r['cpu_s']:.2f} s CPU", file=sys.stderr)
    summary = {c: {"passed": sum(r["passed"] for r in results.values() if r["class"] == c),
                   "models": sum(1 for r in results.values() if r["class"] == c)}
               for c in classes if any(r["class"] == c for r in results.values())}
    print(json.dumps({"min_share": MIN_SHARE, "expected": EXPECTED, "geodesic": args.geodesic,
                      "segment_options": options,
                      "summary": summary,
                      "models": results}, indent=1))
    if not args.json_only:
        print()
        print(to_markdown(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
