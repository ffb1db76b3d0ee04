"""`partgrasp run CONFIG`: the pipeline of the paper's experiments, stage by stage, into a report.

Stages (paper §III–§V), each timed:

1. **perception** — every object of both scenes is built (or loaded), segmented (§III) and
   recognised (§III-A); the annotated segmentation of each is drawn. Every step's part tag must
   exist on its object in both scenes, else the run stops with an error naming the step.
2. **demonstration** — each demonstration is performed by the synthetic demonstrator (or read from
   a recording), replayed in the ODE scene and turned into augmented actions (§IV-A); the TPG is
   learned from them.
3. **grasp maps** — part-based maps of the parts of interest (Algorithm 1) and the baseline's
   (§IV-B).
4. **planning** — the part-based manipulation planner on the robot scene (§IV-C).

The stages a build of partgrasp lacks are reported as ``"skipped"`` with the reason, never faked.
The report folder holds ``report.json`` (everything, machine-readable), ``report.md`` (the
tables) and the pictures.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp.errors import InvalidInputError
from partgrasp.experiments.config import ExperimentConfig, ObjectSpec

__all__ = ["REST_CLEARANCE", "ExperimentReport", "PerceivedObject", "build_mesh", "paper_table",
           "phase_table", "plan_request", "run_experiment", "stand_upright", "support_height",
           "upright_rotation", "without_timings"]

Progress = Callable[[str], None]


@dataclass
class PerceivedObject:
    """One object after perception: its mesh in the scene, segmentation and recognition."""

    spec: ObjectSpec
    environment: str
    mesh: Any
    segmentation: Any
    recognition: Any
    seconds: dict[str, float] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        rec = self.recognition
        return {
            "name": self.spec.name, "environment": self.environment, "source": self.spec.source,
            "vertices": self.mesh.n_vertices, "parts": self.segmentation.n_parts,
            "class": rec.object_class,
            "ranking": [(c.name, round(c.score, 4)) for c in rec.ranking[:3]],
            "tags": [p.tag for p in rec.parts], "override": dict(rec.override),
            "seconds": dict(self.seconds),
        }


@dataclass
class ExperimentReport:
    """What :func:`run_experiment` produced (also written to ``report.json``)."""

    config: ExperimentConfig
    out_dir: Path
    stages: dict[str, dict[str, Any]] = field(default_factory=dict)
    objects: dict[tuple[str, str], PerceivedObject] = field(default_factory=dict)
    tpg: Any = None

    def to_dict(self) -> dict[str, Any]:
        return {"config": self.config.to_dict(), "stages": self.stages,
                "objects": [o.summary() for o in self.objects.values()],
                "phase_table": phase_table(self)}


_UP = {"+x": (0, 1.0), "-x": (0, -1.0), "+y": (1, 1.0), "-y": (1, -1.0), "+z": (2, 1.0),
       "-z": (2, -1.0)}


def upright_rotation(up: str) -> np.ndarray:
    """The proper rotation (3, 3) taking the mesh axis ``up`` to +z."""
    axis, sign = _UP[up]
    z = np.zeros(3)
    z[axis] = sign
    # Any x perpendicular to the new z; the right-handed completion keeps det = +1, so a
    # mesh's orientation (outward normals) survives.
    x = np.eye(3)[(axis + 1) % 3]
    y = np.cross(z, x)
    return np.vstack([x, y, z])


def stand_upright(vertices: np.ndarray, up: str) -> tuple[np.ndarray, np.ndarray]:
    """A mesh file's vertices (n, 3) turned so that its axis ``up`` points to +z, centred in x, y
    on its bounding box and put on z = 0, and the (3,) extent of that box (before any scaling).

    The placement of every mesh file the project stands up: a config's objects
    (:func:`build_mesh`), ``partgrasp graspmap --up`` and the SHREC'07 grasp benchmark."""
    V = np.asarray(vertices) @ upright_rotation(up).T
    lo, hi = V.min(axis=0), V.max(axis=0)
    return V - np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]]), hi - lo


