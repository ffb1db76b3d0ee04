"""Replay speed: a synthesized demonstration replayed through the ODE scene, as JSON on stdout.

For each of the paper's demonstrations (experiment 1: A1B1C1, C1A1B1; experiment 2: A2B2C2D2,
C2D2A2B2), synthesize the stream (seeded), write it as a recording file, read it back and replay
it through a fresh scene (forward kinematics of the hand, 2 ODE steps per 100 Hz sample, virtual
grasping, settling), then recognise the actions. Reported: the demonstration's duration, the
replay's wall time, the real-time factor (> 1 is faster than real time), and the actions.

    python benchmarks/bench_replay_ode.py [--demos 1:A1B1C1 1:C1A1B1] [--seed 0]

Timings on a shared machine are noisy; the output records the load average and the replay's
process CPU time beside its wall time.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from partgrasp.demo.recognize_actions import recognize_actions
from partgrasp.demo.recording import load_recording, save_recording
from partgrasp.demo.replay import replay
from partgrasp.demo.scene import DemoScene
from partgrasp.demo.synth import SynthOptions, synthesize
from partgrasp.demo.task_script import experiment_script


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demos", nargs="+", default=["1:A1B1C1", "1:C1A1B1"])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for spec in args.demos:
            exp, order = spec.split(":")
            script = experiment_script(int(exp), order)
            t0 = time.perf_counter()
            try:
                stream = synthesize(script, SynthOptions(seed=args.seed))
            except Exception as exc:  # a failed synthesis is a result to report, not a crash
                rows.append({"demo": spec, "error": str(exc)})
                continue
            synth_s = time.perf_counter() - t0
            path = save_recording(Path(tmp) / f"{exp}-{order}.pgrec", stream)
            rec = load_recording(path)
            c0 = time.process_time()
            res = replay(rec.stream, DemoScene.from_script(script))
            cpu = time.process_time() - c0
            actions = recognize_actions(res, [s.label for s in script.steps])
            rows.append({
                "demo": spec, "samples": len(stream), "duration_s": round(stream.duration, 3),
                "synthesis_s": round(synth_s, 3), "replay_s": round(res.wall_seconds, 3),
                "real_time_factor": round(res.real_time_factor, 2),
                # Process CPU time: what the replay costs on one free core of a shared machine.
                "replay_cpu_s": round(cpu, 3),
                "cpu_real_time_factor": round(res.duration / max(cpu, 1e-9), 2),
                "actions": [a.describe() for a in actions],
            })
    out = {"benchmark": "replay", "seed": args.seed, "loadavg": os.getloadavg(), "results": rows}
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return out


if __name__ == "__main__":
    main()
