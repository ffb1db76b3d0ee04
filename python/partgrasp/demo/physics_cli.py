"""``partgrasp demo synthesize`` and ``partgrasp demo replay``: the physics side of issue 7.

::

    partgrasp demo synthesize (--experiment {1,2} [--order C1A1B1] | --script TASK.toml)
                              [--seed N] -o DEMO.pgrec [--actions ACTIONS.json]
    partgrasp demo replay DEMO.pgrec [--script TASK.toml] -o ACTIONS.json [--png FRAMES.png]
                          [--frames DIR] [--gif REPLAY.gif] [--per-action N]

A synthesized recording keeps its task script in the stream's metadata, so ``replay`` rebuilds
the same scene from it; a recording from real devices needs ``--script`` for the scene.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any


from partgrasp.errors import InvalidInputError

__all__ = ["add_cli"]


def _script_from(args: argparse.Namespace, meta: dict | None = None):
    from partgrasp.demo.task_script import TaskScript, experiment_script, load_task_script

    if getattr(args, "script", None):
        return load_task_script(args.script)
    if getattr(args, "experiment", None):
        return experiment_script(args.experiment, args.order)
    if meta and isinstance(meta.get("task"), dict):
        return TaskScript.from_dict(meta["task"], where="recording meta 'task'")
    raise InvalidInputError("give --script TASK (or --experiment N for the paper's scenes)")


def _cmd_synthesize(args: argparse.Namespace) -> int:
    from partgrasp.demo.actions_io import save_actions
    from partgrasp.demo.recognize_actions import recognize_actions
    from partgrasp.demo.recording import save_recording
    from partgrasp.demo.synth import SynthOptions, Synthesizer

    script = _script_from(args)
    syn = Synthesizer(script, SynthOptions(seed=args.seed))
    stream = syn.run(progress=True)
    out = save_recording(args.output, stream)
    print(f"wrote {out} ({len(stream)} samples, {stream.duration:.1f} s)")
    if args.actions:
        actions = recognize_actions(syn.replayer.finish(), [s.label for s in script.steps])
        save_actions(args.actions, actions, source=str(out))
        for a in actions:
            print(f"  {a.label or '-'}: {a.describe()}")
    return 0


def _cmd_replay(args: argparse.Namespace) -> int:
    from partgrasp.demo.actions_io import save_actions
    from partgrasp.demo.frames import render_frames, render_replay
    from partgrasp.demo.recognize_actions import recognize_actions
    from partgrasp.demo.recording import load_recording
    from partgrasp.demo.replay import ReplayOptions, replay
    from partgrasp.demo.scene import DemoScene

    rec = load_recording(args.recording)
    stream = rec.stream
    script = _script_from(args, dict(stream.meta))
    scene = DemoScene.from_script(script)
    every = max(1, len(stream) // 12) if args.png else 0
    if args.frames or args.gif:
        # 20 frames a second: enough to find each action's key moments and to animate.
        every = max(1, int(round(0.05 * len(stream) / max(stream.duration, 1e-9))))
    result = replay(stream, scene, ReplayOptions(record_every=every), progress=True)
    labels = [s.label for s in script.steps] if len(script.steps) == len(result.grasps) else None
    actions = recognize_actions(result, labels)
    save_actions(args.output, actions, source=str(args.recording))
    print(f"replayed {stream.duration:.1f} s in {result.wall_seconds:.1f} s "
          f"({result.real_time_factor:.1f}x real time); {len(actions)} actions -> {args.output}")
    for a in actions:
        print(f"  {a.label or '-'}: {a.describe()}")
    if args.png:
        frames = result.frames[:: max(1, len(result.frames) // 8)][:8]
        render_frames(args.png, scene, frames)
        print(f"frames -> {args.png}")
    if args.frames or args.gif:
        pics = render_replay(result, args.frames, args.gif, per_action=args.per_action,
                             labels=labels, progress=_bar("pictures"))
        sys.stderr.write("\n")
        if pics.frames:
            print(f"{len(pics.frames)} frames -> {args.frames}")
        if pics.gif:
            print(f"animation -> {pics.gif}")
    return 0


def _bar(what: str):
    def report(done: int, total: int) -> None:
        sys.stderr.write(f"\r{what} {done}/{total}")
        sys.stderr.flush()

    return report


def add_cli(subparsers: Any) -> None:
    """Register ``synthesize`` and ``replay`` under ``partgrasp demo``."""
    s = subparsers.add_parser("synthesize", help="turn a task script into a demonstration")
    g = s.add_mutually_exclusive_group(required=True)
    g.add_argument("--script", help="task script (.toml or .json)")
    g.add_argument("--experiment", type=int, choices=(1, 2), help="the paper's experiment")
    s.add_argument("--order", help="step labels in demonstration order, e.g. C1A1B1")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("-o", "--output", required=True, help="recording file to write")
    s.add_argument("--actions", help="also write the recognised actions (JSON)")
    s.set_defaults(func=_cmd_synthesize)
    r = subparsers.add_parser("replay", help="replay a recording through the ODE scene")
    r.add_argument("recording")
    r.add_argument("--script", help="task script of the scene (default: the recording's own)")
    r.add_argument("-o", "--output", required=True, help="actions file to write (JSON)")
    r.add_argument("--png", help="write a picture of frames of the replay")
    r.add_argument("--frames", metavar="DIR", help="write each action's key moments as PNGs")
    r.add_argument("--gif", metavar="OUT.gif", help="write an animation of the replay (GIF)")
    r.add_argument("--per-action", type=int, default=4, choices=range(1, 6), metavar="N",
                   help="key moments per action, 1-5 (default 4)")
    r.set_defaults(func=_cmd_replay)


