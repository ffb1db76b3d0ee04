"""The ``partgrasp`` command.

Subcommands grow with the package::

    partgrasp mesh info FILE [--json OUT]
    partgrasp mesh repair FILE -o OUT [--merge-vertices] [--drop-degenerate] ...
    partgrasp mesh simplify FILE -o OUT (--vertices N | --ratio R)
    partgrasp segment FILE [--png OUT.png] [--json OUT.json]
    partgrasp bench segmentation --data DIR [--methods ...] [--json OUT] [--markdown OUT]
    partgrasp plan SCENE.toml TPG.json [--json OUT] [--png OUT.png] [--frames DIR]
    partgrasp graspmap FILE --parts handle,leg --per-part 20 [--png OUT.png] [--baseline N]
    partgrasp objects
    partgrasp demo [--out DIR]
    partgrasp demo record -o FILE.pgrec --duration S (--glove PORT --tracker PORT | --emulate)
    partgrasp demo calibrate -o CAL.json (--glove PORT | --emulate)
    partgrasp learn DEMO... -o TPG.json [--png TPG.png]

FILE is a mesh file (OFF, OBJ, PLY, STL, GLB, glTF) or a built-in object, ``builtin:NAME``
optionally with a seed, ``builtin:table?seed=3``. Errors are reported in one line naming the
file and element, with exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp import __version__
from partgrasp._io import atomic_write_json
from partgrasp.errors import InvalidInputError, PartgraspError
from partgrasp.mesh import Mesh, load_mesh, repair, simplify, validate

__all__ = ["main", "open_mesh"]


def open_mesh(spec: str) -> Mesh:
    """Open a mesh file, or a built-in object given as ``builtin:NAME[?seed=N]``."""
    if spec.startswith("builtin:"):
        from partgrasp.objects import builtin_from_spec

        obj = builtin_from_spec(spec)
        return Mesh(obj.vertices, obj.faces, source=spec)
    return load_mesh(spec)


def _print_report(report: Any) -> None:
    lo, hi = report.bbox_min, report.bbox_max
    print(f"file          {report.source}")
    print(f"vertices      {report.n_vertices}")
    print(f"faces         {report.n_faces}")
    print(f"edges         {report.n_edges}")
    print(f"components    {report.n_components}")
    print(f"watertight    {'yes' if report.watertight else 'no'}"
          f" ({report.n_boundary_edges} boundary edges, {report.n_boundary_loops} loops)")
    print(f"manifold      {'yes' if report.manifold else 'no'}")
    print(f"oriented      {'yes' if report.oriented else 'no'}")
    print(f"genus         {report.genus if report.genus >= 0 else 'undefined'}")
    print(f"euler char.   {report.euler_characteristic}")
    print(f"area          {report.area:.6g}")
    print(f"volume        {report.volume:.6g}")
    print(f"bbox          [{lo[0]:.4g}, {lo[1]:.4g}, {lo[2]:.4g}] .. "
          f"[{hi[0]:.4g}, {hi[1]:.4g}, {hi[2]:.4g}]")
    if report.problems:
        print("problems")
        for line in report.summary().splitlines():
            print(f"  {line}")
    else:
        print("problems      none")


def _cmd_mesh_info(args: argparse.Namespace) -> int:
    mesh = open_mesh(args.file)
    report = validate(mesh)
    _print_report(report)
    if args.json:
        atomic_write_json(args.json, report.to_dict())
    return 0 if report.ok or not args.strict else 1


def _repair_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    return {
        "merge_vertices": args.merge_vertices,
        "merge_tolerance": args.merge_tolerance,
        "drop_degenerate": args.drop_degenerate,
        "drop_duplicate": args.drop_duplicate,
        "orient": args.orient,
        "keep_largest_component": args.keep_largest,
    }


def _cmd_mesh_repair(args: argparse.Namespace) -> int:
    mesh = open_mesh(args.file)
    fixed, rep = repair(mesh, **_repair_kwargs(args))
    for action in rep.actions or ("nothing to change with the repairs selected",):
        print(f"repair: {action}")
    report = validate(fixed)
    if report.problems:
        print("remaining problems:")
        for line in report.summary().splitlines():
            print(f"  {line}")
    fixed.save(args.output)
    print(f"wrote {args.output} ({fixed.n_vertices} vertices, {fixed.n_faces} faces)")
    return 0


def _cmd_mesh_simplify(args: argparse.Namespace) -> int:
    mesh = open_mesh(args.file)
    result = simplify(mesh, vertices=args.vertices, ratio=args.ratio, policy=args.policy)
    out = result.mesh
    after = validate(out)
    out.save(args.output)
    print(f"simplified {mesh.n_vertices} -> {out.n_vertices} vertices "
          f"({result.collapsed_edges} collapses, {result.seconds * 1e3:.1f} ms); "
          f"genus {after.genus}, watertight {'yes' if after.watertight else 'no'}")
    if not result.reached_target:
        print("note: topology preservation stopped the collapse above the target")
    print(f"wrote {args.output}")
    return 0


def _cmd_segment(args: argparse.Namespace) -> int:
    from partgrasp.segmentation import segment
    from partgrasp.viz import render_segmentation

    mesh = open_mesh(args.file)
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - t0:6.2f} s] {msg}", file=sys.stderr, flush=True)

    options = {} if args.geodesic is None else {"geodesic": args.geodesic}
    seg = segment(mesh, levels=args.levels, n_bases=args.bases,
                  analysis_vertices=args.analysis_vertices, min_part_area=args.min_part_area,
                  seed=args.seed, progress=progress, **options)
    print(f"{mesh.source}: {seg.n_parts} parts, {seg.cycle_rank} loop(s), "
          f"{seg.reeb.n_nodes} Reeb nodes at {seg.reeb.levels} levels, "
          f"{seg.timings['total']:.2f} s")
    print("part  area%   mu range      elongation  neighbours")
    adj = seg.adjacency()
    for p in seg.parts:
        nbrs = ", ".join(f"{j}" + (f"x{adj[p.id, j]}" if adj[p.id, j] > 1 else "")
                         for j in np.flatnonzero(adj[p.id]))
        print(f"{p.id:4d}  {100 * p.relative_area:5.1f}  [{p.mu_range[0]:.2f}, {p.mu_range[1]:.2f}]"
              f"  {p.elongation:10.2f}  {nbrs}")
    stages = ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in seg.timings.items() if k != "total")
    print(f"stages: {stages}")
    if args.json:
        atomic_write_json(args.json, seg.to_dict())
        print(f"wrote {args.json}")
    if args.png:
        render_segmentation(args.png, seg)
        print(f"wrote {args.png}")
    return 0


def _cmd_recognize(args: argparse.Namespace) -> int:
    from partgrasp.ontology import load_ontology
    from partgrasp.recognition import _exemplars_option, recognize
    from partgrasp.segmentation import segment
    from partgrasp.viz import render_segmentation

    mesh = open_mesh(args.file)
    seg = segment(mesh, seed=args.seed)
    onto = load_ontology(*args.ontology)
    exemplars = _exemplars_option(args.exemplars)
    override: dict[str, Any] = {}
    if args.force_class:
        override["class"] = args.force_class
    if args.assign:
        parts: dict[str, int] = {}
        for item in args.assign.split(","):
            pid, _, part = item.partition("=")
            if not part.strip().isdigit():
                raise InvalidInputError(f"--assign: expected PROTOTYPE_PART=OBJECT_PART, got {item!r}")
            parts[pid.strip()] = int(part)
        override["parts"] = parts
    rec = recognize(seg, onto, alpha=args.alpha, exemplars=exemplars, override=override)
    print(f"{mesh.source}: {rec.object_class} ({seg.n_parts} parts; recognition "
          f"{rec.seconds * 1e3:.0f} ms, segmentation {seg.timings['total']:.2f} s)")
    print("ranking:")
    for c in rec.ranking[: args.top]:
        print(f"  {c.name:10s} score {c.score:7.3f}  structural {c.distance:5.1f}  "
              f"geometric {c.geometric:6.3f}  via {c.via}")
    print("parts:")
    for a in rec.parts:
        how = " (inherited from a neighbour)" if a.inherited else ""
        print(f"  {a.part:3d}  {a.tag or '-':12s} equivalence {a.equivalence or '-':10s} "
              f"prototype {a.prototype_part or '-'}{how}")
    if rec.missing:
        print(f"prototype parts with no counterpart in the object: {', '.join(rec.missing)}")
    if rec.override:
        print(f"override applied: {rec.override}")
    if args.json:
        atomic_write_json(args.json, rec.to_dict())
        print(f"wrote {args.json}")
    if args.png:
        tags = [f"{a.tag or '?'}" + (f" ({a.prototype_part})" if a.prototype_part else "")
                for a in rec.parts]
        render_segmentation(args.png, seg, tags=tags)
        print(f"wrote {args.png}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from partgrasp.experiments import BUILTIN_CONFIGS, builtin_config, load_config
    from partgrasp.experiments.runner import run_experiment

    cfg = (builtin_config(args.config, args.data) if args.config in BUILTIN_CONFIGS
           else load_config(args.config, args.data))
    t0 = time.perf_counter()

    def progress(msg: str) -> None:
        if not args.quiet:
            print(f"[{time.perf_counter() - t0:6.2f} s] {msg}", file=sys.stderr, flush=True)

    out = Path(args.out or f"partgrasp-{cfg.name}")
    report = run_experiment(cfg, out, progress, pictures=not args.no_pictures,
                            baseline=not args.no_baseline)
    for name, st in report.stages.items():
        secs = f"{st['seconds']:.2f} s" if "seconds" in st else ""
        print(f"{name:14s} {st['status']:8s} {secs} {st.get('reason') or ''}".rstrip())
    print(f"report: {out / 'report.md'} (machine-readable: {out / 'report.json'})")
    return 0


def _cmd_objects(args: argparse.Namespace) -> int:
    from partgrasp.objects import available_objects, make_object

    for name in available_objects():
        obj = make_object(name)
        tags = ", ".join(sorted(set(obj.part_tags)))
        print(f"{name:10s} {obj.object_class:10s} {len(obj.vertices):6d} vertices  parts: {tags}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    """The main job on the embedded default; grows with the pipeline."""
    from partgrasp.objects import make_object
    from partgrasp.viz import part_colors, render_views

    out = Path(args.out)
    t0 = time.perf_counter()
    record: dict[str, Any] = {"version": __version__, "object": args.object, "stages": {}}

    def stage(name: str, t_start: float) -> None:
        dt = time.perf_counter() - t_start
        record["stages"][name] = {"seconds": dt}
        print(f"[{time.perf_counter() - t0:6.2f} s] {name} ({dt * 1e3:.0f} ms)", flush=True)

    t = time.perf_counter()
    obj = make_object(args.object, seed=args.seed)
    mesh = Mesh(obj.vertices, obj.faces, source=f"builtin:{args.object}")
    stage("build object", t)

    t = time.perf_counter()
    report = validate(mesh)
    report.raise_if_invalid()
    record["input"] = report.to_dict()
    stage("validate", t)

    t = time.perf_counter()
    target = max(4, int(mesh.n_vertices * args.ratio))
    result = simplify(mesh, vertices=target)
    small = result.mesh
    after = validate(small)
    record["simplified"] = after.to_dict()
    record["simplified"]["collapse_seconds"] = result.seconds
    stage(f"simplify to {small.n_vertices} vertices", t)
    if after.genus != report.genus or not after.watertight:
        raise PartgraspError("demo: decimation changed the topology; this is a bug")

    t = time.perf_counter()
    unit, X_NO = small.normalized()
    record["normalisation"] = {"scale": X_NO.scale, "translation": X_NO.translation.tolist()}
    stage("normalise", t)

    from partgrasp.segmentation import segment
    from partgrasp.viz import render_segmentation

    t = time.perf_counter()
    seg = segment(mesh)
    record["segmentation"] = {k: v for k, v in seg.to_dict().items()
                              if k not in ("face_labels", "vertex_labels")}
    stage(f"segment into {seg.n_parts} parts ({seg.cycle_rank} loop(s))", t)

    t = time.perf_counter()
    small.save(out / f"{args.object}_simplified.ply")
    # The object's ground-truth parts beside the decimated mesh, then the segmentation picture.
    render_views(
        out / f"{args.object}.png",
        [
            (mesh, part_colors(obj.face_parts), f"{args.object}: {mesh.n_vertices} vertices, parts"),
            (small, None, f"decimated: {small.n_vertices} vertices, genus {after.genus}"),
        ],
        title=f"partgrasp {__version__} demo",
    )
    render_segmentation(out / f"{args.object}_segmentation.png", seg)
    stage("write mesh and pictures", t)
    record["total_seconds"] = time.perf_counter() - t0
    atomic_write_json(out / "report.json", record)
    print(f"genus {report.genus} -> {after.genus}, watertight: {after.watertight}")
    print(f"report: {out / 'report.json'}, pictures: {out / (args.object + '.png')}, "
          f"{out / (args.object + '_segmentation.png')}")
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="partgrasp", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"partgrasp {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    mesh = sub.add_parser("mesh", help="mesh layer: info, repair, simplify")
    msub = mesh.add_subparsers(dest="mesh_command", required=True)

    info = msub.add_parser("info", help="counts, topology and problems of a mesh")
    info.add_argument("file")
    info.add_argument("--json", help="also write the report as JSON to this path")
    info.add_argument("--strict", action="store_true", help="exit 1 when the mesh has errors")
    info.set_defaults(func=_cmd_mesh_info)

    def add_repair_flags(sp: argparse.ArgumentParser) -> None:
        sp.add_argument("--merge-vertices", action="store_true")
        sp.add_argument("--merge-tolerance", type=float, default=1e-7,
                        help="relative to the bounding-box diagonal (default 1e-7)")
        sp.add_argument("--drop-degenerate", action="store_true")
        sp.add_argument("--drop-duplicate", action="store_true")
        sp.add_argument("--orient", action="store_true")
        sp.add_argument("--keep-largest", action="store_true",
                        help="keep only the largest connected component")

    rep = msub.add_parser("repair", help="apply explicit repairs and write the result")
    rep.add_argument("file")
    rep.add_argument("-o", "--output", required=True)
    add_repair_flags(rep)
    rep.set_defaults(func=_cmd_mesh_repair)

    simp = msub.add_parser("simplify", help="quadric edge-collapse decimation")
    simp.add_argument("file")
    simp.add_argument("-o", "--output", required=True)
    target = simp.add_mutually_exclusive_group(required=True)
    target.add_argument("--vertices", type=int)
    target.add_argument("--ratio", type=float)
    simp.add_argument("--policy", choices=("garland_heckbert", "lindstrom_turk"),
                      default="garland_heckbert")
    simp.set_defaults(func=_cmd_mesh_simplify)

    seg = sub.add_parser("segment", help="Reeb-graph part segmentation (paper §III)")
    seg.add_argument("file")
    seg.add_argument("--png", help="write the segmentation picture (two views + part graph)")
    seg.add_argument("--json", help="write parts, part graph, labels and timings as JSON")
    seg.add_argument("--levels", type=int, default=24, help="quantisation levels of μ")
    seg.add_argument("--bases", type=int, default=32, help="base vertices of μ")
    seg.add_argument("--analysis-vertices", type=int, default=30000,
                     help="decimate larger meshes to this size for μ (0: never)")
    seg.add_argument("--geodesic", choices=("fast_marching", "fast_marching_idt", "heat",
                                            "dijkstra"),
                     default=None, help="geodesic method of μ (default: segment's own)")
    seg.add_argument("--min-part-area", type=float, default=0.01)
    seg.add_argument("--seed", type=int, default=0)
    seg.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    seg.set_defaults(func=_cmd_segment)

    rec = sub.add_parser("recognize", help="class and part tags by graph matching (paper §III-A)")
    rec.add_argument("file", help="mesh file or builtin:NAME[?seed=N]")
    rec.add_argument("--ontology", action="append", default=[],
                     help="extra ontology file or folder (repeatable); same-named classes replace "
                     "the shipped ones")
    rec.add_argument("--exemplars", default="builtin",
                     help="builtin (partgrasp's procedural objects, default), none, or a file "
                     "written by ExemplarSet.save")
    rec.add_argument("--alpha", type=float, default=0.5, help="geometric weight (default 0.5)")
    rec.add_argument("--class", dest="force_class", help="override: force this class")
    rec.add_argument("--assign", help="override: PROTOTYPE_PART=OBJECT_PART[,...], e.g. arm1=4")
    rec.add_argument("--top", type=int, default=5, help="classes of the ranking to print")
    rec.add_argument("--seed", type=int, default=0, help="segmentation seed")
    rec.add_argument("--png", help="write the annotated segmentation picture")
    rec.add_argument("--json", help="write the result as JSON")
    rec.set_defaults(func=_cmd_recognize)

    run = sub.add_parser("run", help="run an experiment config end to end (paper §V)")
    run.add_argument("config", help="a config file, or experiment1, experiment1_obstacles, "
                                       "experiment2, experiment1_shrec, experiment2_shrec "
                                       "(the *_shrec ones need --data)")
    run.add_argument("--out", help="report folder (default partgrasp-<name>)")
    run.add_argument("--data", help="the folder a config's {data} mesh paths name (a folder laid "
                                    "out like SHREC'07's, for the *_shrec configs)")
    run.add_argument("--no-pictures", action="store_true", help="skip the pictures")
    run.add_argument("--no-baseline", action="store_true",
                     help="skip the OpenRAVE-style baseline columns (grasp maps and plans)")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    run.set_defaults(func=_cmd_run)

    bench = sub.add_parser("bench", help="quality benchmarks on a folder laid out like SHREC'07")
    bsub = bench.add_subparsers(dest="bench_command", required=True)
    from partgrasp.benchmarks.segmentation import add_cli as add_segmentation_bench

    add_segmentation_bench(bsub)
    from partgrasp.benchmarks.recognition import add_cli as add_recognition_bench

    add_recognition_bench(bsub)

    from partgrasp.task import add_cli as add_learn_cli

    add_learn_cli(sub)

    from partgrasp.planner.cli import add_cli as add_plan_cli

    add_plan_cli(sub)

    from partgrasp.graspmap import add_cli as add_graspmap

    add_graspmap(sub)

    objs = sub.add_parser("objects", help="list the built-in procedural objects")
    objs.set_defaults(func=_cmd_objects)

    demo = sub.add_parser("demo", help="run the main job on the embedded default object")
    demo.add_argument("--out", default="partgrasp-demo", help="report folder")
    demo.add_argument("--object", default="cup")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--ratio", type=float, default=0.4, help="decimation ratio")
    demo.set_defaults(func=_cmd_demo)
    # `partgrasp demo` alone still runs the main job; subcommands override `func`.
    dsub = demo.add_subparsers(dest="demo_command", required=False,
                               metavar="{record,calibrate,synthesize,replay}")
    from partgrasp.demo.calibration import add_cli as add_calibrate_cli
    from partgrasp.demo.physics_cli import add_cli as add_physics_cli
    from partgrasp.demo.recording import add_cli as add_record_cli

    add_record_cli(dsub)
    add_calibrate_cli(dsub)
    add_physics_cli(dsub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``partgrasp`` command; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (PartgraspError, FileNotFoundError, ValueError) as exc:
        print(f"partgrasp: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
