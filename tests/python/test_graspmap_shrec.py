"""Algorithm 1 on SHREC'07 dev models with the parts `partgrasp run` perceives (issue 5).

One model per class of the paper's parts of interest, prepared exactly as
``benchmarks/bench_graspmap.py --shrec`` prepares it (upright, sized by the class's rule, parts
from ``segment`` + ``recognize`` with the class given, on the floor except the plier): every part
with the tag gets 20 force-closure grasps, and every grasp touches the intended part, checked
independently of the sampler: the contacts of the kept closed hand, found again by the
simulator, win the eq. (1)-(2) vote of :class:`partgrasp.parts.PartSampler` for that part.
Skipped without the data (``tests/python/conftest.py``).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from conftest import shrec_path
from partgrasp.graspmap import Support, compute_grasp_map, support_margins
from partgrasp.hand import GraspSimulator
from partgrasp.parts import PartSampler

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_graspmap",
                                                  ROOT / "benchmarks" / "bench_graspmap.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# No fourleg yet: on every SHREC'07 dev fourleg standing on the floor some leg stays short of
# 20 (README, partgrasp.graspmap: the closed hands touch the body or the neighbouring leg).
CASES = [("table", 145), ("cup", 22), ("chair", 101), ("plier", 201)]


@pytest.mark.slow
@pytest.mark.parametrize("cls,model", CASES)
def test_twenty_grasps_per_part_on_a_shrec_model(cls, model):
    bench = _bench()
    path = shrec_path(model)
    tag, on_floor, ups = bench.SHREC_MODELS[cls]
    mesh = bench.shrec_mesh(str(path), ups[model], cls)
    labels, tags = bench.shrec_parts(mesh, cls)
    ids = [i for i, t in enumerate(tags) if t == tag]
    assert ids, f"{cls} {model}: no part recognised as {tag!r}: {tags}"
    floor = [Support.floor(np.eye(4))] if on_floor else []
    gmap = compute_grasp_map(mesh, labels, [tag], part_tags=tags, supports=floor, seed=0)
    sim = GraspSimulator(mesh)
    voter = PartSampler(mesh, labels, n_samples=10000, seed=0)
    for pid in ids:
        b = gmap.block(pid)
        assert len(b) == 20, (pid, gmap.stats["per_part"][str(pid)])
        assert np.all(b.epsilon > 0) and np.all(b.volume > 0)
        if floor:
            assert np.all(support_margins(b.X_OH, b.joints, b.distal, floor) >= 0)
        for i in range(len(b)):
            points, _, _ = sim.contacts(b.X_OH[i], b.joints[i], b.distal[i])
            assert len(points) >= 2
            assert voter.vote(points).part == pid, (pid, i)