def build_mesh(spec: ObjectSpec) -> Any:
    """The object's mesh in its own frame, standing on z = 0, centred on its footprint.

    Built-in objects are made that way. A mesh file (SHREC'07's models have arbitrary pose and
    scale) is turned so that its ``up`` axis points to +z, centred in x, y on its bounding box,
    put on z = 0 and scaled to ``height`` (or by ``scale``).
    """
    from partgrasp.mesh import Mesh, load_mesh
    from partgrasp.objects import make_object

    if spec.kind is not None:
        obj = make_object(spec.kind, seed=spec.seed, **dict(spec.params))
        return Mesh(obj.vertices * spec.scale, obj.faces, source=spec.source)
    m = load_mesh(spec.mesh)  # type: ignore[arg-type]
    V, ext = stand_upright(m.vertices, spec.up)
    scale = spec.scale if spec.height is None else spec.height / float(ext[2])
    return Mesh(V * scale, m.faces, source=spec.source)


def _perceive(cfg: ExperimentConfig, report: ExperimentReport, progress: Progress,
              pictures_on: bool) -> None:
    from partgrasp.recognition import recognize
    from partgrasp.segmentation import segment
    from partgrasp.viz import render_segmentation

    t0 = time.perf_counter()
    pictures = []
    for env, specs in (("demonstration", cfg.demo_objects), ("robot", cfg.robot_objects)):
        for spec in specs:
            t = time.perf_counter()
            mesh = build_mesh(spec)
            t_build = time.perf_counter() - t
            t = time.perf_counter()
            seg = segment(mesh, **dict(cfg.segmentation))
            t_seg = time.perf_counter() - t
            t = time.perf_counter()
            # A config's class override resolves what recognition cannot (recorded in the
            # result and the report), like the CLI's --class.
            rec = recognize(seg, override={"class": spec.object_class}
                            if spec.object_class else None)
            t_rec = time.perf_counter() - t
            obj = PerceivedObject(spec, env, mesh, seg, rec,
                                  {"build": t_build, "segmentation": t_seg, "recognition": t_rec})
            report.objects[env, spec.name] = obj
            progress(f"perception: {env} {spec.name}: {rec.object_class}, {seg.n_parts} parts "
                     f"({t_seg:.2f} s + {t_rec:.2f} s)")
            if pictures_on:
                png = report.out_dir / f"parts_{env}_{spec.name}.png"
                render_segmentation(png, seg, tags=[f"{a.tag or '?'}" for a in rec.parts])
                pictures.append(png.name)
    # A step's part must exist on its object in both scenes: checked here, before any
    # demonstration or planning time is spent.
    for step in cfg.steps:
        for env in ("demonstration", "robot"):
            obj = report.objects[env, step.object]
            if not obj.recognition.parts_tagged(step.part):
                have = sorted({p.tag for p in obj.recognition.parts if p.tag})
                raise InvalidInputError(
                    f"{cfg.source}: step {step.label}: the {env} scene's {step.object} "
                    f"(recognised as {obj.recognition.object_class}) has no part tagged "
                    f"{step.part!r}; its parts: {', '.join(have) or 'none'}")
    seg_times = [o.seconds["segmentation"] for o in report.objects.values()]
    rec_times = [o.seconds["recognition"] for o in report.objects.values()]
    report.stages["perception"] = {
        "status": "done", "seconds": sum(sum(o.seconds.values()) for o in report.objects.values()),
        "wall_seconds_with_pictures": time.perf_counter() - t0,
        "segmentation_seconds_total": sum(seg_times), "recognition_seconds_total": sum(rec_times),
        "pictures": pictures,
    }


def task_script(cfg: ExperimentConfig) -> Any:
    """The demonstration scene and steps as the synthetic demonstrator's task script."""
    from partgrasp.demo.task_script import TaskScript

    objects = []
    for o in cfg.demo_objects:
        if o.kind is None or o.params or o.scale != 1.0:
            raise InvalidInputError(
                f"{cfg.source}: demonstration.objects ({o.name}): the demonstration scene takes "
                "built-in objects with a seed only (no mesh files, params or scale yet)")
        objects.append({"name": o.name, "kind": o.kind, "position": list(o.position),
                        "yaw": o.yaw, "seed": o.seed})
    steps = []
    for st in cfg.steps:
        d = {"label": st.label, "object": st.object, "part": st.part, "relation": st.relation,
             "turned": st.turned}
        if st.target is not None:
            d["target"] = st.target
        if st.goal is not None:
            d["goal"] = list(st.goal)
        steps.append(d)
    return TaskScript.from_dict({"name": cfg.name, "objects": objects, "steps": steps},
                                where=cfg.source)


