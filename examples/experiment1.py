"""The paper's experiment 1 (§V, Fig. 5, Table I) end to end on the built-in objects.

    python examples/experiment1.py [--out DIR] [--pictures] [--baseline]

Perception of both scenes, two synthetic demonstrations (A1 B1 C1 and C1 A1 B1) replayed in the
ODE scene, the task precedence graph {(A1, B1)}, part-based grasp maps (20 grasps per part) and
the WAM's plan: the table by a leg turned upside down, the cup by its handle onto the table, the
chair by its back. ``--baseline`` adds the OpenRAVE-style columns (90 and 270 grasps per object).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from typing import Any

from partgrasp.experiments import builtin_config
from partgrasp.experiments.runner import run_experiment


def main(argv: Sequence[str] | None = None, name: str = "experiment1") -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="report folder (default: a temporary folder)")
    ap.add_argument("--pictures", action="store_true", help="draw the report's pictures")
    ap.add_argument("--baseline", action="store_true", help="add the baseline columns")
    args = ap.parse_args(argv)
    out = args.out or tempfile.mkdtemp(prefix=f"partgrasp-{name}-")
    report = run_experiment(builtin_config(name), out, print, pictures=args.pictures,
                            baseline=args.baseline)
    planning = report.stages["planning"]
    if planning["plan_status"] == "success":
        outcome = f"planned {' '.join(planning['sequence'])} grasping {planning['steps']}"
    else:
        outcome = f"action {planning['failed_action']} failed: {planning['reason']}"
    print(f"TPG {report.stages['demonstration']['tpg_edges']}; plan {planning['plan_status']}: "
          f"{outcome}; report in {out}")
    return {"tpg_edges": report.stages["demonstration"]["tpg_edges"],
            "plan_status": planning["plan_status"], "steps": planning["steps"],
            "failed_action": planning["failed_action"], "reason": planning["reason"],
            "dense_check_ok": planning["dense_check_ok"], "out": out}


if __name__ == "__main__":
    sys.exit(0 if main()["plan_status"] == "success" else 1)
