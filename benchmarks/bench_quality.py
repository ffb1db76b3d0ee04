"""The 6-D wrench hull behind ε and the volume: partgrasp's beneath-beyond hull against qhull, side
by side in one run, as JSON on stdout.

For each group of wrench sets the benchmark times ``wrench_hull_quality`` with the default hull
(``qhull=False``: the verified beneath-beyond hull, qhull only where its check fails) and with
qhull alone (``qhull=True``), alternating the two on every set, and reports per group

* ``median_ms`` / ``mean_ms`` per call for each (the rank test, the 3-D projections and the
  exact rejection run in both and are the same; the difference is the hull),
* agreement: sets with a different force-closure decision, the largest relative difference of ε
  and of the volume over the sets both call closure,
* ``fallback``: the sets where the beneath-beyond hull's verification failed and qhull answered.

Groups: ``cones``, contact sets like ``primitive_wrenches`` makes (4-6 contacts on a cylinder or a
box, friction 0.4, 8 cone edges: 32-48 wrenches, force closure sets only); ``random``, Gaussian
point sets (40 points); and ``real``, the wrench sets of real kept grasps when ``--real FILE``
names a pickle of a list of dicts with key ``W`` ((n, 6) wrenches) (skipped when absent).

    python benchmarks/bench_quality.py [--sets 300] [--repeat 3] [--real /tmp/realsets.pkl]
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from partgrasp._core import grasp as _grasp


def _contact_set(rng: np.random.Generator, shape: str) -> tuple[np.ndarray, np.ndarray]:
    """4-6 contacts with inward normals on a unit cylinder (radius 0.5, height 2) or a box."""
    k = int(rng.integers(4, 7))
    if shape == "cylinder":
        a = rng.uniform(0.0, 2.0 * np.pi, k)
        z = rng.uniform(-1.0, 1.0, k)
        p = np.stack([0.5 * np.cos(a), 0.5 * np.sin(a), z], axis=1)
        n = -np.stack([np.cos(a), np.sin(a), np.zeros(k)], axis=1)
    else:
        half = np.array([0.5, 0.3, 0.8])
        face = rng.integers(0, 6, k)
        p = rng.uniform(-1.0, 1.0, (k, 3)) * half
        n = np.zeros((k, 3))
        for i, f in enumerate(face):
            ax, sgn = f // 2, 1.0 if f % 2 == 0 else -1.0
            p[i, ax] = sgn * half[ax]
            n[i, ax] = -sgn
    return p, n


def _cone_sets(rng: np.random.Generator, count: int) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    while len(out) < count:
        shape = "cylinder" if len(out) % 2 == 0 else "box"
        p, n = _contact_set(rng, shape)
        W = _grasp.primitive_wrenches(p, n, friction=0.4, cone_edges=8, torque_scale=1.0)
        if _grasp.wrench_hull_quality(W, qhull=True).force_closure:
            out.append(np.ascontiguousarray(W))
    return out


def _random_sets(rng: np.random.Generator, count: int) -> list[np.ndarray]:
    return [np.ascontiguousarray(rng.normal(size=(40, 6))) for _ in range(count)]


def _time(W: np.ndarray, qhull: bool, repeat: int) -> tuple[float, object]:
    best = float("inf")
    q = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        q = _grasp.wrench_hull_quality(W, qhull=qhull)
        best = min(best, time.perf_counter() - t0)
    return best, q


def _group(sets: list[np.ndarray], repeat: int, stored_fc: list[bool] | None = None) -> dict:
    ours, ref = [], []
    decision = 0
    eps_rel = vol_rel = eps_abs = 0.0
    fallback = closure = fast = 0
    stored = 0
    for i, W in enumerate(sets):
        t_ref, q_ref = _time(W, True, repeat)
        t_ours, q = _time(W, False, repeat)
        ref.append(t_ref * 1e3)
        ours.append(t_ours * 1e3)
        decision += q.force_closure != q_ref.force_closure
        if stored_fc is not None:
            stored += q.force_closure != stored_fc[i]
        fallback += q.hull == 2
        fast += q.hull == 1
        if q.force_closure and q_ref.force_closure:
            closure += 1
            eps_rel = max(eps_rel, abs(q.epsilon - q_ref.epsilon) / q_ref.epsilon)
            eps_abs = max(eps_abs, abs(q.epsilon - q_ref.epsilon) / max(1.0, np.abs(W).max()))
            vol_rel = max(vol_rel, abs(q.volume - q_ref.volume) / q_ref.volume)
    out = {
        "sets": len(sets),
        "wrenches_median": int(statistics.median(len(W) for W in sets)) if sets else 0,
        "closure_sets": closure,
        "ours_median_ms": round(statistics.median(ours), 4) if sets else None,
        "qhull_median_ms": round(statistics.median(ref), 4) if sets else None,
        "ours_mean_ms": round(statistics.fmean(ours), 4) if sets else None,
        "qhull_mean_ms": round(statistics.fmean(ref), 4) if sets else None,
        "speedup_median": (round(statistics.median(ref) / statistics.median(ours), 2)
                           if sets else None),
        "decision_differs": decision,
        "eps_max_rel_diff": eps_rel,
        "eps_max_abs_diff_over_scale": eps_abs,
        "volume_max_rel_diff": vol_rel,
        "answered_by_ours": fast,
        "fallback": fallback,
    }
    if stored_fc is not None:
        # The verdict stored with the sets (qhull's, when they were recorded).
        out["stored_decision_differs"] = stored
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", type=int, default=300, help="synthetic sets per group")
    ap.add_argument("--repeat", type=int, default=3,
                    help="calls per set and hull (the least counts)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--real", type=Path, default=Path("/tmp/realsets.pkl"),
                    help="pickle of a list of dicts with key 'W' (skipped when absent)")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    groups = {
        "cones": _cone_sets(rng, args.sets),
        "random": _random_sets(rng, args.sets),
    }
    stored: dict[str, list[bool]] = {}
    if args.real.is_file():
        with args.real.open("rb") as f:
            recs = pickle.load(f)
        groups["real"] = [np.ascontiguousarray(d["W"], dtype=np.float64) for d in recs]
        if all("fc" in d for d in recs):
            stored["real"] = [bool(d["fc"]) for d in recs]
    else:
        print(f"no real sets at {args.real}: skipped", file=sys.stderr)
    out = {
        "repeat": args.repeat,
        "loadavg": [round(x, 2) for x in os.getloadavg()],
        "groups": {name: _group(sets, args.repeat, stored.get(name))
                   for name, sets in groups.items()},
    }
    json.dump(out, sys.stdout, indent=2)
    print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