def _demonstrate(cfg: ExperimentConfig, report: ExperimentReport, progress: Progress,
                 pictures_on: bool) -> None:
    """Synthesise (or load), replay and recognise every demonstration; learn the TPG (§IV-A)."""
    from partgrasp.demo.actions_io import save_actions
    from partgrasp.demo.recognize_actions import recognize_actions
    from partgrasp.demo.recording import load_recording
    from partgrasp.demo.replay import ReplayOptions, replay
    from partgrasp.demo.scene import DemoScene
    from partgrasp.demo.synth import SynthOptions, synthesize
    from partgrasp.task import learn_tpg

    script = task_script(cfg)
    sequences, names, per_demo = [], [], []
    mismatches: list[str] = []
    demo_pictures: list[str] = []
    seconds = {"synthesis": 0.0, "replay": 0.0, "recognition": 0.0, "tpg": 0.0}
    for k, demo in enumerate(cfg.demonstrations):
        seed = demo.seed if demo.seed is not None else cfg.seed + k + 1
        t = time.perf_counter()
        if demo.order is not None:
            this = script.reordered(list(demo.order))
            stream = synthesize(this, SynthOptions(seed=seed))
            name = "".join(demo.order)
        else:
            this = script
            stream = load_recording(demo.recording)  # type: ignore[arg-type]
            name = demo.recording.name  # type: ignore[union-attr]
        t_syn = time.perf_counter() - t
        t = time.perf_counter()
        # Recording frames (for the pictures) costs a copy of the poses every 5th step.
        result = replay(stream, DemoScene.from_script(this),
                        ReplayOptions(record_every=5) if pictures_on else None)
        t_rep = time.perf_counter() - t
        t = time.perf_counter()
        actions = recognize_actions(result, [s.label for s in this.steps])
        t_rec = time.perf_counter() - t
        seconds["synthesis"] += t_syn
        seconds["replay"] += t_rep
        seconds["recognition"] += t_rec
        save_actions(report.out_dir / f"demo{k + 1}_{name}.actions.json", actions,
                     source=f"{cfg.name} demonstration {k + 1} ({name}, seed {seed})")
        sequences.append(actions)
        names.append(name)
        if pictures_on:
            from partgrasp.demo.frames import render_replay

            # The paper's Figs. 5 and 7, top rows: key moments of each action, and the replay
            # as an animation.
            pics = render_replay(result, frames_dir=report.out_dir / f"demo{k + 1}_frames",
                                 gif=report.out_dir / f"demo{k + 1}_{name}.gif",
                                 labels=[s.label for s in this.steps], per_action=3)
            demo_pictures += [str(f.relative_to(report.out_dir)) for f in pics.frames]
            if pics.gif is not None:
                demo_pictures.append(pics.gif.name)
        if demo.order is not None:
            mismatches += _check_demonstration(cfg, list(demo.order), actions, k + 1)
        per_demo.append({"name": name, "seed": seed, "duration_s": stream.duration,
                         "actions": [a.describe() for a in actions],
                         "seconds": {"synthesis": t_syn, "replay": t_rep, "recognition": t_rec}})
        progress(f"demonstration {k + 1} ({name}): {len(actions)} actions, replay {t_rep:.1f} s "
                 f"for {stream.duration:.1f} s of demonstration")
    if mismatches:
        # The synthetic demonstrator was asked for these steps and the scene saw otherwise
        # (an impossible placement, a part the hand cannot hold): a reported failure of those
        # actions, and nothing is learned from demonstrations that did not happen.
        for m in mismatches:
            progress(f"demonstration: {m}")
        report.stages["demonstration"] = {
            "status": "failed", "reason": "; ".join(mismatches), "seconds": sum(seconds.values()),
            "phase_seconds": seconds, "demonstrations": per_demo, "mismatches": mismatches}
        return
    t = time.perf_counter()
    tpg = learn_tpg(sequences, names)
    seconds["tpg"] = time.perf_counter() - t
    tpg.save(report.out_dir / "tpg.json")
    if pictures_on:
        tpg.render(report.out_dir / "tpg.png")
    report.tpg = tpg
    edges = sorted(tpg.named_edges())
    progress(f"TPG: {edges}")
    report.stages["demonstration"] = {
        "status": "done", "seconds": sum(seconds.values()), "phase_seconds": seconds,
        "demonstrations": per_demo, "tpg_edges": [list(e) for e in edges],
        "pictures": demo_pictures,
        "linear_extensions": tpg.count_linear_extensions(),
    }


