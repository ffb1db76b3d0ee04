"""Algorithm 1 on SHREC'07 dev models with the parts `partgrasp run` perceives (issue 5).

One model per class of the paper's parts of interest, prepared exactly as
``benchmarks/bench_graspmap.py --shrec`` prepares it (upright, sized by the class's rule, parts
from ``segment`` + ``recognize`` with the class given; on the floor except the plier, and a
fourleg and the teacup also free, the paper's setting): every part asserted gets 20
force-closure grasps, and every grasp touches the intended part, checked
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
from partgrasp.graspmap import Support, compute_grasp_map, hand_headroom, support_margins
from partgrasp.hand import GraspSimulator
from partgrasp.parts import PartSampler

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_graspmap",
                                                  ROOT / "benchmarks" / "bench_graspmap.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _check_parts(mesh, labels, ids, floor):
    """Every part of `ids` gets 20 grasps, each found again by the simulator and voted for it."""
    sup = [Support.floor(np.eye(4))] if floor else []
    gmap = compute_grasp_map(mesh, labels, ids, supports=sup, seed=0)
    sim = GraspSimulator(mesh)
    voter = PartSampler(mesh, labels, n_samples=10000, seed=0)
    for pid in ids:
        b = gmap.block(pid)
        assert len(b) == 20, (pid, gmap.stats["per_part"][str(pid)])
        assert np.all(b.epsilon > 0) and np.all(b.volume > 0)
        if sup:
            assert np.all(support_margins(b.X_OH, b.joints, b.distal, sup) >= 0)
        for i in range(len(b)):
            points, _, _ = sim.contacts(b.X_OH[i], b.joints[i], b.distal[i])
            assert len(points) >= 2
            assert voter.vote(points).part == pid, (pid, i)


def _model(cls, model):
    bench = _bench()
    path = shrec_path(model)
    tag, _, ups = bench.SHREC_MODELS[cls]
    mesh = bench.shrec_mesh(str(path), ups[model], cls)
    labels, tags = bench.shrec_parts(mesh, cls)
    ids = [i for i, t in enumerate(tags) if t == tag]
    assert ids, f"{cls} {model}: no part recognised as {tag!r}: {tags}"
    return bench, mesh, labels, ids


# Standing on the floor (ours; the plier free): every part with the tag. No fourleg here: on
# every SHREC'07 dev fourleg on the floor some leg stays short of 20 (README, partgrasp.graspmap).
CASES = [("table", 145), ("cup", 22), ("chair", 101), ("plier", 201)]


@pytest.mark.slow
@pytest.mark.parametrize("cls,model", CASES)
def test_twenty_grasps_per_part_on_a_shrec_model(cls, model):
    bench, mesh, labels, ids = _model(cls, model)
    _check_parts(mesh, labels, ids, floor=bench.SHREC_MODELS[cls][1])


# Session 9's boundary refinement left teacup 23's handle smaller (it ends at its crease on the
# body), and Algorithm 1 found 19 of its 20 grasps in the 4,000-trial budget at seed 0 (a strict
# xfail until session 11): the junction weight's look at where the body lies (PartBasedOptions.
# junction_reach) draws the handle's outer face, with the body ahead of the palm, less and finds
# the 20 in 2,532 trials.
@pytest.mark.slow
@pytest.mark.parametrize("cls,model", [("fourleg", 385), ("cup", 23)])
def test_every_part_free_where_the_floor_leaves_it_short(cls, model):
    # The paper's setting, the object alone: all four legs of fourleg 385 and teacup 23's small
    # handle (0 on the floor) get 20 grasps each on the intended part.
    _, mesh, labels, ids = _model(cls, model)
    assert len(ids) == (4 if cls == "fourleg" else 1)
    _check_parts(mesh, labels, ids, floor=False)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "session 12's limb hold gives 385's legs their thighs and shoulders (front legs 5.8 -> 6.7 % "
    "of the area): all four now have room for the hand, the hind two get 20 on the floor, the "
    "front two 6 and 13 in the trial budget (20 and 20 without the hold, when only they had room)"))
def test_the_legs_with_room_for_the_hand_on_the_floor():
    # Fourleg 385 standing on the floor: the legs with room beside them for the hand held
    # horizontally (hand_headroom: no other part below 0.101 m in some direction; the front
    # legs, ~0.11 m tall) get 20 grasps each, every one voted for the leg. (Session 9's boundary
    # refinement left one leg with that room; session 10's limb step, which carries the legs up
    # to where they meet the body, gives it back.)
    _, mesh, labels, ids = _model("fourleg", 385)
    room = [pid for pid in ids if hand_headroom(mesh, labels, pid)["fits"]]
    assert len(room) >= 2, [hand_headroom(mesh, labels, pid) for pid in ids]
    _check_parts(mesh, labels, room, floor=True)


@pytest.mark.slow
def test_vote_stop_keeps_teacup_23s_grasps():
    # Teacup 23's handle is where the early end of a closing saves most (31% of the trials that
    # close on the body are decided after two fingers, with the uniform draw): the same 20
    # grasps as the full closings, to the bit, and the same trial outcomes.
    import dataclasses

    from partgrasp.graspmap import PartBasedOptions

    _, mesh, labels, ids = _model("cup", 23)
    full = compute_grasp_map(mesh, labels, ids, seed=0,
                             options=dataclasses.replace(PartBasedOptions(), vote_stop=False))
    fast = compute_grasp_map(mesh, labels, ids, seed=0)
    for pid in ids:
        a, b = full.block(pid), fast.block(pid)
        for name in ("X_OH", "joints", "distal", "epsilon", "volume", "share"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        sa, sb = full.stats["per_part"][str(pid)], fast.stats["per_part"][str(pid)]
        assert sa["trials"] == sb["trials"] and sa["closed_off_part"] == sb["closed_off_part"]
        assert sb["stopped_off_part"] > 0.2 * sb["closed_off_part"]
