"""Recognition accuracy on a folder laid out like SHREC'07 (paper §III-A, Table of §V-A).

Every model ``off/<id>.off`` is segmented (default settings) and recognised in the ways below:

``prototype``
    Against the ontology's predefined prototypes only. Nothing is fitted to the benchmark's models:
    the prototypes' attributes come from the classes' anatomy and partgrasp's procedural objects
    (see the ontology files' headers). This is the paper's setting.
``exemplar``
    Against the prototypes plus the *other* models of the folder as exemplars (leave one out): a
    model is never scored with exemplars built from itself, so the figure is an estimate on
    unseen models. The exemplars are fitted data (the folder's own models). Fused channels: the
    graph match, the μ histogram and D2 (:data:`V1_CHANNELS`, the first session's row, kept for
    comparison).
``exemplar_all``
    The same with every channel (graph match and every descriptor of
    :mod:`partgrasp.descriptors` and :func:`partgrasp.recognition.intrinsic_descriptors`) at
    equal weight after median scaling: no weight or choice is fitted to any data.
``exemplar_nested``
    The same, but fusing only the channels :func:`partgrasp.recognition.select_channels`
    chooses by leave-one-out *among the other models* (nested cross-validation: the scored model
    takes no part in the choice made for it). The choice is recorded per model.
``exemplar_all_axial``, ``exemplar_nested_axial``
    The last two rows with the axial descriptors of surfaces of revolution added to the
    channels (``axial``, ``axial_profile``: :func:`partgrasp.descriptors.axial_descriptors`,
    session 4). The rows above keep the session-3 channel set (:data:`SESSION3_CHANNELS`), so
    the figures stay comparable across sessions.
``exemplar_kernel_all_axial``, ``exemplar_kernel_nested_axial``
    The same two channel sets (every channel; the nested choice of ``exemplar_nested_axial``),
    but classified by kernel ridge regression over the fused distances to the other models
    (:func:`partgrasp.recognition.fit_kernel_classifier`, session 5) instead of the nearest
    neighbour: the kernel width and ridge term are chosen per scored model by leave-one-out over
    the other models only, so the scored model takes no part in any choice or fit made for it.

Accuracy is reported per class and overall, with the confusion matrix, for all 20 classes and
for the 15 everyday classes (armadillo, bust, mech, bearing and spring removed from both the
models and the candidate classes). The class of a model comes from its id (ids 20k+1 … 20k+20
belong to the k-th SHREC'07 class).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import sys
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp.benchmarks.segmentation import CLASSES, _id_key, class_of, parse_ids
from partgrasp.errors import PartgraspError

__all__ = ["EVERYDAY_CLASSES", "add_cli", "run_recognition_benchmark", "to_markdown"]

EVERYDAY_CLASSES: tuple[str, ...] = tuple(
    c for c in CLASSES if c not in ("armadillo", "bust", "mech", "bearing", "spring"))


MODES: tuple[str, ...] = ("prototype", "exemplar", "exemplar_all", "exemplar_nested",
                          "exemplar_all_axial", "exemplar_nested_axial",
                          "exemplar_kernel_all_axial", "exemplar_kernel_nested_axial")
"""Benchmark rows: prototypes only; exemplars fused with the first session's channels
(:data:`V1_CHANNELS`); with every session-3 channel at equal weight; with channels chosen by
nested leave-one-out; those two again with the axial channels added; and the last two channel
sets classified by kernel ridge regression (hyperparameters chosen in the fold)."""

V1_CHANNELS: tuple[str, ...] = ("graph", "mu_hist", "d2")

SESSION3_CHANNELS: tuple[str, ...] = (
    "graph", "mu_hist", "d2", "g2", "g2_area", "ecc_hist", "shape_dna", "hks_hist", "gps_d2",
    "scalars", "sdf_hist")
"""The channels of the ``exemplar_all`` and ``exemplar_nested`` rows (fixed in session 3)."""

AXIAL_CHANNELS: tuple[str, ...] = ("axial", "axial_profile")
"""Added to :data:`SESSION3_CHANNELS` in the ``*_axial`` rows."""

_CACHE_VERSION = 3  # bump when PartGraph's content changes (2: shape descriptors, 3: intrinsic)
# Version-3 entries written before the axial descriptors existed are completed in place
# (_add_missing_descriptors): they depend on the mesh alone, so nothing else is recomputed.


def _sha1(path: Path) -> str:
    return hashlib.sha1(path.read_bytes()).hexdigest()


def _add_missing_descriptors(graph: Any, mesh_path: Path) -> Any:
    """The cached graph with the intrinsic descriptors it lacks computed from its mesh (the
    axial ones for caches of session 3), or the graph itself when it has them all."""
    from partgrasp.descriptors import DESCRIPTOR_NAMES
    from partgrasp.recognition import PartGraph, intrinsic_descriptors_of

    missing = [n for n in DESCRIPTOR_NAMES if n not in graph.descriptors]
    if not missing:
        return graph
    import partgrasp

    desc = dict(graph.descriptors)
    desc.update(intrinsic_descriptors_of(partgrasp.load_mesh(mesh_path), missing))
    return PartGraph(graph.adjacency, graph.attributes, graph.cycle_rank, graph.label, desc)


def _part_graphs(data_dir: Path, ids: Sequence[str], cache: Path | None, progress: bool):
    import partgrasp
    from partgrasp.recognition import PartGraph, part_graph

    graphs, seg_seconds = {}, {}
    for k, model_id in enumerate(ids):
        off = data_dir / "off" / f"{model_id}.off"
        digest = _sha1(off)
        cached = cache / f"{model_id}.json" if cache else None
        if cached and cached.is_file():
            d = json.loads(cached.read_text())
            if d.get("sha1") == digest and d.get("cache_version") == _CACHE_VERSION:
                g = PartGraph.from_dict(d["graph"], str(cached))
                graphs[model_id] = _add_missing_descriptors(g, off)
                seg_seconds[model_id] = d["seconds"]
                if graphs[model_id] is not g:
                    from partgrasp._io import atomic_write_json

                    atomic_write_json(cached, {**d, "graph": graphs[model_id].to_dict()})
                continue
        t = time.perf_counter()
        g = part_graph(partgrasp.segment(partgrasp.load_mesh(off)))
        seg_seconds[model_id] = time.perf_counter() - t
        graphs[model_id] = PartGraph(g.adjacency, g.attributes, g.cycle_rank, model_id,
                                     g.descriptors)
        if cached:
            from partgrasp._io import atomic_write_json

            atomic_write_json(cached, {"sha1": digest, "cache_version": _CACHE_VERSION,
                                       "seconds": seg_seconds[model_id],
                                       "graph": graphs[model_id].to_dict()})
        if progress:
            print(f"[{k + 1}/{len(ids)}] segmented {model_id} ({graphs[model_id].n_parts} parts, "
                  f"{seg_seconds[model_id]:.2f} s)", file=sys.stderr, flush=True)
    return graphs, seg_seconds


def _accuracy(truth: Mapping[str, str], pred: Mapping[str, str], classes: Sequence[str]):
    ids = [i for i in truth if truth[i] in classes]
    per_class = {}
    for c in classes:
        mine = [i for i in ids if truth[i] == c]
        if mine:
            per_class[c] = sum(pred[i] == c for i in mine) / len(mine)
    confusion = {c: {d: 0 for d in classes} for c in classes if c in per_class}
    for i in ids:
        confusion[truth[i]][pred[i]] += 1
    overall = sum(pred[i] == truth[i] for i in ids) / len(ids) if ids else float("nan")
    return {"overall": overall, "n_models": len(ids), "per_class": per_class,
            "confusion": confusion}


def run_recognition_benchmark(data_dir: str | Path, *, ids: Sequence[int | str] | None = None,
                              alpha: float = 0.5, cache: str | Path | None = None,
                              progress: bool = True,
                              save_exemplars: str | Path | None = None) -> dict[str, Any]:
    """Segment, recognise and score every model of ``data_dir`` (see the module docstring).

    Parameters
    ----------
    data_dir : path
        Folder with ``off/<id>.off``.
    ids : sequence, optional
        Only these models.
    alpha : float
        Weight of the geometric term in the match (:func:`partgrasp.recognize`).
    cache : path, optional
        Folder for segmented part graphs, reused when the mesh's SHA-1 matches.
    progress : bool
        Progress on stderr.
    save_exemplars : path, optional
        Write every model as an exemplar set (:class:`partgrasp.recognition.ExemplarSet`) with
        the channels :func:`partgrasp.recognition.select_channels` picks on all of them.

    Returns
    -------
    dict
        JSON-able: settings, per-model predictions and timings, and the accuracy tables
        (``results[mode][subset]`` for mode in :data:`MODES` and subset all / everyday), the
        channels the nested choice picked for each model, and timings.
    """
    from partgrasp.ontology import default_ontology
    data_dir = Path(data_dir)
    if not (data_dir / "off").is_dir():
        raise FileNotFoundError(f"{data_dir}: no off/ subfolder (expected off/<id>.off)")
    if ids is None:
        wanted = sorted((p.stem for p in (data_dir / "off").glob("*.off")), key=_id_key)
    else:
        wanted = [str(i) for i in ids]
        for i in wanted:
            if not (data_dir / "off" / f"{i}.off").is_file():
                raise FileNotFoundError(f"{data_dir / 'off' / f'{i}.off'}: no such model")
    wanted = [i for i in wanted if class_of(i) in CLASSES]
    if not wanted:
        raise FileNotFoundError(f"{data_dir}: no SHREC'07 models (ids 1-400) in off/")
    cache_dir = Path(cache) if cache else None
    if cache_dir:
        cache_dir.mkdir(parents=True, exist_ok=True)
    graphs, seg_seconds = _part_graphs(data_dir, wanted, cache_dir, progress)
    onto = default_ontology()
    truth = {i: class_of(i) for i in wanted}

    from partgrasp.recognition import (
        GRAPH_CHANNEL,
        ExemplarSet,
        _scores_from_decision,
        _scores_from_rows,
        channel_distances,
        fit_kernel_classifier,
        match_part_graphs,
        recognize,
        select_channels,
    )

    everyday = onto.subset(EVERYDAY_CLASSES)
    everything = ExemplarSet(tuple(graphs[i] for i in wanted), tuple(truth[i] for i in wanted))
    have = [GRAPH_CHANNEL, *graphs[wanted[0]].descriptors]
    channels = [c for c in SESSION3_CHANNELS if c in have]
    channels_axial = channels + [c for c in AXIAL_CHANNELS if c in have]
    if progress:
        print(f"pairwise distances over {len(channels_axial)} channels ...", file=sys.stderr,
              flush=True)
    dist = channel_distances(everything, channels_axial, alpha=alpha)
    results: dict[str, dict[str, Any]] = {m: {} for m in MODES}
    predictions: dict[str, dict[str, dict[str, str]]] = {
        m: {"all": {}, "everyday": {}} for m in results}
    chosen: dict[str, dict[str, list[str]]] = {"all": {}, "everyday": {}}
    chosen_axial: dict[str, dict[str, list[str]]] = {"all": {}, "everyday": {}}
    kernel_hyper: dict[str, dict[str, dict[str, list[float]]]] = {
        m: {"all": {}, "everyday": {}} for m in ("exemplar_kernel_all_axial",
                                                 "exemplar_kernel_nested_axial")}
    recog_seconds, recog_ex_seconds = {}, {}

    def kernel_class(k: int, members: Sequence[int], names: Sequence[str],
                     proto_match: Mapping[str, Any], mode: str, subset: str) -> str:
        # What recognize(graphs[i], ontology, exemplars=<members with the classifier fitted on
        # them>) returns, from the distances computed once (a test checks the two agree).
        kc = fit_kernel_classifier(dist, [truth[m] for m in wanted], members, names)
        kernel_hyper[mode][subset][wanted[k]] = [kc.gamma, kc.lam, kc.loo_accuracy]
        table = np.array([[0.5 * (dist[n][k, j] + dist[n][j, k]) for n in names]
                          for j in members])
        best = _scores_from_decision(kc, kc.decision(table), proto_match)
        return min(best, key=lambda c: (best[c][0], c))

    def fused_class(k: int, members: Sequence[int], names: Sequence[str],
                    proto_match: Mapping[str, Any]) -> str:
        # What recognize(graphs[i], ontology, exemplars=<members>, channels=names) returns,
        # from the distances computed once above instead of matching the graphs again (a test
        # checks the two agree).
        rows = [(truth[wanted[j]], wanted[j], [dist[n][k, j] for n in names]) for j in members]
        best = _scores_from_rows(list(names), rows, proto_match)
        return min(best, key=lambda c: (best[c][0], c))

    for k, i in enumerate(wanted):
        # Leave one out: model i is never its own exemplar, and the nested choice of channels
        # sees only the other models (select_channels' own leave-one-out runs among them).
        others = everything.without(i)
        for subset, ontology in (("all", onto), ("everyday", everyday)):
            if truth[i] not in ontology:
                continue
            t = time.perf_counter()
            predictions["prototype"][subset][i] = recognize(
                graphs[i], ontology, alpha=alpha, exemplars=None).object_class
            if subset == "all":
                recog_seconds[i] = time.perf_counter() - t
                t = time.perf_counter()
                recognize(graphs[i], ontology, alpha=alpha, exemplars=others, channels=channels)
                recog_ex_seconds[i] = time.perf_counter() - t
            proto_match = {n: match_part_graphs(graphs[i], p, alpha) for n, p in ontology.items()}
            members = [j for j, m in enumerate(wanted) if m != i and truth[m] in ontology]
            predictions["exemplar"][subset][i] = fused_class(k, members, V1_CHANNELS, proto_match)
            predictions["exemplar_all"][subset][i] = fused_class(k, members, channels, proto_match)
            pick, _ = select_channels(dist, [truth[m] for m in wanted], members, channels)
            chosen[subset][i] = list(pick)
            predictions["exemplar_nested"][subset][i] = fused_class(k, members, pick, proto_match)
            predictions["exemplar_all_axial"][subset][i] = fused_class(
                k, members, channels_axial, proto_match)
            pick, _ = select_channels(dist, [truth[m] for m in wanted], members, channels_axial)
            chosen_axial[subset][i] = list(pick)
            predictions["exemplar_nested_axial"][subset][i] = fused_class(
                k, members, pick, proto_match)
            predictions["exemplar_kernel_nested_axial"][subset][i] = kernel_class(
                k, members, pick, proto_match, "exemplar_kernel_nested_axial", subset)
            predictions["exemplar_kernel_all_axial"][subset][i] = kernel_class(
                k, members, channels_axial, proto_match, "exemplar_kernel_all_axial", subset)
        if progress:
            print(f"[{k + 1}/{len(wanted)}] recognised {i} (truth {truth[i]}): "
                  + ", ".join(f"{m} {predictions[m]['all'][i]}" for m in MODES),
                  file=sys.stderr, flush=True)
    for subset, classes in (("all", CLASSES), ("everyday", EVERYDAY_CLASSES)):
        for mode in results:
            results[mode][subset] = _accuracy(
                {i: truth[i] for i in predictions[mode][subset]}, predictions[mode][subset],
                classes)
    if save_exemplars:
        pick, _ = select_channels(dist, [truth[m] for m in wanted], None, channels_axial)
        kc = fit_kernel_classifier(dist, [truth[m] for m in wanted], None, pick)
        ExemplarSet(everything.graphs, everything.classes, pick, kc).save(save_exemplars)
    choices = {s: Counter(" + ".join(c) for c in chosen[s].values()).most_common()
               for s in chosen}
    choices_axial = {s: Counter(" + ".join(c) for c in chosen_axial[s].values()).most_common()
                     for s in chosen_axial}
    return {
        "benchmark": "recognition",
        "data": str(data_dir),
        "settings": {"alpha": alpha, "n_models": len(wanted), "channels": channels,
                     "channels_axial": channels_axial,
                     "v1_channels": list(V1_CHANNELS),
                     "prototype_fitting": "ontology files: anatomy + partgrasp's procedural "
                                          "objects; no benchmark model",
                     "exemplar_fitting": "leave one out: the other models of the folder",
                     "nested_fitting": "channels chosen per scored model by leave-one-out "
                                       "over the other models only (select_channels)",
                     "kernel_fitting": "kernel rows: kernel ridge regression fitted on the "
                                       "other models only, its kernel width and ridge term "
                                       "chosen by leave-one-out among them "
                                       "(fit_kernel_classifier); channels as in the *_axial "
                                       "rows",
                     "descriptor_fitting": "none: every descriptor's bins, tolerances and "
                                           "distances are fixed a priori (partgrasp.descriptors)"},
        "results": results,
        "predictions": predictions,
        "channels_chosen": chosen,
        "channel_choices": choices,
        "channels_chosen_axial": chosen_axial,
        "channel_choices_axial": choices_axial,
        "kernel_hyperparameters": kernel_hyper,
        "kernel_choices": {m: Counter(f"gamma {h[0]:g}, lambda {h[1]:g}"
                                      for h in v["all"].values()).most_common()
                           for m, v in kernel_hyper.items()},
        "timing": {
            "segmentation_median_s": statistics.median(seg_seconds.values()),
            "recognition_20_prototypes_median_s": statistics.median(recog_seconds.values()),
            "recognition_all_channels_99_exemplars_median_s":
                statistics.median(recog_ex_seconds.values()),
        },
    }


_MODE_TITLES = {"prototype": "prototype", "exemplar": "exemplar v1 (graph, mu, d2; LOO)",
                "exemplar_all": "exemplar, all channels (LOO)",
                "exemplar_nested": "exemplar, nested channel choice (LOO)",
                "exemplar_all_axial": "exemplar, all channels + axial (LOO)",
                "exemplar_nested_axial": "exemplar, nested choice + axial (LOO)",
                "exemplar_kernel_all_axial": "kernel ridge, all channels + axial (LOO)",
                "exemplar_kernel_nested_axial": "kernel ridge, nested choice + axial (LOO)"}


def to_markdown(result: Mapping[str, Any]) -> str:
    """Accuracy tables (per class, every mode, both subsets) and the confusion matrices."""
    res = result["results"]
    modes = [m for m in MODES if m in res]
    lines = [f"# Recognition on {result['data']} ({result['settings']['n_models']} models)", ""]
    lines.append("| class | " + " | ".join(_MODE_TITLES[m] for m in modes) + " |")
    lines.append("|---" * (len(modes) + 1) + "|")
    for c in CLASSES:
        if c in res["prototype"]["all"]["per_class"]:
            lines.append(f"| {c} | " + " | ".join(f"{res[m]['all']['per_class'][c]:.2f}"
                                                   for m in modes) + " |")
    for subset, name in (("all", "overall, 20 classes"), ("everyday", "overall, 15 everyday")):
        lines.append(f"| **{name}** | " + " | ".join(f"**{res[m][subset]['overall']:.3f}**"
                                                    for m in modes) + " |")
    t = result["timing"]
    lines += ["", f"Median segmentation {t['segmentation_median_s']:.2f} s; recognition against "
              f"20 prototypes {t['recognition_20_prototypes_median_s']:.3f} s (median)"
              + (f", with every channel against the other models "
                 f"{t['recognition_all_channels_99_exemplars_median_s']:.3f} s"
                 if "recognition_all_channels_99_exemplars_median_s" in t else "") + ".", ""]
    if "channel_choices" in result:
        lines += ["Channels chosen by the nested leave-one-out (20 classes; models choosing "
                  "it):", ""]
        lines += [f"- {n} x {c}" for c, n in result["channel_choices"]["all"]]
        lines.append("")
    if "channel_choices_axial" in result:
        lines += ["The same with the axial channels among the candidates:", ""]
        lines += [f"- {n} x {c}" for c, n in result["channel_choices_axial"]["all"]]
        lines.append("")
    if "kernel_choices" in result:
        lines += ["Kernel width and ridge term chosen by the inner leave-one-out (20 classes; "
                  "models choosing it):", ""]
        for mode, counts in result["kernel_choices"].items():
            lines.append(f"- {_MODE_TITLES[mode]}: "
                         + "; ".join(f"{n} x {c}" for c, n in counts))
        lines.append("")
    for mode in modes:
        conf = res[mode]["all"]["confusion"]
        cols = list(next(iter(conf.values())).keys()) if conf else []
        lines += [f"## Confusion ({_MODE_TITLES[mode]}, 20 classes; rows = truth)", "",
                  "| | " + " | ".join(c[:4] for c in cols) + " |",
                  "|---" * (len(cols) + 1) + "|"]
        for c, row in conf.items():
            lines.append(f"| {c} | " + " | ".join(str(row[d]) if row[d] else "." for d in cols)
                         + " |")
        lines.append("")
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--data", required=True, help="folder with off/<id>.off (SHREC'07 layout)")
    p.add_argument("--ids", help="only these model ids, e.g. 1-5,21-25 (default: all)")
    p.add_argument("--alpha", type=float, default=0.5, help="geometric weight (default 0.5)")
    p.add_argument("--cache", help="folder to keep segmented part graphs in between runs")
    p.add_argument("--json", help="write the full result as JSON to this path")
    p.add_argument("--save-exemplars", metavar="PATH",
                   help="also write every model's part graph and descriptors as an exemplar set "
                        "for `partgrasp recognize --exemplars`, with the channels chosen by "
                        "leave-one-out on all of them (derived data of the folder's models: "
                        "keep it where their licence allows)")
    p.add_argument("--markdown", help="write the tables as markdown to this path")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def cli_main(args: argparse.Namespace) -> int:
    from partgrasp._io import atomic_write_json, atomic_write_text

    result = run_recognition_benchmark(args.data, ids=parse_ids(args.ids) if args.ids else None,
                                       alpha=args.alpha, cache=args.cache,
                                       progress=not args.quiet,
                                       save_exemplars=args.save_exemplars)
    text = to_markdown(result)
    if args.json:
        atomic_write_json(args.json, result)
    if args.markdown:
        atomic_write_text(args.markdown, text)
    print(text, end="")
    return 0


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``recognition`` on a ``partgrasp bench`` subparsers object."""
    p = subparsers.add_parser("recognition", help="classify every model of a SHREC'07-like folder",
                              description=__doc__.splitlines()[0])
    add_arguments(p)
    p.set_defaults(func=cli_main)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m partgrasp.benchmarks.recognition",
                                description=__doc__.splitlines()[0])
    add_arguments(p)
    try:
        return cli_main(p.parse_args(argv))
    except (PartgraspError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