def _check_demonstration(cfg: ExperimentConfig, order: list[str], actions: list[Any],
                         number: int) -> list[str]:
    """How the recognised actions of a synthesised demonstration differ from its steps."""
    out = []
    if len(actions) != len(order):
        out.append(f"demonstration {number} ({''.join(order)}): {len(actions)} actions "
                   f"recognised for {len(order)} steps: "
                   + "; ".join(a.describe() for a in actions))
        return out
    for label, a in zip(order, actions):
        st = cfg.step(label)
        want = (st.object, st.part, st.relation, st.target, st.turned)
        got = (a.object, a.part_class or a.part, a.relation, a.target, a.turned)
        if want != got:
            out.append(f"demonstration {number}: step {label} ({st.object} by its {st.part}, "
                       f"{'turned, ' if st.turned else ''}{st.relation.replace('_', ' ')}"
                       f"{' ' + st.target if st.target else ''}) was not performed: the scene "
                       f"shows '{a.describe()}'")
    return out


def _robot_scene(cfg: ExperimentConfig, report: ExperimentReport) -> Any:
    """The planner's scene from the robot objects as perceived: recognised tags, not ground truth."""
    from partgrasp.planner.scene import Goal, Obstacle, Scene, SceneObject, pose_xyz_yaw

    objects = {}
    for i, o in enumerate(cfg.robot_objects):
        po = report.objects["robot", o.name]
        tags = tuple(p.tag or "" for p in po.recognition.parts)
        X_WO = pose_xyz_yaw((o.position[0], o.position[1], 0.0), o.yaw)
        X_WO[2, 3] = support_height(cfg, i, po.mesh.vertices)
        objects[o.name] = SceneObject(
            o.name, po.mesh.vertices, po.mesh.faces, po.segmentation.face_labels, tags,
            X_WO, o.source)
    obstacles = [Obstacle(b.name, b.size, pose_xyz_yaw(b.position, b.yaw))
                 for b in cfg.obstacles]
    goals = {label: Goal(position=xy) for label, xy in cfg.robot_goals.items()}
    return Scene(objects=objects, obstacles=obstacles, goals=goals, source=cfg.source)


# Gap (metres) between an object resting on obstacles and their tops: the manipulation planner
# releases what it places this far above its support (PlanRequest.place_clearance), so the
# object starts as the robot would have left it; touching would need the support's contact
# allowed while lifting, which only the floor and an action's target get.
REST_CLEARANCE = 0.003


def support_height(cfg: ExperimentConfig, index: int, vertices: np.ndarray) -> float:
    """Height of robot object ``index``'s frame origin: 0 on the floor, else just above the
    tops of the obstacles it rests on (``on``), each of which must lie under its footprint.

    Parameters
    ----------
    cfg : ExperimentConfig
    index : int
        Index into ``cfg.robot_objects``.
    vertices : (n, 3) float
        The object's mesh in its own frame (standing on z = 0).

    Raises
    ------
    InvalidInputError
        When a named obstacle is not under the object's lowest surface (it would not carry it).
    """
    spec = cfg.robot_objects[index]
    if not spec.on:
        return 0.0
    by_name = {b.name: b for b in cfg.obstacles}
    c, s = np.cos(np.radians(spec.yaw)), np.sin(np.radians(spec.yaw))
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    V = np.asarray(vertices) @ R.T + np.array([*spec.position, 0.0])
    # The object's underside: vertices within 2 mm of its lowest point (a plier's flat face, a
    # cup's foot ring).
    low = V[V[:, 2] <= V[:, 2].min() + 0.002]
    for name in spec.on:
        box = by_name[name]
        if not any(box.covers((float(x), float(y))) for x, y in low[:, :2]):
            raise InvalidInputError(
                f"{cfg.source}: robot.objects[{index}] ({spec.name}).on: obstacle {name!r} is "
                f"not under the object's underside (the object at {list(spec.position)}, the "
                f"box's top centred at {list(box.position[:2])}, size {list(box.size[:2])})")
    return max(by_name[n].top for n in spec.on) + REST_CLEARANCE - float(V[:, 2].min())


