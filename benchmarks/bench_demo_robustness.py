"""Robustness of the demonstration pipeline over synthesizer seeds, as JSON on stdout.

For every seed and every experiment of the paper (1: A1B1C1 and C1A1B1; 2: A2B2C2D2 and
C2D2A2B2), both demonstrations are synthesized with that seed, replayed from their streams
through a fresh ODE scene (what a recorded demonstration goes through) and turned into augmented
actions; the pair then learns a TPG. Reported per experiment:

- ``demo_rate``: demonstrations whose recognised actions are exactly the expected ones (the
  action keys of issue 7, one per step, in the demonstrated order of labels);
- ``tpg_rate``: seeds whose two demonstrations learn exactly the paper's TPG;
- ``failures``: for every failed demonstration, why (a synthesis error, a missing or extra grasp,
  the wrong part, relation or turn), so a regression points at its cause.

    python benchmarks/bench_demo_robustness.py [--seeds 0-19] [--experiments 1 2] [--jobs 1]
                                               [--log seeds.jsonl]

``--jobs N`` runs seeds in N processes (the machine is shared: 1 by default).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

EXPECTED = {
    1: {
        "orders": ("A1B1C1", "C1A1B1"),
        "actions": {
            "A1": ("table", "leg", "on_ground", None, True),
            "B1": ("cup", "handle", "on_top_of", "table", False),
            "C1": ("chair", "back", "on_ground", None, False),
        },
        "tpg": {("A1", "B1")},
    },
    2: {
        "orders": ("A2B2C2D2", "C2D2A2B2"),
        "actions": {
            "A2": ("cup", "body", "on_ground", None, False),
            "B2": ("plier", "handle", "inside", "cup", False),
            "C2": ("horse", "leg", "on_ground", None, False),
            "D2": ("horse", "body", "on_ground", None, True),
        },
        "tpg": {("A2", "B2"), ("C2", "D2")},
    },
}


def _parse_seeds(spec: str) -> list[int]:
    out: list[int] = []
    for part in spec.split(","):
        if "-" in part:
            a, b = part.split("-")
            out.extend(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def _one_demo(experiment: int, order: str, seed: int) -> dict:
    """Synthesize, replay and recognise one demonstration; compare with the expected actions."""
    from partgrasp.demo.recognize_actions import recognize_actions
    from partgrasp.demo.replay import replay
    from partgrasp.demo.scene import DemoScene
    from partgrasp.demo.synth import SynthOptions, synthesize
    from partgrasp.demo.task_script import experiment_script

    exp = EXPECTED[experiment]
    script = experiment_script(experiment, order)
    labels = [s.label for s in script.steps]
    row: dict = {"order": order, "seed": seed}
    t0 = time.perf_counter()
    try:
        stream = synthesize(script, SynthOptions(seed=seed))
    except Exception as exc:  # a failed synthesis is a result to report, not a crash
        row.update(ok=False, reason=f"synthesis: {exc}", seconds=time.perf_counter() - t0)
        return row
    result = replay(stream, DemoScene.from_script(script))
    actions = recognize_actions(result, labels)
    row["seconds"] = round(time.perf_counter() - t0, 2)
    row["real_time_factor"] = round(result.real_time_factor, 2)
    got = [a.key for a in actions]
    want = [exp["actions"][lab] for lab in labels]
    row["ok"] = got == want
    if not row["ok"]:
        problems = []
        if len(result.grasps) != len(labels):
            objs = ", ".join(g.object for g in result.grasps)
            problems.append(f"{len(result.grasps)} grasps ({objs}) for {len(labels)} steps")
        for lab, w, a in zip(labels, want, actions):
            if a.key != w:
                problems.append(f"{lab}: got {a.describe()} (key {a.key}), want key {w}; "
                                f"votes {a.evidence.get('votes')}, tilt "
                                f"{a.evidence.get('tilt_degrees', float('nan')):.0f}")
        row["reason"] = "; ".join(problems) or f"got {got}"
    row["actions"] = [a.to_dict() for a in actions]
    return row


def _one_seed(experiment: int, seed: int) -> dict:
    from partgrasp.demo.actions import AugmentedAction
    from partgrasp.task import TaskPrecedenceGraph

    exp = EXPECTED[experiment]
    demos = [_one_demo(experiment, order, seed) for order in exp["orders"]]
    tpg_ok = False
    tpg_edges = None
    if all("actions" in d for d in demos):
        try:
            seqs = [[AugmentedAction.from_dict(a) for a in d["actions"]] for d in demos]
            tpg = TaskPrecedenceGraph.from_demonstration(seqs[0]).add_demonstration(seqs[1])
            tpg_edges = sorted(tpg.named_edges())
            tpg_ok = set(tpg.named_edges()) == exp["tpg"]
        except Exception as exc:  # differing action sets are an error by design
            tpg_edges = f"error: {exc}"
    for d in demos:
        d.pop("actions", None)
    return {"experiment": experiment, "seed": seed, "demos": demos, "tpg_ok": tpg_ok,
            "tpg_edges": tpg_edges}


def run(seeds: list[int], experiments: list[int], jobs: int = 1, log: str | None = None) -> dict:
    # Seed-major order: a run cut short still covers every experiment.
    tasks = [(e, s) for s in seeds for e in experiments]
    t0 = time.perf_counter()
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            rows = list(pool.map(_one_seed, *zip(*tasks)))
    else:
        rows = []
        for e, s in tasks:
            rows.append(_one_seed(e, s))
            if log:
                # One JSON line per seed as it completes: a long run that is stopped keeps them.
                with open(log, "a", encoding="utf-8") as fh:
                    fh.write(json.dumps(rows[-1]) + "\n")
            verdict = "ok" if rows[-1]["tpg_ok"] else "FAIL"
            sys.stderr.write(f"\rexperiment {e} seed {s}: tpg {verdict}  ")
            sys.stderr.flush()
        sys.stderr.write("\n")
    out: dict = {"benchmark": "demo_robustness", "seeds": seeds, "loadavg": os.getloadavg(),
                 "wall_seconds": round(time.perf_counter() - t0, 1), "experiments": {}}
    for e in experiments:
        mine = [r for r in rows if r["experiment"] == e]
        demos = [d for r in mine for d in r["demos"]]
        n_ok = sum(d["ok"] for d in demos)
        out["experiments"][str(e)] = {
            "demos": len(demos), "demos_exact": n_ok, "demo_rate": n_ok / max(len(demos), 1),
            "seeds": len(mine), "tpg_exact": sum(r["tpg_ok"] for r in mine),
            "tpg_rate": sum(r["tpg_ok"] for r in mine) / max(len(mine), 1),
            "failures": [{"seed": d["seed"], "order": d["order"], "reason": d.get("reason")}
                         for d in demos if not d["ok"]],
            "tpg_failures": [{"seed": r["seed"], "edges": r["tpg_edges"]}
                             for r in mine if not r["tpg_ok"]],
        }
    return out


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-19", help="seeds, e.g. 0-19 or 1,2,5")
    ap.add_argument("--experiments", type=int, nargs="+", default=[1, 2], choices=(1, 2))
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--log", help="append each seed's result to this file (JSON lines)")
    args = ap.parse_args(argv)
    out = run(_parse_seeds(args.seeds), args.experiments, args.jobs, args.log)
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return out


if __name__ == "__main__":
    main()
