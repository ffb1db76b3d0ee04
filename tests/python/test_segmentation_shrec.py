"""Issue 3's per-class part properties of ``segment`` on the SHREC'07 development models.

The check (defined in ``benchmarks/bench_seg_parts.py``'s docstring before it was first run):
per human segmentation, every segment of at least 2 % of the area has a majority (> 50 %) in one
of our parts, and those majority parts number at least min(E, segments), E = the issue's part
count for the class; a model passes when more than half of its .seg files pass. Models measured
to fail are strict xfails whose reason is what the benchmark reported.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from conftest import SHREC_DIR, shrec_path
from partgrasp.mesh import load_mesh
from partgrasp.metrics import read_seg
from partgrasp.segmentation import segment

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bench_seg_parts",
                                               ROOT / "benchmarks" / "bench_seg_parts.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)

CLASS_IDS = {"human": range(1, 6), "cup": range(21, 26), "table": range(141, 146),
             "plier": range(201, 206), "fourleg": range(381, 386)}

# Measured with `python benchmarks/bench_seg_parts.py` (session 12, segment's defaults: the body
# step, the limb step and its hold, the minimum-cut boundary refinement): the failing .seg files of
# each model, and why. "Split" = a human segment has under half of its area in any one of our parts.
FAILS = {
    25: "11/12 fail: a tumbler without a handle (genus 0); the humans cut off its base band "
        "(5-30% of the area), which is one of our parts with the wall: μ has no critical point "
        "there and the base edge is a convex rim, not a concave crease",
    381: "9/13 fail, all with too few distinct parts: the body is one part, but people's hind "
         "legs take in the thighs (7-8 % of the area each, most of it in our body), one person "
         "cut the cow into a front and a rear half, one into twelve pieces",
    382: "13/15 fail with too few distinct parts: 13 of the 15 people split the head from the "
         "neck (one part here, the issue's 'head/neck'), and with the horse's tail under 2 % of "
         "the area the check then asks for both",
    383: "11/12 fail with too few distinct parts: people's leg segments take in the hams and "
         "shoulders (10-12 % of the area each, whose majority lies in our body), and the ears "
         "are segments of their own",
}

#: One segmentation per model per session (each model is checked once, but keep it cheap if a
#: second test ever asks).
_LABELS: dict[int, np.ndarray] = {}


def _labels(model_id: int, path: Path) -> np.ndarray:
    if model_id not in _LABELS:
        _LABELS[model_id] = np.asarray(segment(load_mesh(path)).face_labels).reshape(-1)
    return _LABELS[model_id]


def _cases():
    for cls, ids in CLASS_IDS.items():
        for model_id in ids:
            marks = [pytest.mark.shrec, pytest.mark.slow]
            if model_id in FAILS:
                marks.append(pytest.mark.xfail(strict=True, reason=FAILS[model_id]))
            yield pytest.param(cls, model_id, marks=marks, id=f"{cls}-{model_id}")


@pytest.mark.parametrize("cls, model_id", list(_cases()))
def test_model_has_the_issue_parts(cls, model_id):
    off = shrec_path(model_id)
    segs = sorted((SHREC_DIR / "seg" / str(model_id)).glob("*.seg"))
    assert segs, f"no human segmentations for model {model_id}"
    result = bench.check_model(off, segs, cls, labels=_labels(model_id, off))
    failing = {k: r for k, r in result["per_seg"].items() if not r["passed"]}
    assert result["passed"], (f"{model_id} ({cls}): {result['n_passed']}/{result['n_seg']} .seg "
                              f"files pass, {result['n_parts']} parts; failing: {failing}")


@pytest.mark.shrec
@pytest.mark.slow
@pytest.mark.parametrize("model_id", [381, 382, 383, 384])
def test_a_fourlegs_trunk_is_one_part(model_id):
    # The body people draw (each .seg file's largest segment) lies in one of our parts: μ's
    # minimum is a belt round the trunk, and segment's body step joins the belt's two chains
    # (merge_body, partgrasp.body). Without it the body's best part holds a median 0.42-0.49 of
    # it and at most 2 of a model's .seg files reach 0.8; with it 10-14 of 12-15 do (session 12).
    off = shrec_path(model_id)
    mesh = load_mesh(off)
    area = mesh.face_areas()
    labels = np.asarray(segment(mesh, merge_body=True).face_labels).reshape(-1)
    segs = sorted((SHREC_DIR / "seg" / str(model_id)).glob("*.seg"))
    shares = []
    for path in segs:
        ids, human = np.unique(read_seg(path, n_faces=mesh.n_faces), return_inverse=True)
        body = human == np.argmax(np.bincount(human, weights=area))
        ours = np.bincount(labels[body], weights=area[body])
        shares.append(ours.max() / ours.sum())
    held = sum(s >= 0.8 for s in shares)
    assert held * 4 >= len(segs) * 3, (
        f"{model_id}: the body people draw is 80 % in one part in {held}/{len(segs)} .seg files "
        f"(shares {np.round(shares, 2).tolist()})")


# -- the check itself, on labels built by hand (no data needed) --------------------------------
def test_check_passes_refinement_and_allowed_join():
    areas = np.ones(10)
    human = np.array([0, 0, 0, 0, 1, 1, 2, 2, 3, 3])   # torso, head, arm, arm
    ours = np.array([5, 5, 5, 5, 5, 5, 7, 7, 8, 8])    # head joined to the torso
    r = bench.check_one(ours, human, areas, expected=3)
    assert r["passed"] and r["n_distinct"] == 3 and r["required"] == 3
    # One more join than E allows fails and names the part and its segments.
    r = bench.check_one(np.array([5, 5, 5, 5, 5, 5, 5, 5, 8, 8]), human, areas, expected=3)
    assert not r["passed"] and r["n_distinct"] == 2
    assert sorted(s["segment"] for s in r["merged"]["5"]) == [0, 1, 2]


def test_check_reports_a_split_segment_and_ignores_small_ones():
    areas = np.array([1.0, 1.0, 1.0, 1.0, 0.01])
    human = np.array([0, 0, 1, 1, 2])   # segment 2 is 0.25 % of the area
    ours = np.array([0, 1, 2, 2, 3])    # segment 0 half in part 0, half in part 1
    r = bench.check_one(ours, human, areas, expected=2)
    assert not r["passed"] and r["n_significant"] == 2
    assert [s["segment"] for s in r["split"]] == [0]
    assert r["split"][0]["best_part_share"] == pytest.approx(0.5)
    r = bench.check_one(np.array([0, 0, 2, 2, 3]), human, areas, expected=2)
    assert r["passed"] and not r["split"]
    with pytest.raises(ValueError, match="shapes differ"):
        bench.check_one(ours[:-1], human, areas, expected=2)
