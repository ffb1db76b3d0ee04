"""Planning speed and outcome on experiment 1 (paper §V, Table I row "Manipulation planning"),
as JSON on stdout.

Runs, each with its own seed (stand-in grasp maps and planner):

* ``experiment1``: cup, table, chair; TPG {(A1, B1)}; 20 grasps per part (the paper: 68 s);
* ``experiment1_obstacles``: the same with the static obstacles of the paper's Fig. 6;
* ``no_leg_grasps``: the table's leg blocks removed: the failure the paper reports for the
  bounding-box baseline at 90 grasps per object (no grasp on a leg) and how fast it is reported;
* micro: collision-free IK of one pregrasp, and RRTConnect around a wall;
* ``runner_experiment1`` / ``runner_experiment1_obstacles``: the planning stage of
  ``partgrasp run experiment1[_obstacles]`` exactly: the config's robot scene as perceived
  (segmentation and recognition, not ground truth), the TPG learned from its two synthetic
  demonstrations, part-based maps (cached in ``--cache``), the runner's PlanRequest; only the
  planner is timed, ``--runs`` times (the planner is deterministic: the runs differ only in time);
* ``table1``: the paper's Table I through the planner with REAL grasp maps
  (partgrasp.graspmap on the scene's objects, ground-truth parts): part-based (20 grasps per part)
  and the OpenRAVE-style baseline at 90 and 270 grasps per object, without and with the Fig. 6
  obstacles; per row the status, the failing action and why, seconds per phase (grasp maps,
  planning and its phases). Maps are cached in ``--cache`` (default ``.bench-cache/graspmaps``),
  so a second run times the planner alone.

Reported per scenario: status of every run, median / max total seconds (wall) and process CPU
seconds (the planner is single-threaded: its time on one core, whatever else the machine runs),
per-phase seconds of the median run, attempts per action. The target is under 2 s per plan on one
core.

    python benchmarks/bench_planning.py [--runs 5] [--seed 0] [--scenarios ...]
    python benchmarks/bench_planning.py --scenarios table1 --runs 3 --cache DIR

Stand-in grasp blocks (partgrasp.planner.stand_in_block) are used: the hand area's force-closure
grasp maps are not in this branch yet. Timings on a shared machine are noisy; the load average is
recorded.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pickle
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from partgrasp import _core
from partgrasp.planner import (
    GraspMapSource,
    PlanRequest,
    experiment1,
    plan_experiment,
    plan_task,
    stand_in_grasp_maps,
)


def _plan_runs(
    name: str, runs: int, seed: int, obstacles: bool = False, no_legs: bool = False
) -> dict:
    out = []
    for r in range(runs):
        scene, tpg = experiment1(obstacles=obstacles)
        maps = stand_in_grasp_maps(scene, per_part=20, seed=seed + r)
        if no_legs:
            table_maps = maps["table"]
            tags = scene.objects["table"].part_tags

            class NoLegs:
                def block(self, part, _m=table_maps, _t=tags):
                    if part == "leg" or (isinstance(part, int) and _t[part] == "leg"):
                        raise KeyError(part)
                    return _m.block(part)

            maps["table"] = NoLegs()
        cpu0 = time.process_time()
        res = plan_task(scene, tpg, maps, PlanRequest(time_limit=60.0, seed=seed + r))
        cpu = time.process_time() - cpu0
        out.append(
            {
                "seed": seed + r,
                "status": res.status,
                "message": res.message,
                "sequence": list(res.sequence),
                "sequences_tried": res.sequences_tried,
                "dense_check_ok": res.dense_check_ok,
                "cpu_s": cpu,
                "timings": res.timings,
                "steps": [
                    {
                        "label": s.label,
                        "part_tag": s.part_tag,
                        "grasp": s.grasp_index,
                        "attempts": s.attempts,
                        "seconds": s.seconds,
                    }
                    for s in res.steps
                ],
                "failed_attempts": len(res.failures),
            }
        )
    totals = [o["timings"]["total"] for o in out]
    cpus = [o["cpu_s"] for o in out]
    median_run = sorted(out, key=lambda o: o["timings"]["total"])[len(out) // 2]
    return {
        "scenario": name,
        "runs": runs,
        "statuses": [o["status"] for o in out],
        "success_rate": sum(o["status"] == "success" for o in out) / runs,
        "median_total_s": statistics.median(totals),
        "max_total_s": max(totals),
        # Process CPU time: the planner is single-threaded, so this is its time on one core
        # without the other processes of a shared machine.
        "median_cpu_s": statistics.median(cpus),
        "max_cpu_s": max(cpus),
        "median_run": median_run,
        "all_runs": out,
    }


def _table1(runs: int, seed: int, cache: str) -> list[dict]:
    """Part-based vs baseline 90 / 270 grasp maps through the planner (paper Table I)."""
    rows = []
    sources = [
        GraspMapSource("part_based", per_part=20, seed=seed),
        GraspMapSource("baseline", cap=90, seed=seed),
        GraspMapSource("baseline", cap=270, seed=seed),
    ]
    for obstacles in (False, True):
        for src in sources:
            scene, tpg = experiment1(obstacles=obstacles)
            out = []
            for r in range(runs):
                cpu0 = time.process_time()
                row = plan_experiment(
                    scene, tpg, src, PlanRequest(time_limit=60.0, seed=seed + r), cache_dir=cache
                )
                d = row.to_dict()
                # Process CPU seconds of grasp maps (unless cached) and planning.
                d["cpu_s"] = time.process_time() - cpu0
                d["seed"] = seed + r
                out.append(d)
            plan_s = [o["timings"]["planning"] for o in out]
            rows.append(
                {
                    "scenario": "table1",
                    "obstacles": obstacles,
                    "grasp_maps": src.describe(),
                    "statuses": [o["status"] for o in out],
                    "success_rate": sum(o["status"] == "success" for o in out) / runs,
                    "median_planning_s": statistics.median(plan_s),
                    "max_planning_s": max(plan_s),
                    "failed_action": out[-1]["failed_action"],
                    "reason": out[-1]["reason"],
                    "runs": out,
                }
            )
            print(
                f"table1 obstacles={obstacles} {src.describe()}: {rows[-1]['statuses']} "
                f"median {rows[-1]['median_planning_s']:.2f} s"
                + (f" failed {rows[-1]['failed_action']}: {rows[-1]['reason']}"
                   if rows[-1]["failed_action"] else ""),
                file=sys.stderr,
                flush=True,
            )
    return rows


def _runner_runs(config: str, runs: int, cache: str) -> dict:
    """The planning stage of ``partgrasp run CONFIG`` on its own (see the module docstring)."""
    from partgrasp.experiments import builtin_config
    from partgrasp.experiments import runner as R
    from partgrasp.planner import scene_grasp_maps

    cfg = builtin_config(config)
    # The perceived scene and learned TPG are cached too (a pickle beside the grasp maps, this
    # benchmark's own cache): perception and two demonstration replays cost more than planning.
    os.makedirs(cache, exist_ok=True)
    stash = os.path.join(cache, f"runner-{config}-scene.pickle")
    scene = None
    if os.path.exists(stash):
        with open(stash, "rb") as f:
            scene, tpg = pickle.load(f)
        # A stash pickled by an older Scene (a field added since: unpickling restores the old
        # attributes only) is rebuilt.
        if not all(hasattr(scene, fl.name) for fl in dataclasses.fields(scene)):
            scene = None
    if scene is None:
        with tempfile.TemporaryDirectory() as tmp:
            rep = R.ExperimentReport(cfg, Path(tmp))
            R._perceive(cfg, rep, lambda _m: None, False)
            R._demonstrate(cfg, rep, lambda _m: None, False)
        scene, tpg = R._robot_scene(cfg, rep), rep.tpg
        with open(stash + ".tmp", "wb") as f:
            pickle.dump((scene, tpg), f)
        os.replace(stash + ".tmp", stash)
    source = R._sources(cfg, False)["part_based"]
    maps, info = scene_grasp_maps(scene, tpg, source, cache_dir=cache)
    # The FCL models of the meshes are built once per process (the runner builds them in its
    # first plan too); a warm-up world keeps that one-off 0.2 s out of the medians.
    t = time.process_time()
    scene.build_world()
    build_cpu = time.process_time() - t
    out = []
    for _ in range(runs):
        req = R.plan_request(cfg)
        cpu0 = time.process_time()
        row = plan_experiment(scene, tpg, source, req, maps=maps)
        cpu = time.process_time() - cpu0
        r = row.result
        out.append({
            "status": r.status,
            "sequence": list(r.sequence),
            "sequences_tried": r.sequences_tried,
            "dense_check_ok": r.dense_check_ok,
            "failed_action": row.failed_action,
            "reason": row.reason,
            "cpu_s": cpu,
            "timings": r.timings,
            "counters": getattr(r, "counters", {}),
            "steps": {s.label: [s.part_tag, s.grasp_index, s.attempts] for s in r.steps},
        })
    cpus = [o["cpu_s"] for o in out]
    return {
        "scenario": f"runner_{config}",
        "runs": runs,
        "grasps_on_parts_of_interest": {n: i["grasps_on_parts_of_interest"]
                                        for n, i in info.items()},
        "world_build_cpu_s": build_cpu,
        "statuses": [o["status"] for o in out],
        "median_cpu_s": statistics.median(cpus),
        "max_cpu_s": max(cpus),
        "median_wall_s": statistics.median(o["timings"]["total"] for o in out),
        "all_runs": out,
    }


def _micro(seed: int) -> dict:
    pl = _core.planning
    world = pl.WamWorld()
    X = np.eye(4)
    X[:3, 3] = [0.7, 0.0, 0.5]
    world.add_box("wall", [0.6, 0.04, 1.0], X)
    Xd = np.diag([1.0, -1.0, -1.0, 1.0])
    qs, t_ik = [], []
    for y in (0.3, -0.3):
        r = pl.IkRequest()
        Xd[:3, 3] = [0.6, y, 0.35]
        r.X_WH = Xd
        r.seed = seed
        r.max_solutions = 1
        t = time.perf_counter()
        qs.append(np.asarray(world.solve_ik(r).solutions)[0])
        t_ik.append(time.perf_counter() - t)
    t_rrt = []
    for k in range(10):
        m = pl.MotionRequest()
        m.start, m.goal, m.seed, m.time_limit = qs[0], qs[1], seed + k, 5.0
        res = pl.plan_motion(world, m)
        t_rrt.append(res.seconds_plan + res.seconds_simplify + res.seconds_check)
    t = time.perf_counter()
    n = 2000
    for _ in range(n):
        world.is_valid(qs[0])
    t_check = (time.perf_counter() - t) / n
    return {
        "ik_collision_free_s": t_ik,
        "rrt_around_wall_s_median": statistics.median(t_rrt),
        "rrt_around_wall_s_max": max(t_rrt),
        "validity_check_us": 1e6 * t_check,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--scenarios",
        nargs="*",
        default=["experiment1", "experiment1_obstacles", "no_leg_grasps", "micro"],
    )
    ap.add_argument("--cache", default=".bench-cache/graspmaps", help="grasp-map cache (table1)")
    args = ap.parse_args(argv)
    report: dict = {
        "machine": platform.machine(),
        "python": platform.python_version(),
        "loadavg_before": os.getloadavg(),
        "target_s": 2.0,
        "paper_s": 68.0,
        "grasp_maps": "stand-in (hand-written) blocks, 20 grasps per part",
    }
    results = []
    for s in args.scenarios:
        if s == "experiment1":
            results.append(_plan_runs(s, args.runs, args.seed))
        elif s == "experiment1_obstacles":
            results.append(_plan_runs(s, args.runs, args.seed, obstacles=True))
        elif s == "no_leg_grasps":
            results.append(_plan_runs(s, max(1, args.runs // 2), args.seed, no_legs=True))
        elif s == "table1":
            results += _table1(args.runs, args.seed, args.cache)
        elif s.startswith("runner_"):
            results.append(_runner_runs(s[len("runner_"):], args.runs, args.cache))
            r = results[-1]
            print(f"{s}: {r['statuses']} median CPU {r['median_cpu_s']:.2f} s", file=sys.stderr,
                  flush=True)
        elif s == "micro":
            results.append({"scenario": "micro", **_micro(args.seed)})
        else:
            print(f"unknown scenario {s!r}", file=sys.stderr)
            return 2
    report["results"] = results
    report["loadavg_after"] = os.getloadavg()
    json.dump(report, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