def _block_counts(gmap: Any, part_tags: tuple[str, ...]) -> dict[str, int]:
    """Grasps per part tag of a map (the baseline's grasps are grouped by the part they touch)."""
    counts: dict[str, int] = {}
    for pid, blk in gmap.blocks.items():
        tag = part_tags[pid] if 0 <= pid < len(part_tags) and part_tags[pid] else f"part{pid}"
        counts[tag] = counts.get(tag, 0) + len(blk)
    return counts


def _sources(cfg: ExperimentConfig, baseline: bool) -> dict[str, Any]:
    from partgrasp.planner import GraspMapSource

    out = {"part_based": GraspMapSource("part_based", per_part=cfg.grasps_per_part,
                                        seed=cfg.seed)}
    if baseline:
        for n in cfg.baseline_sizes:
            if n > 0:
                out[f"baseline_{n}"] = GraspMapSource("baseline", cap=n, seed=cfg.seed)
    return out


def plan_request(cfg: ExperimentConfig) -> Any:
    """The planner request of a run of ``cfg``: its seed, and its time limit per step."""
    from partgrasp.planner import PlanRequest

    return PlanRequest(seed=cfg.seed, time_limit=cfg.time_limit * len(cfg.steps))


def _grasp_maps(cfg: ExperimentConfig, report: ExperimentReport, scene: Any, progress: Progress,
                sources: dict[str, Any], pictures_on: bool) -> dict[str, dict[str, Any]]:
    """Grasp maps of every object the task moves, per approach (§IV-B).

    ``part_based``: Algorithm 1 on every part carrying a demonstrated tag (a tag stands for
    all its parts, so the equivalent parts get blocks too, §IV-C). ``baseline_N``: the
    OpenRAVE-style generator capped at N grasps per object, its grasps grouped by the part they
    touch, so the planner sees what it would have to work with.
    """
    from partgrasp.graspmap import render_grasp_map
    from partgrasp.planner import scene_grasp_maps

    stage: dict[str, Any] = {"status": "done", "per_part": cfg.grasps_per_part,
                             "baseline_sizes": [s.cap for s in sources.values()
                                                if s.kind == "baseline"], "approaches": {}}
    all_maps: dict[str, dict[str, Any]] = {}
    pictures = []
    for approach, source in sources.items():
        maps, info = scene_grasp_maps(scene, report.tpg, source, progress=progress)
        per_object = {}
        for name, gmap in maps.items():
            obj = scene.object(name)
            tags = sorted({st.part for st in cfg.steps if st.object == name})
            counts = _block_counts(gmap, obj.part_tags)
            per_object[name] = dict(info[name], parts=tags,
                                    on_demonstrated_parts={t: counts.get(t, 0) for t in tags},
                                    per_tag=counts, total=len(gmap))
            if pictures_on and len(gmap):
                png = report.out_dir / f"graspmap_{approach}_{name}.png"
                render_grasp_map(report.objects["robot", name].mesh, obj.face_parts, gmap, png)
                pictures.append(png.name)
        all_maps[approach] = maps
        stage["approaches"][approach] = {
            "grasp_maps": source.describe(),
            "seconds": sum(o["seconds"] for o in per_object.values()), "objects": per_object}
    stage["seconds"] = stage["approaches"]["part_based"]["seconds"]
    stage["objects"] = stage["approaches"]["part_based"]["objects"]
    stage["pictures"] = pictures
    report.stages["grasp_maps"] = stage
    return all_maps


