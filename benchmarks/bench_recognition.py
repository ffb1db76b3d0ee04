"""Recognition speed: one object against all 20 prototypes (the paper needed 0.8 s), as JSON.

Each built-in object (seed 9, which the built-in exemplars were not built from) is segmented once;
then recognition is timed --repeats times against the prototypes alone and against prototypes plus
the built-in exemplars (30 procedural part graphs). The whole-shape descriptors that exemplar
sets with descriptors use (``intrinsic_descriptors``: geodesic, spectral, SDF) are timed once per
object too; they are part of building the part graph, not of matching. Medians per object and
overall; the load average is recorded because the machine is shared. Accuracy on SHREC'07 is
``partgrasp bench recognition --data DIR`` instead.

With ``--exemplars PATH`` (an exemplar set with descriptors, e.g. SHREC'07's 100 development
models written by ``partgrasp bench recognition --save-exemplars PATH``, which carries the
kernel ridge classifier fitted on them), recognition against that set is timed as well, on the
part graph with its descriptors; wall and CPU (``time.process_time``) seconds are both reported.

    python benchmarks/bench_recognition.py [--repeats 5] [--seed 9] [--exemplars PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import partgrasp
from partgrasp.objects import make_object
from partgrasp.ontology import default_ontology
from partgrasp.recognition import (
    ExemplarSet,
    builtin_exemplars,
    intrinsic_descriptors,
    part_graph,
    recognize,
)

OBJECTS = ("cup", "table", "chair", "plier", "fourleg", "human")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=9)
    ap.add_argument("--exemplars", help="also time recognition against this exemplar set")
    args = ap.parse_args()
    onto, ex = default_ontology(), builtin_exemplars()
    user = ExemplarSet.load(args.exemplars) if args.exemplars else None
    rows, proto_all, ex_all, desc_all = [], [], [], []
    user_wall, user_cpu = [], []
    for name in OBJECTS:
        obj = make_object(name, seed=args.seed)
        seg = partgrasp.segment(obj.to_mesh())
        graph = part_graph(seg, descriptors=False)
        t = time.perf_counter()
        intrinsic_descriptors(seg.mesh)
        desc_all.append(time.perf_counter() - t)
        tp, te = [], []
        for _ in range(args.repeats):
            t = time.perf_counter()
            rp = recognize(graph, onto, exemplars=None)
            tp.append(time.perf_counter() - t)
            t = time.perf_counter()
            re = recognize(graph, onto, exemplars=ex)
            te.append(time.perf_counter() - t)
        proto_all += tp
        ex_all += te
        rows.append({"object": name, "parts": graph.n_parts, "class_prototypes": rp.object_class,
                     "class_with_exemplars": re.object_class,
                     "prototypes_median_s": statistics.median(tp),
                     "with_exemplars_median_s": statistics.median(te),
                     "intrinsic_descriptors_s": desc_all[-1]})
        if user is not None:
            full = part_graph(seg)  # with the descriptors the set compares
            tw, tc = [], []
            for _ in range(args.repeats):
                t, c = time.perf_counter(), time.process_time()
                ru = recognize(full, onto, exemplars=user)
                tw.append(time.perf_counter() - t)
                tc.append(time.process_time() - c)
            user_wall += tw
            user_cpu += tc
            rows[-1].update({"class_with_user_exemplars": ru.object_class,
                             "via_user_exemplars": ru.ranking[0].via,
                             "user_exemplars_median_s": statistics.median(tw),
                             "user_exemplars_median_cpu_s": statistics.median(tc)})
    out = {
        "benchmark": "recognition_speed", "load_average": os.getloadavg(),
        "n_prototypes": len(onto), "n_exemplars": len(ex), "objects": rows,
        "prototypes_median_s": statistics.median(proto_all),
        "with_exemplars_median_s": statistics.median(ex_all),
        "intrinsic_descriptors_median_s": statistics.median(desc_all),
        "paper_s": 0.8,
    }
    if user is not None:
        out.update({"user_exemplars": args.exemplars, "n_user_exemplars": len(user),
                    "user_classifier": user.classifier is not None,
                    "user_exemplars_median_s": statistics.median(user_wall),
                    "user_exemplars_median_cpu_s": statistics.median(user_cpu)})
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
