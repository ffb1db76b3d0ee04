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

With ``--shrec DIR`` (the SHREC'07 watertight development split; skipped with a message when the
folder is absent) the objects are every dev model of the issue's classes, with the parts
``partgrasp run`` gives them: ``segment`` with its defaults, then ``recognize`` with the class
given (as a config's ``class`` override does). Each model is turned upright (``SHREC_MODELS``:
the mesh axis that points up, read off the models once), centred on its footprint, put on
z = 0 and scaled by a rule fixed per class before any grasp was computed (``SHREC_SIZES``: the
same extent as the experiments' procedural object of the class: a table's and a fourleg's
longest horizontal extent, not the height, a cup's longest horizontal extent with its handle,
a chair's height, a plier's longest extent). Every model is run in two settings side by side
(``--settings``): ``free``, the object alone, as the paper computes its maps (OpenRAVE disables
the other bodies while it generates), and ``floor``, standing on the floor (a support, as
above; a plier lies flat on it, while experiment 2 puts it on a stand with its handles
overhanging, which the floor does not model). Per model, setting and part: grasps kept, the
least and the mean share of a kept grasp's contacts on the intended part (every kept grasp's
vote went to it), CPU seconds, trials and where they ended; ``--seeds 0,1,2`` adds the kept
counts of more seeds (a short part's count varies a lot with the seed). For the models that
stand, ``headroom`` measures per part the room for the hand beside it on the floor
(:func:`partgrasp.graspmap.hand_headroom`). ``--cache DIR`` keeps each model's segmentation
labels and tags (keyed by the mesh's content hash) so reruns time the grasp maps only.

    python benchmarks/bench_graspmap.py --shrec ../shared/data/shrec07-dev [--classes cup,table]
        [--models 381,23] [--settings free,floor] [--seeds 0,1,2]
"""

from __future__ import annotations

import argparse
import dataclasses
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
    hand_headroom,
)
from partgrasp.mesh import Mesh, load_mesh
from partgrasp.objects import make_object

DEFAULT = "table:leg,cup:handle,chair:back,plier:handle,fourleg:leg"

#: class -> (part of interest, stands on the floor, {model id: mesh axis pointing up}).
#: The up axes were read off pictures of the models (the configs' ``up``).
SHREC_MODELS = {
    "table": ("leg", True, {141: "-z", 142: "+y", 143: "+y", 144: "+y", 145: "+y"}),
    "cup": ("handle", True, {21: "+y", 22: "+y", 23: "+y", 24: "+y", 25: "+y"}),
    "chair": ("back", True, {101: "+y", 102: "+y", 103: "+y", 104: "+z", 105: "+z"}),
    "plier": ("handle", False, {201: "+y", 202: "+y", 203: "+y", 204: "+y", 205: "+y"}),
    "fourleg": ("leg", True, {381: "+y", 382: "+z", 383: "+z", 384: "-z", 385: "+y"}),
}

#: class -> (extent, metres): the size rule, fixed per class before any grasp was computed. The
#: extent is the same as the experiments' procedural object of the class (experiment 1's table
#: 0.32 m long, cup 0.085 m across with its handle, chair 0.24 m tall; experiment 2's plier
#: 0.29 m long and horse 0.35 m long). "horizontal": the longest extent in x or y once upright;
#: "height": z; "longest": any axis. A table is sized by its length, not its height: SHREC's
#: coffee tables are 3-6 times longer than tall (0.30 m tall they would be 1-2 m long).
SHREC_SIZES = {"table": ("horizontal", 0.32), "cup": ("horizontal", 0.085),
               "chair": ("height", 0.24), "plier": ("longest", 0.29),
               "fourleg": ("horizontal", 0.35)}


def shrec_mesh(path: str, up: str, cls: str) -> Mesh:
    """The model upright (``up`` to +z), centred on its footprint, on z = 0, sized by
    ``SHREC_SIZES[cls]`` (the runner's ``build_mesh`` with this sizing rule)."""
    from partgrasp.experiments.runner import stand_upright

    m = load_mesh(path)
    V, ext = stand_upright(m.vertices, up)
    kind, size = SHREC_SIZES[cls]
    measure = {"horizontal": max(ext[0], ext[1]), "height": ext[2], "longest": ext.max()}[kind]
    return Mesh(V * (size / float(measure)), m.faces, source=str(path))


def shrec_parts(mesh: Mesh, cls: str, cache: str | None = None) -> tuple[np.ndarray, list[str]]:
    """Face labels and part tags from ``segment`` (defaults) and ``recognize`` with the class
    given, as ``partgrasp run`` perceives a config's object; cached by content hash."""
    from pathlib import Path

    from partgrasp.recognition import recognize
    from partgrasp.segmentation import segment

    file = None
    if cache:
        file = Path(cache) / f"shrec_parts_{cls}_{mesh.content_hash()[:16]}.npz"
        if file.is_file():
            with np.load(file) as z:
                return np.asarray(z["labels"]), [str(t) for t in z["tags"]]
    seg = segment(mesh)
    rec = recognize(seg, override={"class": cls})
    labels = np.asarray(seg.face_labels, dtype=np.int64)
    tags = [rec.tag(k) or "" for k in range(seg.n_parts)]
    if file is not None:
        from partgrasp._io import atomic_write_bytes
        import io

        buf = io.BytesIO()
        np.savez(buf, labels=labels, tags=np.array(tags))
        file.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(file, buf.getvalue())
    return labels, tags


_OUTCOMES = ("rejected_support_draw", "start_in_collision", "no_contact", "rejected_support",
             "closed_off_part", "rejected_rank", "rejected_projection", "rejected_hull",
             "force_closure")
#: Of the trials closed on another part, those whose closing ended once the vote was lost
#: (``PartBasedOptions.vote_stop``): a subset of ``closed_off_part``, reported beside it.
_SUBSETS = ("stopped_off_part",)


_OUTCOME_SECONDS = ("start_in_collision", "no_contact", "off_part", "rejected", "kept",
                    "kept_quality")


#: The two settings of ``--shrec``: the paper's (the object alone: OpenRAVE disables the other
#: bodies while it generates a grasp map) and ours (standing on the floor, a support).
SETTINGS = ("free", "floor")


def _shrec_map(mesh: Mesh, labels: np.ndarray, tags: list[str], tag: str, floor: bool,
               options: PartBasedOptions, seed: int, repeat: int = 1) -> dict:
    sup = [Support.floor(np.eye(4))] if floor else None
    gm = compute_grasp_map(mesh, labels, [tag], part_tags=tags, seed=seed, options=options,
                           supports=sup)
    s = gm.stats
    # CPU seconds on a shared machine vary by tens of percent from run to run (the other core's
    # load); the same map again (bitwise the same: seeded) gives a median, the figure the target
    # is judged by, and the least, the least disturbed run.
    runs = [round(s["cpu_seconds"], 3)]
    for _ in range(repeat - 1):
        again = compute_grasp_map(mesh, labels, [tag], part_tags=tags, seed=seed,
                                  options=options, supports=sup)
        runs.append(round(again.stats["cpu_seconds"], 3))
    parts = {}
    for pid, ps in s["per_part"].items():
        b = gm.blocks[int(pid)]
        parts[pid] = {
            "kept": ps["kept"], "trials": ps["trials"], "draws": ps["draws"],
            # Share of each kept grasp's contacts nearest the intended part (eq. 1-2;
            # the part won the vote of every kept grasp, a plurality).
            "min_contact_share": round(float(b.share.min()), 4) if len(b) else None,
            "mean_contact_share": round(float(b.share.mean()), 4) if len(b) else None,
            "cpu_seconds": round(ps["cpu_seconds"], 3),
            "outcomes": {k: ps[k] for k in _OUTCOMES + _SUBSETS},
            # Wall seconds of the sampler per outcome class (where the part's CPU goes).
            "outcome_seconds": {k: round(ps[f"seconds_{k}"], 4) for k in _OUTCOME_SECONDS},
        }
    return {
        "cpu_seconds": round(float(np.median(runs)), 3),
        "cpu_seconds_least": min(runs),
        "cpu_seconds_runs": runs,
        "under_1s_cpu": float(np.median(runs)) < 1.0,
        "met_target": all(v["kept"] >= options.per_part for v in parts.values()),
        "kept": s["kept"], "trials": s["trials"], "draws": s["draws"],
        "parts": parts,
        "outcomes": {k: sum(v["outcomes"][k] for v in parts.values())
                     for k in _OUTCOMES + _SUBSETS},
    }


def run_shrec(root: str, classes: Sequence[str], per_part: int, max_trials: int,
              seeds: int | Sequence[int], cache: str | None = None,
              settings: Sequence[str] = SETTINGS, options: PartBasedOptions | None = None,
              models: Sequence[int] = (), repeat: int = 1) -> dict:
    """Algorithm 1 on every dev model of ``classes`` in each of ``settings`` (see the module
    docstring), side by side per model; the full record for the first of ``seeds``, the kept
    counts for every seed."""
    seeds = [seeds] if isinstance(seeds, int) else list(seeds)
    from pathlib import Path

    for st in settings:
        if st not in SETTINGS:
            raise ValueError(f"unknown setting {st!r} (expected one of {SETTINGS})")
    base = options if options is not None else PartBasedOptions()
    opts = dataclasses.replace(base, per_part=per_part, max_trials_per_part=max_trials)
    report: dict = {"shrec": str(root), "per_part": per_part, "settings": list(settings),
                    "seeds": seeds,
                    "sizes": {c: {"extent": SHREC_SIZES[c][0], "metres": SHREC_SIZES[c][1]}
                              for c in classes},
                    "models": {}}
    for cls in classes:
        tag, stands, ups = SHREC_MODELS[cls]
        for mid, up in ups.items():
            if models and mid not in models:
                continue
            path = Path(root) / "off" / f"{mid}.off"
            mesh = shrec_mesh(str(path), up, cls)
            c0 = time.process_time()
            labels, tags = shrec_parts(mesh, cls, cache)
            perceive = time.process_time() - c0
            key = f"{cls}:{mid}"
            entry: dict = {"class": cls, "part": tag, "up": up,
                           # A plier on the floor lies flat; experiment 2 puts it on a stand
                           # with its handles overhanging, which the floor does not model.
                           "floor_pose": "standing" if stands else "lying",
                           "extent_m": np.round(mesh.vertices.max(0) - mesh.vertices.min(0),
                                                3).tolist(),
                           "tags": tags, "perception_cpu_seconds": round(perceive, 2)}
            if tag not in tags:
                entry["error"] = f"no part tagged {tag!r}"
                report["models"][key] = entry
                print(f"{key}: no part tagged {tag} ({tags})", file=sys.stderr)
                continue
            for st in settings:
                entry[st] = _shrec_map(mesh, labels, tags, tag, st == "floor", opts, seeds[0],
                                       repeat)
                # Other seeds (another eq. (1)-(2) sample and another trial stream): a part's
                # count short of 20 varies a lot from seed to seed on the floor.
                entry[st]["kept_by_seed"] = {str(seeds[0]): [
                    v["kept"] for v in entry[st]["parts"].values()]}
                for sd in seeds[1:]:
                    more = _shrec_map(mesh, labels, tags, tag, st == "floor", opts, sd)
                    entry[st]["kept_by_seed"][str(sd)] = [v["kept"]
                                                          for v in more["parts"].values()]
            if "floor" in settings and stands:
                # Is there room for the hand beside each part on the floor (a physical
                # measurement, independent of the sampler)?
                entry["headroom"] = {pid: hand_headroom(mesh, labels, int(pid), seed=seeds[0])
                                     for pid in entry["floor"]["parts"]}
            report["models"][key] = entry
            print(f"{key}: " + " | ".join(
                f"{st} {' '.join(str(k) for k in entry[st]['kept_by_seed'].values())} "
                f"{entry[st]['cpu_seconds']} s" for st in settings), file=sys.stderr)
    ms = list(report["models"].values())
    report["summary"] = {"models": len(ms)}
    for st in settings:
        report["summary"][st] = {
            "met_target": sum(1 for m in ms if m.get(st, {}).get("met_target")),
            "under_1s_cpu": sum(1 for m in ms if m.get(st, {}).get("under_1s_cpu")),
            "cpu_seconds": round(sum(m[st]["cpu_seconds"] for m in ms if st in m), 2),
            "short": sorted(k for k, m in report["models"].items()
                            if not m.get(st, {}).get("met_target")),
            "kept_per_part": {k: [v["kept"] for v in m[st]["parts"].values()]
                              for k, m in report["models"].items() if st in m},
        }
    return report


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
                                             "force_closure", "stopped_off_part")},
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
    p.add_argument("--max-trials", type=int, default=4000, help="trial budget per part")
    p.add_argument("--caps", default="90,270")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--shrec", default=None, metavar="DIR",
                   help="the SHREC'07 dev folder (off/<id>.off): run its models instead")
    p.add_argument("--classes", default=",".join(SHREC_MODELS),
                   help="with --shrec: the classes to run")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="with --shrec: keep segmentation and recognition results here")
    p.add_argument("--settings", default=",".join(SETTINGS),
                   help="with --shrec: free (the object alone, the paper's setting), floor "
                        "(standing on it, ours), or both side by side")
    p.add_argument("--seeds", default="",
                   help="with --shrec: several seeds (e.g. 0,1,2); the full record is the first's")
    p.add_argument("--models", default="", help="with --shrec: only these model ids (e.g. 381,23)")
    p.add_argument("--repeat", type=int, default=1,
                   help="with --shrec: compute each first-seed map this many times and report "
                        "the median CPU seconds (cpu_seconds; the least in cpu_seconds_least, "
                        "all runs in cpu_seconds_runs)")
    args = p.parse_args(argv)
    if args.shrec is not None:
        from pathlib import Path

        if not (Path(args.shrec) / "off").is_dir():
            print(f"SHREC'07 data not found at {args.shrec} (expected {args.shrec}/off): skipped",
                  file=sys.stderr)
            report = {"shrec": args.shrec, "skipped": "data not found"}
        else:
            seeds = [int(x) for x in args.seeds.split(",") if x] if args.seeds else [args.seed]
            report = run_shrec(args.shrec, [c for c in args.classes.split(",") if c],
                               args.per_part, args.max_trials, seeds, args.cache,
                               [t for t in args.settings.split(",") if t],
                               models=[int(m) for m in args.models.split(",") if m],
                               repeat=max(1, args.repeat))
        print(json.dumps(report, indent=2))
        return report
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