def _plan(cfg: ExperimentConfig, report: ExperimentReport, scene: Any,
          all_maps: dict[str, dict[str, Any]], sources: dict[str, Any], progress: Progress,
          pictures_on: bool) -> None:
    """The manipulation planner on the robot scene with the learned TPG (§IV-C), per approach."""
    from partgrasp._io import atomic_write_json
    from partgrasp.planner import plan_experiment

    stage: dict[str, Any] = {"approaches": {}}
    request = plan_request(cfg)
    for approach, maps in all_maps.items():
        row = plan_experiment(scene, report.tpg, sources[approach], request, maps=maps)
        result = row.result
        suffix = "" if approach == "part_based" else f"_{approach}"
        atomic_write_json(report.out_dir / f"plan{suffix}.json",
                          dict(result.to_dict(), failed_action=row.failed_action,
                               reason=row.reason))
        if pictures_on and result.steps and approach == "part_based":
            from partgrasp.planner.render import render_strip

            render_strip(report.out_dir / "plan.png", scene, result)
        dt = row.timings["planning"]
        progress(f"planning ({approach}): {result.status} ({' '.join(result.sequence)}) in "
                 f"{dt:.2f} s" + ("" if result.success else
                                  f": action {row.failed_action}: {row.reason}"))
        d = row.to_dict()
        stage["approaches"][approach] = {
            # A failed plan is an outcome of the experiment, reported, not an error.
            "status": "done" if result.success else f"failed ({result.status})",
            "seconds": dt, "plan_status": result.status,
            **{k: d[k] for k in ("sequence", "message", "failed_action", "reason",
                                 "dense_check_ok", "steps", "failed_attempts",
                                 "failures_by_sequence", "timings")},
        }
    pb = stage["approaches"]["part_based"]
    stage.update({k: pb[k] for k in ("status", "seconds", "plan_status", "sequence", "message",
                                     "failed_action", "reason", "dense_check_ok")})
    stage["steps"] = {k: v["part_tag"] for k, v in pb["steps"].items()}
    report.stages["planning"] = stage


def run_experiment(cfg: ExperimentConfig, out_dir: str | Path,
                   progress: Progress | None = None, *, pictures: bool = True,
                   baseline: bool = True) -> ExperimentReport:
    """Run every stage of ``cfg`` and write the report folder ``out_dir``.

    Parameters
    ----------
    cfg : ExperimentConfig
    out_dir : path
        The report folder (created).
    progress : callable, optional
        Receives one line per finished piece of work.
    pictures : bool
        Draw the pictures (they take longer than the computation they show; stage timings
        never include them).
    baseline : bool
        Also compute the OpenRAVE-style baseline's maps at the config's sizes and plan with
        them (the comparison columns of the paper's Tables I and II).

    Returns
    -------
    ExperimentReport

    Raises
    ------
    InvalidInputError
        For a config the scenes contradict (a step's part tag an object lacks); planning failures
        are not errors but statuses in the report.
    """
    from partgrasp._io import atomic_write_json, atomic_write_text

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _msg: None)
    report = ExperimentReport(cfg, out)

    def timed(stage: str, fn: Callable[..., Any], *args: Any) -> Any:
        # CPU seconds of this process beside the stages' wall-clock seconds: on a shared
        # machine the wall clock measures the load as much as the work (pictures included
        # when drawn).
        t = time.process_time()
        value = fn(*args)
        report.stages[stage]["cpu_seconds"] = time.process_time() - t
        return value

    timed("perception", _perceive, cfg, report, say, pictures)
    timed("demonstration", _demonstrate, cfg, report, say, pictures)
    if report.stages["demonstration"]["status"] == "done":
        t = time.process_time()
        scene = _robot_scene(cfg, report)
        sources = _sources(cfg, baseline)
        maps = _grasp_maps(cfg, report, scene, say, sources, pictures)
        report.stages["grasp_maps"]["cpu_seconds"] = time.process_time() - t
        timed("planning", _plan, cfg, report, scene, maps, sources, say, pictures)
    else:
        for stage in ("grasp_maps", "planning"):
            report.stages[stage] = {"status": "skipped",
                                    "reason": "the demonstrations did not give the task"}
    atomic_write_json(out / "report.json", report.to_dict())
    atomic_write_text(out / "report.md", to_markdown(report))
    return report


