"""Grasp maps: part-based (Algorithm 1, 20 per part) against the OpenRAVE-style baseline (90 and
270 grasps per object) on the same simulator, in one run. Prints JSON.

Objects and parts of interest are the paper's (§V): a table's legs, a cup's handle, a chair's
back, a plier's handles, a horse's (fourleg's) legs, as the project's procedural objects with
ground-truth part tags. Per object: time to 20 force-closure grasps per part, force-closure
grasps per second, share of trials ending in force closure, share of kept grasps on each part,
and for the baseline the time to its cap and whether any grasp lands on the part of interest
(the paper's finding: at 90 grasps the baseline puts none on thin legs).

    python benchmarks/bench_graspmap.py [--objects cup:handle,table:leg] [--per-part 20]
    python benchmarks/bench_graspmap.py --experiments experiment1,experiment2   # with supports

With ``--experiments`` the objects are the robot objects of the built-in experiment configs
(their kinds, seeds and parameters, ground-truth parts), each standing on the floor: both
generators get the floor as a support (the hand, open at the pregrasp and the grasp pose and
closed, and the WAM wrist keep 1 mm above it) and, for the parts an action turns the object
over by, also the floor where it rests upside down (closed hand). ``--floor`` puts the
``--objects`` on the floor the same way.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence

import numpy as np

from partgrasp.graspmap import (
    BaselineOptions,
    PartBasedOptions,
    Support,
    compute_baseline_grasp_map,
    compute_grasp_map,
)
from partgrasp.mesh import Mesh
from partgrasp.objects import make_object

DEFAULT = "table:leg,cup:handle,chair:back,plier:handle,fourleg:leg"


def _shares(gmap, tags) -> dict:
    total = max(1, len(gmap))
    out: dict[str, float] = {}
    for pid, b in gmap.blocks.items():
        key = f"{pid}:{tags[pid]}"
        out[key] = round(len(b) / total, 4)
    return out


def _turned(vertices: np.ndarray) -> np.ndarray:
    """The pose upside down (180 degrees about x) resting on the floor, as the planner turns."""
    X = np.eye(4)
    X[:3, :3] = np.diag([1.0, -1.0, -1.0])
    X[2, 3] = -float((vertices @ X[:3, :3].T)[:, 2].min())
    return X


def _experiment_objects(names: Sequence[str]) -> list[tuple[str, object, str, bool, float]]:
    """(label, built-in object, part tag, turned, scale) per step of the configs' robot scenes.

    The scale is the config's (the runner makes the robot's mesh as the object's vertices times
    it: experiment 2's cup, plier and horse are 1.4, 1.8 and 2 times the built-in size)."""
    from partgrasp.experiments import builtin_config

    out = []
    for exp in names:
        cfg = builtin_config(exp)
        specs = {o.name: o for o in cfg.robot_objects}
        for st in cfg.steps:
            o = specs[st.object]
            obj = make_object(o.kind, seed=o.seed, **dict(o.params))
            out.append((f"{exp}:{st.label}:{st.object}:{st.part}", obj, st.part, bool(st.turned),
                        float(o.scale)))
    return out


