"""The grasp-map benchmark's SHREC'07 record on a procedural cup (no data needed): repeated runs
report the median and the least CPU seconds, and each part's sampler time per outcome class."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from partgrasp.graspmap import PartBasedOptions
from partgrasp.objects import make_object

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_graspmap",
                                                  ROOT / "benchmarks" / "bench_graspmap.py")
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    return mod


def test_repeated_map_reports_median_and_least_cpu_and_outcome_seconds():
    bench = _bench()
    obj = make_object("cup", seed=0)
    rec = bench._shrec_map(obj.to_mesh(), obj.face_parts, list(obj.part_tags), "handle", False,
                           PartBasedOptions(per_part=5), 0, repeat=2)
    assert len(rec["cpu_seconds_runs"]) == 2
    runs = rec["cpu_seconds_runs"]
    assert rec["cpu_seconds"] == round(float(np.median(runs)), 3)
    assert rec["cpu_seconds_least"] == min(runs) <= rec["cpu_seconds"]
    assert rec["under_1s_cpu"] == (float(np.median(runs)) < 1.0)
    assert rec["met_target"]
    for part in rec["parts"].values():
        sec = part["outcome_seconds"]
        assert set(sec) == set(bench._OUTCOME_SECONDS)
        assert all(v >= 0.0 for v in sec.values())
        # Kept grasps were evaluated (their hulls are timed) and the hull is part of their trial.
        assert part["kept"] == 5 and sec["kept"] > 0.0
        assert sec["kept_quality"] <= sec["kept"]
        # A class with no trial costs nothing.
        for cls, count in (("start_in_collision", "start_in_collision"),
                           ("no_contact", "no_contact")):
            if part["outcomes"][count] == 0:
                assert sec[cls] == 0.0