def phase_table(report: ExperimentReport) -> dict[str, Any]:
    """The paper's Tables I/II: the time of each phase per approach ("dnf": no plan found).

    Rows are seconds on this machine: segmentation and recognition are means per object (both
    scenes), a demonstration run is the computer's share of one demonstration (synthesis,
    physics replay and action recognition; the demonstration's own length is given beside it),
    grasp maps are summed over the objects the task moves, planning is the whole task.
    ``total_s`` is the part-based pipeline's computing time, everything but the human.
    """
    st = report.stages
    objs = list(report.objects.values())
    approaches = list(st.get("grasp_maps", {}).get("approaches", {"part_based": {}}))
    mean = (lambda xs: sum(xs) / len(xs) if xs else None)
    seg = mean([o.seconds["segmentation"] for o in objs])
    rec = mean([o.seconds["recognition"] for o in objs])
    demos = st.get("demonstration", {}).get("demonstrations", [])
    # The synthetic demonstrator stands in for the human: its time is the human's share, kept
    # apart; replay in the physics scene and action recognition are the computer's.
    demo = mean([d["seconds"]["replay"] + d["seconds"]["recognition"] for d in demos])
    synth = mean([d["seconds"]["synthesis"] for d in demos])
    demo_len = mean([d["duration_s"] for d in demos])
    columns = {}
    for a in approaches:
        gm = st.get("grasp_maps", {}).get("approaches", {}).get(a)
        pl = st.get("planning", {}).get("approaches", {}).get(a)
        planning: Any = None
        if pl is not None:
            planning = pl["seconds"] if pl["plan_status"] == "success" else "dnf"
        columns[a] = {
            "grasps": (f"{report.config.grasps_per_part} per part" if a == "part_based"
                       else f"{a.split('_')[1]} per object"),
            "segmentation_s": seg if a == "part_based" else None,
            "recognition_s": rec if a == "part_based" else None,
            "demonstration_run_s": demo,
            "grasp_maps_s": None if gm is None else gm["seconds"],
            "planning_s": planning,
            "plan_status": None if pl is None else pl["plan_status"],
            "plan_message": None if pl is None else (
                pl["message"] if pl["plan_status"] == "success"
                else f"action {pl['failed_action']}: {pl['reason']}"),
        }
    total = None
    if all(st.get(k, {}).get("status") not in (None, "skipped")
           for k in ("perception", "demonstration", "grasp_maps", "planning")):
        phases = st["demonstration"]["phase_seconds"]
        total = (st["perception"]["seconds"]
                 + st["demonstration"]["seconds"] - phases["synthesis"]
                 + st["grasp_maps"]["seconds"] + st["planning"]["seconds"])
    out = {"columns": columns, "demonstration_length_s": demo_len,
           "demonstration_synthesis_s": synth, "total_s": total}
    paper = paper_table(report.config.name)
    if paper is not None:
        out["paper"] = paper
    return out


# The paper's Tables I and II as printed (seconds, Intel 2.16 GHz): part-based with 20 grasps
# per part, the OpenRAVE generator with 90 and 270 per object; None where the table has "-".
_PAPER = {
    "I": {"part_based": (120.0, 0.8, 45.0, 39.0, 68.0),
          "baseline_90": (None, None, 45.0, 87.0, "dnf"),
          "baseline_270": (None, None, 45.0, 237.0, 81.0)},
    "II": {"part_based": (95.0, 0.8, 48.0, 51.0, 73.0),
           "baseline_90": (None, None, 48.0, 90.0, "dnf"),
           "baseline_270": (None, None, 48.0, 246.0, 95.0)},
}
_PHASE_KEYS = ("segmentation_s", "recognition_s", "demonstration_run_s", "grasp_maps_s",
               "planning_s")


def paper_table(name: str) -> dict[str, Any] | None:
    """The paper's table for the experiment a config reproduces, or None.

    Configs named ``experiment1*`` (with obstacles, SHREC'07 meshes) are experiment 1 (Table I),
    ``experiment2*`` are experiment 2 (Table II); any other config has no paper figures.
    """
    key = "I" if name.startswith("experiment1") else "II" if name.startswith("experiment2") \
        else None
    if key is None:
        return None
    return {"table": key, "machine": "Intel 2.16 GHz",
            "columns": {a: dict(zip(_PHASE_KEYS, v)) for a, v in _PAPER[key].items()}}


_KEEP = {"duration_s", "demonstration_length_s"}


def without_timings(data: Any) -> Any:
    """``data`` (a report's JSON form) without the measured times: what determinism compares."""
    if isinstance(data, dict):
        return {k: without_timings(v) for k, v in data.items()
                if not ("seconds" in k or k == "timings" or (k.endswith("_s") and k not in _KEEP))}
    if isinstance(data, list):
        return [without_timings(v) for v in data]
    return data