def run(objects: Sequence[str], per_part: int, max_trials: int, caps: Sequence[int],
        seed: int, experiments: Sequence[str] = (), floor: bool = False) -> dict:
    report = {"per_part": per_part, "caps": list(caps), "objects": {},
              "supports": "floor" if floor or experiments else "none"}
    todo = []
    for spec in objects:
        name, _, part = spec.partition(":")
        todo.append((spec, make_object(name), part, False, 1.0))
    todo += _experiment_objects(experiments)
    for spec, obj, part, turned, scale in todo:
        mesh = obj.to_mesh()
        if scale != 1.0:
            mesh = Mesh(mesh.vertices * scale, mesh.faces, source=mesh.source)
        sup, extra = [], {}
        if floor or experiments:
            sup = [Support.floor(np.eye(4))]
            if turned:
                ids = [i for i, t in enumerate(obj.part_tags) if t == part]
                extra = {i: [Support.floor(_turned(mesh.vertices), approach=False)] for i in ids}
        pb = compute_grasp_map(mesh, obj.face_parts, [part], part_tags=obj.part_tags, seed=seed,
                               options=PartBasedOptions(per_part=per_part,
                                                        max_trials_per_part=max_trials),
                               supports=sup, part_supports=extra)
        s = pb.stats
        entry = {
            "part": part,
            "turned": turned,
            "part_based": {
                "seconds": round(s["seconds"], 3),
                # One core: the sampler is single-threaded; CPU seconds are what a loaded,
                # shared machine does not inflate.
                "cpu_seconds": round(s["cpu_seconds"], 3),
                "under_1s_cpu": s["cpu_seconds"] < 1.0,
                "kept": s["kept"],
                "parts": len(s["per_part"]),
                "target": per_part * len(s["per_part"]),
                "met_target": all(v["kept"] >= per_part for v in s["per_part"].values()),
                "trials": s["trials"],
                "draws": s["draws"],
                # Part-based trials are voted before they are evaluated: these count force
                # closure on the intended part only.
                "force_closure_on_part_share": round(s["force_closure_on_part"]
                                                     / max(1, s["trials"]), 4),
                "force_closure_on_part_per_second": round(s["force_closure_on_part"]
                                                          / max(1e-9, s["seconds"]), 2),
                "kept_per_second": round(s["kept"] / max(1e-9, s["seconds"]), 2),
                "force_closure_on_part_per_cpu_second": round(s["force_closure_on_part"]
                                                              / max(1e-9, s["cpu_seconds"]), 2),
                "trial_outcomes": {k: sum(v[k] for v in s["per_part"].values())
                                   for k in ("rejected_support_draw", "start_in_collision",
                                             "no_contact", "rejected_support", "closed_off_part", "rejected_rank",
                                             "rejected_projection", "rejected_hull",
                                             "force_closure")},
                "share_on_parts": _shares(pb, obj.part_tags),
                "kept_per_part": {k: v["kept"] for k, v in s["per_part"].items()},
            },
            "baseline": {},
        }
        ids = {int(k) for k in s["per_part"]}
        for cap in caps:
            c0 = time.process_time()
            bl = compute_baseline_grasp_map(mesh, obj.face_parts, part_tags=obj.part_tags,
                                            seed=seed, options=BaselineOptions(max_grasps=cap),
                                            supports=sup, part_supports=extra)
            cpu = time.process_time() - c0
            bs = bl.stats
            on_part = sum(len(b) for pid, b in bl.blocks.items() if pid in ids)
            entry["baseline"][str(cap)] = {
                "seconds": round(bs["seconds"], 3),
                "cpu_seconds": round(cpu, 3),
                "kept": bs["kept"],
                "reached_cap": bs["reached_cap"],
                "trials": bs["trials"],
                "rejected_support_draw": bs["rejected_support_draw"],
                "rejected_support": bs["rejected_support"],
                "rays": bs["rays"],
                "force_closure_share": round(bs["force_closure"] / max(1, bs["trials"]), 4),
                "force_closure_per_second": round(bs["force_closure"] / max(1e-9, bs["seconds"]),
                                                  2),
                "grasps_on_part_of_interest": on_part,
                "share_on_parts": _shares(bl, obj.part_tags),
            }
        for cap in caps:
            b = entry["baseline"][str(cap)]
            b["part_based_cpu_speedup"] = round(b["cpu_seconds"]
                                                / max(1e-9, entry["part_based"]["cpu_seconds"]), 2)
        report["objects"][spec] = entry
        print(f"{spec}: part-based {entry['part_based']['kept']}/{entry['part_based']['target']}"
              f" in {entry['part_based']['seconds']} s", file=sys.stderr)
    return report


def main(argv: Sequence[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--objects", default=None,
                   help=f"name:part list (default {DEFAULT} unless --experiments is given)")
    p.add_argument("--experiments", default="",
                   help="built-in configs whose robot objects to run, on the floor "
                        "(e.g. experiment1,experiment2)")
    p.add_argument("--floor", action="store_true", help="put --objects on the floor")
    p.add_argument("--per-part", type=int, default=20)
    p.add_argument("--max-trials", type=int, default=2000, help="trial budget per part")
    p.add_argument("--caps", default="90,270")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    exps = [e for e in args.experiments.split(",") if e]
    objects = args.objects if args.objects is not None else ("" if exps else DEFAULT)
    report = run([o for o in objects.split(",") if o], args.per_part, args.max_trials,
                 [int(c) for c in args.caps.split(",") if c], args.seed, exps, args.floor)
    # The paper's finding (Table I): at 90 grasps per object the baseline puts none on thin legs.
    legs = {k: v["baseline"].get("90", {}).get("grasps_on_part_of_interest")
            for k, v in report["objects"].items() if k.endswith(":leg")}
    report["paper_finding_baseline90_no_leg_grasps"] = {
        "grasps_on_legs_at_90": legs,
        "reproduces": bool(legs) and all(n == 0 for n in legs.values() if n is not None)}
    print(json.dumps(report, indent=2))
    return report


if __name__ == "__main__":
    main()
