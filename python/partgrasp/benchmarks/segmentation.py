"""Segmentation quality against the Princeton Segmentation Benchmark's human segmentations.

For every model of a data folder laid out as the benchmark ships it::

    DIR/off/<id>.off             the mesh (its face order is the one the .seg files follow)
    DIR/seg/<id>/<id>_<n>.seg    human segmentation n: one segment id per face line

each method segments the mesh, and its labels are compared with every human segmentation by the
four metrics of :mod:`partgrasp.metrics` (1 − Rand Index, GCE, LCE, cut discrepancy). A model's
score is the mean over its human segmentations; a class's score the mean over its models; the
overall score the mean over all models. Models without a ``seg`` folder (SHREC'07's springs) are
skipped. Classes follow the benchmark's id ranges, 20 ids per class (1–20 human, 21–40 cup, …).

Built-in methods (:func:`builtin_methods`):

``one_segment``, ``per_face``
    The trivial baselines: the whole mesh as one segment; every face its own segment. They
    bracket the metrics: GCE and LCE are 0 for both (each refines, or is refined by, anything),
    which is why the Rand Index and the cut discrepancy are read next to them. The one-segment
    baseline has no cut, so its cut discrepancy is undefined (reported as ``n/a``; see
    :class:`partgrasp.metrics.SegmentationMetrics` for the reference code's 0 convention).
``sdf``
    CGAL's Shape Diameter Function segmentation (Shapira et al. 2008), through
    ``partgrasp._core.baselines`` — one of the published methods the benchmark paper compares.
``partgrasp``
    partgrasp's own segmentation, when :mod:`partgrasp.segmentation` provides ``segment(mesh)``
    returning an object with ``face_labels``.

A method that raises on a model is recorded as a failure of that model (with the message) and
left out of that method's averages; the run goes on.

Examples
--------
>>> from partgrasp.benchmarks.segmentation import builtin_methods, run_segmentation_benchmark
>>> methods = builtin_methods(["one_segment", "sdf"])
>>> result = run_segmentation_benchmark("shrec07-dev", methods, ids=[1, 21])  # doctest: +SKIP
>>> print(to_markdown(result))                                                 # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import math
import os
import platform
import re
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from partgrasp.errors import InvalidInputError, PartgraspError
from partgrasp.mesh import Mesh, load_mesh
from partgrasp.metrics import METRIC_NAMES, SegmentationMetrics, read_seg

__all__ = [
    "CLASSES",
    "METRIC_LABELS",
    "add_arguments",
    "add_cli",
    "builtin_methods",
    "class_of",
    "cli_main",
    "find_models",
    "one_segment",
    "parse_ids",
    "per_face",
    "run_from_args",
    "run_segmentation_benchmark",
    "sdf_segmentation",
    "to_markdown",
]

#: Benchmark classes in id order: ids 20k+1 … 20k+20 belong to CLASSES[k].
CLASSES: tuple[str, ...] = (
    "human", "cup", "glasses", "airplane", "ant", "chair", "octopus", "table", "teddy", "hand",
    "plier", "fish", "bird", "spring", "armadillo", "bust", "mech", "bearing", "vase", "fourleg",
)

#: Column headings of the metrics in the markdown tables.
METRIC_LABELS: dict[str, str] = {
    "rand_index_error": "1−RI",
    "gce": "GCE",
    "lce": "LCE",
    "cut_discrepancy": "CD",
}

Method = Callable[[Mesh], np.ndarray]


def class_of(model_id: int | str) -> str:
    """Benchmark class of a model id (20 ids per class); ``"other"`` outside 1…400.

    Parameters
    ----------
    model_id : int or str
        The model's id (the stem of its ``.off`` file).

    Returns
    -------
    str
        One of :data:`CLASSES`, or ``"other"``.
    """
    try:
        i = int(model_id)
    except (TypeError, ValueError):
        return "other"
    return CLASSES[(i - 1) // 20] if 1 <= i <= 20 * len(CLASSES) else "other"


# -- methods ---------------------------------------------------------------------------------
def one_segment(mesh: Mesh) -> np.ndarray:
    """Baseline: every face in segment 0. Returns (m,) int64."""
    return np.zeros(mesh.n_faces, dtype=np.int64)


def per_face(mesh: Mesh) -> np.ndarray:
    """Baseline: face i in segment i. Returns (m,) int64."""
    return np.arange(mesh.n_faces, dtype=np.int64)


def sdf_segmentation(mesh: Mesh, *, number_of_clusters: int = 5, smoothing_lambda: float = 0.26,
                     cone_angle: float = 2.0 * math.pi / 3.0,
                     number_of_rays: int = 25) -> np.ndarray:
    """CGAL's Shape Diameter Function segmentation (the C++ baseline).

    Parameters
    ----------
    mesh : Mesh
        A closed, oriented, single-component 2-manifold (GeometryError otherwise).
    number_of_clusters : int
        Clusters of the soft clustering of SDF values (CGAL's default 5); the number of segments
        is usually larger, one per connected region of a cluster.
    smoothing_lambda : float
        Weight of the boundary-smoothness term of the graph cut, recommended in [0, 1].
    cone_angle : float
        Opening angle of the ray cone, radians, in (0, pi); default 2π/3.
    number_of_rays : int
        Rays per face.

    Returns
    -------
    labels : (m,) int64 ndarray
        Segment id per face, dense in [0, number of segments).
    """
    from partgrasp import _core

    return np.asarray(_core.baselines.sdf_segmentation(
        mesh.vertices, mesh.faces, number_of_clusters=number_of_clusters,
        smoothing_lambda=smoothing_lambda, cone_angle=cone_angle,
        number_of_rays=number_of_rays), dtype=np.int64).reshape(-1)


def _partgrasp_method(segment_options: Mapping[str, Any] | None = None) -> Method | None:
    """partgrasp's own segmentation, if :mod:`partgrasp.segmentation` offers ``segment``
    (called with ``segment_options``; default: every default)."""
    try:
        if importlib.util.find_spec("partgrasp.segmentation") is None:
            return None
        module = importlib.import_module("partgrasp.segmentation")
    except (ImportError, ValueError):  # ValueError: a module in sys.modules without a spec
        return None
    segment = getattr(module, "segment", None)
    if not callable(segment):
        return None

    options = dict(segment_options or {})

    def partgrasp_segmentation(mesh: Mesh) -> np.ndarray:
        return np.asarray(segment(mesh, **options).face_labels).reshape(-1)

    return partgrasp_segmentation


def builtin_methods(names: Iterable[str] | None = None, *,
                    sdf_options: Mapping[str, Any] | None = None,
                    segment_options: Mapping[str, Any] | None = None) -> dict[str, Method]:
    """The built-in methods by name: ``one_segment``, ``per_face``, ``sdf``, ``partgrasp``.

    Parameters
    ----------
    names : iterable of str, optional
        Which to return, in this order. Default: all available (``partgrasp`` only when
        :mod:`partgrasp.segmentation` provides ``segment``).
    sdf_options : mapping, optional
        Keyword arguments of :func:`sdf_segmentation` for the ``sdf`` method.
    segment_options : mapping, optional
        Keyword arguments of :func:`partgrasp.segmentation.segment` for the ``partgrasp``
        method (default: none, its defaults).

    Returns
    -------
    dict of str to callable
        Each maps a :class:`Mesh` to an (m,) array of per-face labels.

    Raises
    ------
    InvalidInputError
        A requested name is unknown, or ``partgrasp`` is requested but not available.
    """
    options = dict(sdf_options or {})

    def sdf(mesh: Mesh) -> np.ndarray:
        return sdf_segmentation(mesh, **options)

    available: dict[str, Method] = {"one_segment": one_segment, "per_face": per_face, "sdf": sdf}
    own = _partgrasp_method(segment_options)
    if own is not None:
        available["partgrasp"] = own
    if names is None:
        return available
    out: dict[str, Method] = {}
    for name in names:
        if name not in available:
            known = ["one_segment", "per_face", "sdf", "partgrasp"]
            why = (" (partgrasp.segmentation.segment is not available in this build)"
                   if name == "partgrasp" else "")
            raise InvalidInputError(
                f"unknown segmentation method {name!r}{why}; choose from {', '.join(known)}")
        out[name] = available[name]
    return out


# -- data ------------------------------------------------------------------------------------
def _id_key(model_id: str) -> tuple[int, int | str]:
    return (0, int(model_id)) if model_id.isdigit() else (1, model_id)


def _seg_key(path: Path) -> tuple[int, int | str]:
    n = path.stem.rpartition("_")[2]
    return (0, int(n)) if n.isdigit() else (1, path.stem)


def find_models(data_dir: str | os.PathLike[str],
                ids: Iterable[int | str] | None = None) -> list[tuple[str, Path, list[Path]]]:
    """Models of a benchmark folder that have human segmentations.

    Parameters
    ----------
    data_dir : str or path-like
        Folder with ``off/<id>.off`` and ``seg/<id>/<id>_<n>.seg``.
    ids : iterable of int or str, optional
        Only these models (default: all with a non-empty ``seg/<id>`` folder).

    Returns
    -------
    list of (id, off_path, seg_paths)
        Sorted by numeric id; seg paths sorted by n.

    Raises
    ------
    FileNotFoundError
        `data_dir` has no ``off`` folder, or a requested id has no mesh.
    InvalidInputError
        A requested id has no human segmentation.
    """
    data_dir = Path(data_dir)
    off_dir, seg_dir = data_dir / "off", data_dir / "seg"
    if not off_dir.is_dir():
        raise FileNotFoundError(
            f"{data_dir}: not a segmentation benchmark folder (no off/ subfolder); expected "
            "off/<id>.off and seg/<id>/<id>_<n>.seg")
    if ids is None:
        wanted = sorted((p.stem for p in off_dir.glob("*.off")), key=_id_key)
        explicit = False
    else:
        wanted = [str(i) for i in ids]
        explicit = True
    models = []
    for model_id in wanted:
        off = off_dir / f"{model_id}.off"
        if not off.is_file():
            if explicit:
                raise FileNotFoundError(f"{off}: no such model")
            continue
        segs = sorted((seg_dir / model_id).glob("*.seg"), key=_seg_key)
        if not segs:
            if explicit:
                raise InvalidInputError(
                    f"model {model_id} has no human segmentation under {seg_dir / model_id}")
            continue
        models.append((model_id, off, segs))
    return models


# -- the run ---------------------------------------------------------------------------------
def _clean(x: float) -> float | None:
    """JSON-safe float: NaN (undefined) becomes None."""
    return None if x is None or not math.isfinite(x) else float(x)


def _mean(values: Iterable[float | None]) -> float | None:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.mean(vals)) if vals else None


def _aggregate(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Average the per-model results of one method (failures excluded, counted)."""
    ok = [r for r in rows if r.get("ok")]
    out: dict[str, Any] = {
        "n_models": len(ok),
        "n_failed": len(rows) - len(ok),
    }
    for name in METRIC_NAMES:
        out[name] = _mean(r[name] for r in ok)
    # Models whose cut discrepancy is defined against at least one human (see _cd_cell).
    out["cut_discrepancy_models"] = sum(1 for r in ok if r["cut_discrepancy"] is not None)
    out["cut_discrepancy_models_undefined"] = len(ok) - out["cut_discrepancy_models"]
    out["n_segments_mean"] = _mean(r["n_segments"] for r in ok)
    secs = [r["seconds"] for r in rows if r.get("seconds") is not None]
    out["seconds_total"] = float(sum(secs))
    out["seconds_mean"] = float(np.mean(secs)) if secs else None
    return out


def _log(progress: bool, msg: str) -> None:
    if progress:
        print(msg, file=sys.stderr, flush=True)


def run_segmentation_benchmark(
    data_dir: str | os.PathLike[str],
    methods: Mapping[str, Method],
    ids: Iterable[int | str] | None = None,
    progress: bool = True,
    *,
    weighting: str = "area",
    empty_cut: str = "nan",
    spacing: float | None = None,
) -> dict[str, Any]:
    """Run segmentation methods on a benchmark folder and score them against the humans.

    Parameters
    ----------
    data_dir : str or path-like
        Folder with ``off/<id>.off`` and ``seg/<id>/<id>_<n>.seg`` (see :func:`find_models`).
    methods : mapping of str to callable
        Name → function from a :class:`Mesh` (faces in file order) to (m,) per-face labels,
        e.g. :func:`builtin_methods`.
    ids : iterable of int or str, optional
        Only these models (default: every model with human segmentations).
    progress : bool
        Print one line per model to stderr.
    weighting, empty_cut, spacing
        Metric options, see :class:`partgrasp.metrics.SegmentationMetrics`.

    Returns
    -------
    dict
        JSON-serialisable (undefined values are None):

        ``models``
            id → ``class``, ``n_faces``, ``n_human``, and ``methods``: name → per-model result,
            either ``{"ok": True, "seconds" (the method alone), "scoring_seconds",
            "n_segments", <metric>: mean over the humans, "cut_discrepancy_undefined": count of
            humans}`` or ``{"ok": False, "seconds", "error"}``. A
            model whose mesh or segmentation files cannot be read has ``error`` instead.
        ``classes``
            class → method → means over the class's models (``n_models``, ``n_failed``, the
            four metrics, ``seconds_mean``, ...).
        ``overall``
            method → means over all models, same keys.
        ``methods``, ``metrics``, ``settings``, ``environment``
            What was run, and how.

    Raises
    ------
    FileNotFoundError, InvalidInputError
        The folder is not laid out as expected, or has no model with human segmentations.
    """
    if not methods:
        raise InvalidInputError("no segmentation method given")
    models = find_models(data_dir, ids)
    if not models:
        raise InvalidInputError(f"{data_dir}: no model with human segmentations (seg/<id>/*.seg)")
    names = list(methods)
    t_run = time.perf_counter()
    per_model: dict[str, dict[str, Any]] = {}

    for k, (model_id, off, segs) in enumerate(models, 1):
        cls = class_of(model_id)
        entry: dict[str, Any] = {"class": cls, "n_human": len(segs), "methods": {}}
        per_model[model_id] = entry
        head = f"[{k:>{len(str(len(models)))}}/{len(models)}] {model_id} ({cls})"
        try:
            mesh = load_mesh(off)
            humans = [read_seg(p, n_faces=mesh.n_faces) for p in segs]
            scorer = SegmentationMetrics(mesh, weighting=weighting, empty_cut=empty_cut,
                                         spacing=spacing)
        except (OSError, ValueError) as exc:  # MeshFileError, SegmentationFileError, ...
            entry["error"] = f"{type(exc).__name__}: {exc}"
            _log(progress, f"{head}: skipped: {entry['error']}")
            continue
        entry["n_faces"] = mesh.n_faces
        timings = []
        for name in names:
            seconds = None
            t0 = time.perf_counter()
            try:
                labels = np.asarray(methods[name](mesh))
                seconds = time.perf_counter() - t0
                rows = scorer.compare_many(labels, humans)  # checks the labels' shape
            except Exception as exc:  # a failing method is a result, not a crash
                if seconds is None:
                    seconds = time.perf_counter() - t0
                entry["methods"][name] = {"ok": False, "seconds": seconds,
                                          "error": f"{type(exc).__name__}: {exc}"}
                timings.append(f"{name} FAILED ({type(exc).__name__})")
                continue
            result: dict[str, Any] = {"ok": True, "seconds": seconds,
                                      "scoring_seconds": time.perf_counter() - t0 - seconds,
                                      "n_segments": len(np.unique(labels))}
            for metric in METRIC_NAMES:
                result[metric] = _clean(_mean(r[metric] for r in rows))
            result["cut_discrepancy_undefined"] = sum(
                1 for r in rows if not math.isfinite(r["cut_discrepancy"]))
            entry["methods"][name] = result
            timings.append(f"{name} {seconds:.2f}s (+{result['scoring_seconds']:.1f}s scoring)")
        _log(progress, f"{head}: {mesh.n_faces} faces, {len(segs)} human: " + ", ".join(timings))

    def rows_of(name: str, model_ids: Iterable[str]) -> list[dict[str, Any]]:
        return [per_model[i]["methods"][name] for i in model_ids
                if name in per_model[i]["methods"]]

    scored = [i for i in per_model if "error" not in per_model[i]]
    classes_present = [c for c in (*CLASSES, "other")
                       if any(per_model[i]["class"] == c for i in scored)]
    by_class = {
        c: {name: _aggregate(rows_of(name, [i for i in scored if per_model[i]["class"] == c]))
            for name in names}
        for c in classes_present
    }
    overall = {name: _aggregate(rows_of(name, scored)) for name in names}
    from partgrasp import __version__

    return {
        "benchmark": "segmentation",
        "data_dir": str(Path(data_dir)),
        "methods": names,
        "metrics": list(METRIC_NAMES),
        "n_models": len(scored),
        "n_models_skipped": len(per_model) - len(scored),
        "settings": {"weighting": weighting, "empty_cut": empty_cut,
                     "spacing": spacing, "model_score": "mean over its human segmentations",
                     "class_score": "mean over its models", "overall": "mean over all models"},
        "overall": overall,
        "classes": by_class,
        "models": per_model,
        "seconds_total": time.perf_counter() - t_run,
        "environment": {"partgrasp": __version__, "python": platform.python_version(),
                        "machine": platform.machine(), "processor": platform.processor()},
    }


# -- report ----------------------------------------------------------------------------------
def _fmt(x: float | None, digits: int = 3) -> str:
    return "n/a" if x is None else f"{x:.{digits}f}"


def _cell(row: Mapping[str, Any], metric: str) -> str:
    """A metric's table cell; a CD defined on only some models says on how many."""
    text = _fmt(row[metric])
    if metric == "cut_discrepancy" and row[metric] is not None:
        k = row.get("cut_discrepancy_models", row["n_models"])
        if k < row["n_models"]:
            text += f" ({k}/{row['n_models']})"
    return text


def to_markdown(result: Mapping[str, Any]) -> str:
    """Markdown tables of a :func:`run_segmentation_benchmark` result.

    Parameters
    ----------
    result : mapping
        The result dict (or the same loaded back from JSON).

    Returns
    -------
    str
        An overall table (rows = methods; columns = models scored, 1−RI, GCE, LCE, CD, mean
        segments, seconds per model) and one per-class table per metric (rows = classes,
        columns = methods). ``n/a``: undefined (CD of a segmentation without cuts) or no model;
        a CD followed by ``(k/n)`` is the mean over the k of n models where it is defined.
    """
    names = list(result["methods"])
    lines = [
        f"Segmentation benchmark: {result['n_models']} models of {result['data_dir']}; "
        "lower is better in every metric column.",
        "",
        "| method | models | failed | 1−RI | GCE | LCE | CD | segments | s/model |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name in names:
        o = result["overall"][name]
        lines.append(
            f"| {name} | {o['n_models']} | {o['n_failed']} | "
            + " | ".join(_cell(o, m) for m in METRIC_NAMES)
            + f" | {_fmt(o['n_segments_mean'], 1)} | {_fmt(o['seconds_mean'], 2)} |")
    undefined = [n for n in names if result["overall"][n]["cut_discrepancy_models_undefined"]]
    if undefined:
        lines += ["", "CD is undefined (n/a) when exactly one of the two segmentations has no cut "
                  "and 0 when neither has; a model's CD is the mean over its humans where it is "
                  "defined, and (k/n) marks a mean over the k of n models where it is defined ("
                  + ", ".join(f"{n}: undefined on "
                              f"{result['overall'][n]['cut_discrepancy_models_undefined']} models"
                              for n in undefined) + ")."]
    for metric in METRIC_NAMES:
        lines += ["", f"**{METRIC_LABELS[metric]} per class**", "",
                  "| class | models | " + " | ".join(names) + " |",
                  "|---|---:|" + "---:|" * len(names)]
        for cls, per in result["classes"].items():
            n = max(per[name]["n_models"] + per[name]["n_failed"] for name in names)
            lines.append(f"| {cls} | {n} | "
                         + " | ".join(_cell(per[name], metric) for name in names) + " |")
    failures = [(i, name, r["error"]) for i, m in result["models"].items()
                for name, r in m.get("methods", {}).items() if not r.get("ok")]
    skipped = [(i, m["error"]) for i, m in result["models"].items() if "error" in m]
    if failures or skipped:
        lines += ["", "**Failures**", ""]
        lines += [f"- model {i}, {name}: {err}" for i, name, err in failures]
        lines += [f"- model {i} skipped: {err}" for i, err in skipped]
    return "\n".join(lines) + "\n"


# -- command line ----------------------------------------------------------------------------
_DEFAULT_METHODS = ("one_segment", "per_face", "sdf")


def parse_ids(text: str) -> list[int]:
    """Parse ``"1,2,21-25"`` into [1, 2, 21, 22, 23, 24, 25]."""
    out: list[int] = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise InvalidInputError(f"--ids: expected ids or ranges like 1,2,21-25, got {part!r}")
        lo, hi = int(m.group(1)), int(m.group(2) or m.group(1))
        if hi < lo:
            raise InvalidInputError(f"--ids: empty range {part!r}")
        out.extend(range(lo, hi + 1))
    return out


def add_arguments(p: argparse.ArgumentParser, *, data_default: str | None = None) -> None:
    """The options of ``partgrasp bench segmentation`` (shared with the benchmark script)."""
    p.add_argument("--data", required=data_default is None, default=data_default,
                   help="folder with off/<id>.off and seg/<id>/<id>_<n>.seg"
                   + (f" (default {data_default})" if data_default else ""))
    p.add_argument("--methods", default=",".join(_DEFAULT_METHODS),
                   help="comma-separated: one_segment, per_face, sdf, partgrasp "
                   f"(default {','.join(_DEFAULT_METHODS)}; 'all' = every available one)")
    p.add_argument("--ids", help="only these model ids, e.g. 1,2,21-25 (default: all)")
    p.add_argument("--json", help="write the full result as JSON to this path")
    p.add_argument("--markdown", help="write the tables as markdown to this path")
    p.add_argument("--sdf-clusters", type=int, default=5, help="SDF: number of clusters (5)")
    p.add_argument("--sdf-lambda", type=float, default=0.26, help="SDF: smoothing lambda (0.26)")
    p.add_argument("--weighting", choices=("area", "count"), default="area",
                   help="face weights of RI/GCE/LCE (default area)")
    p.add_argument("--empty-cut", choices=("nan", "zero"), default="nan",
                   help="CD when one segmentation has no cut: undefined (nan, default) or 0")
    p.add_argument("--geodesic", default=None,
                   choices=("fast_marching", "fast_marching_idt", "heat", "dijkstra"),
                   help="partgrasp: the geodesic method of segment (default: its own default)")
    p.add_argument("--junction-test", default=None, choices=("isoline", "cut"),
                   help="partgrasp: segment's junction_test (default: its own default)")
    p.add_argument("--merge-body", default=None, choices=("on", "off"),
                   help="partgrasp: segment's merge_body (default: its own default)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def add_cli(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``segmentation`` on a ``partgrasp bench`` subparsers object.

    The CLI hooks it up as ``partgrasp bench segmentation --data DIR [--methods ...]
    [--ids ...] [--json OUT] [--markdown OUT]``; the parser's ``func`` default is
    :func:`cli_main`.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The result of ``bench_parser.add_subparsers(...)``.

    Returns
    -------
    argparse.ArgumentParser
        The new ``segmentation`` parser.
    """
    p = subparsers.add_parser(
        "segmentation", help="score segmentations against human ones (Princeton benchmark)",
        description=__doc__.splitlines()[0])
    add_arguments(p)
    p.set_defaults(func=cli_main)
    return p


def run_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """Run the benchmark as the parsed options say, writing --json and --markdown if given."""
    from partgrasp._io import atomic_write_json, atomic_write_text

    wanted = [m.strip() for m in args.methods.split(",") if m.strip()]
    sdf_options = {"number_of_clusters": args.sdf_clusters, "smoothing_lambda": args.sdf_lambda}
    segment_options = {key: value for key, value in (
        ("geodesic", getattr(args, "geodesic", None)),
        ("junction_test", getattr(args, "junction_test", None)),
        ("merge_body", None if getattr(args, "merge_body", None) is None
         else args.merge_body == "on")) if value is not None}
    methods = builtin_methods(None if wanted == ["all"] else wanted, sdf_options=sdf_options,
                              segment_options=segment_options)
    ids = parse_ids(args.ids) if args.ids else None
    result = run_segmentation_benchmark(args.data, methods, ids=ids, progress=not args.quiet,
                                        weighting=args.weighting, empty_cut=args.empty_cut)
    result["settings"]["sdf"] = sdf_options if "sdf" in methods else None
    result["settings"]["segment"] = segment_options if "partgrasp" in methods else None
    if args.json:
        atomic_write_json(args.json, result)
    if args.markdown:
        atomic_write_text(args.markdown, to_markdown(result))
    return result


def cli_main(args: argparse.Namespace) -> int:
    """``partgrasp bench segmentation``: run, write the files asked for, print the tables.

    Returns
    -------
    int
        0. Errors (bad folder, unknown method) propagate as PartgraspError, ValueError or
        FileNotFoundError, which the CLI reports in one line with exit status 2.
    """
    result = run_from_args(args)
    print(to_markdown(result), end="")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry point (``python -m partgrasp.benchmarks.segmentation``)."""
    p = argparse.ArgumentParser(prog="python -m partgrasp.benchmarks.segmentation",
                                description=__doc__.splitlines()[0])
    add_arguments(p)
    args = p.parse_args(argv)
    try:
        return cli_main(args)
    except (PartgraspError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