def to_markdown(report: ExperimentReport) -> str:
    cfg = report.config
    table = phase_table(report)
    cols = table["columns"]

    def cell(v: Any) -> str:
        if v is None:
            return "-"
        return v if isinstance(v, str) else f"{v:.2f}"

    lines = [f"# {cfg.name}", "", cfg.description, "",
             "## Average time (s) of each phase (the layout of the paper's Tables I and II)", "",
             "| phase | " + " | ".join(a.replace("_", " ") for a in cols) + " |",
             "|---|" + "---|" * len(cols),
             "| grasps | " + " | ".join(c["grasps"] for c in cols.values()) + " |"]
    dl = table["demonstration_length_s"]
    rows = [("object segmentation (mean per object)", "segmentation_s"),
            ("object recognition (mean per object)", "recognition_s"),
            ("task demonstration, 1 run: physics replay + action recognition (the run lasts "
             f"{cell(dl)} s; synthesising it, the human's share, took "
             f"{cell(table['demonstration_synthesis_s'])} s)", "demonstration_run_s"),
            ("grasp map computation (moved objects)", "grasp_maps_s"),
            ("manipulation planning", "planning_s")]
    for title, key in rows:
        lines.append(f"| {title} | " + " | ".join(cell(c[key]) for c in cols.values()) + " |")
    paper = table.get("paper")
    if paper is not None:
        pcols = paper["columns"]
        lines += ["", f"The paper's Table {paper['table']} for comparison (seconds as printed, on "
                  f"the paper's {paper['machine']}):", "",
                  "| phase | " + " | ".join(a.replace("_", " ") for a in cols) + " |",
                  "|---|" + "---|" * len(cols)]
        for title, key in rows:
            lines.append(f"| {title.split(':')[0].split(' (')[0]} | "
                         + " | ".join(cell(pcols.get(a, {}).get(key)) for a in cols) + " |")
    lines += ["", "| approach | plan | message |", "|---|---|---|"]
    for a, c in cols.items():
        lines.append(f"| {a.replace('_', ' ')} | {c['plan_status'] or '-'} | "
                     f"{c['plan_message'] or ''} |")
    if table["total_s"] is not None:
        lines += ["", "Part-based pipeline, everything but the human's demonstrating (perception, "
                  "replay and action recognition, TPG, grasp maps, planning): "
                  f"{table['total_s']:.2f} s."]
    lines += ["", "## Objects", "",
              "| scene | object | class | parts | tags | segmentation s | recognition s |",
              "|---|---|---|---|---|---|---|"]
    for o in report.objects.values():
        s = o.summary()
        lines.append(f"| {s['environment']} | {s['name']} | {s['class']} | {s['parts']} | "
                     f"{', '.join(t or '-' for t in s['tags'])} | "
                     f"{s['seconds']['segmentation']:.2f} | {s['seconds']['recognition']:.2f} |")
    if report.tpg is not None:
        edges = ", ".join(f"({a}, {b})" for a, b in sorted(report.tpg.named_edges()))
        lines += ["", f"Learned task precedence graph: {{{edges}}}."]
    gm = report.stages.get("grasp_maps", {}).get("approaches", {})
    if gm:
        lines += ["", "## Grasps on the demonstrated parts", "",
                  "| approach | object | grasps | on demonstrated parts | seconds |",
                  "|---|---|---|---|---|"]
        for a, g in gm.items():
            for name, o in g["objects"].items():
                on = ", ".join(f"{t}: {n}" for t, n in o["on_demonstrated_parts"].items())
                lines.append(f"| {a.replace('_', ' ')} | {name} | {o['total']} | {on} | "
                             f"{o['seconds']:.2f} |")
    lines += ["", "## Stages", "", "| stage | status | seconds | CPU seconds (all approaches) |",
              "|---|---|---|---|"]
    for name, st in report.stages.items():
        secs = f"{st['seconds']:.2f}" if "seconds" in st else "-"
        cpu = f"{st['cpu_seconds']:.2f}" if "cpu_seconds" in st else "-"
        reason = f": {st['reason']}" if st.get("reason") else ""
        lines.append(f"| {name} | {st['status']}{reason} | {secs} | {cpu} |")
    return "\n".join(lines) + "\n"
