"""Issue 7's experiment tests: synthesized demonstrations, replayed from their streams through a
fresh ODE scene, give exactly the paper's augmented actions and task precedence graph."""

from __future__ import annotations

import pytest

from partgrasp.demo.recognize_actions import recognize_actions
from partgrasp.demo.replay import replay
from partgrasp.demo.scene import DemoScene
from partgrasp.demo.synth import SynthOptions, synthesize
from partgrasp.demo.task_script import experiment_script
from partgrasp.task import TaskPrecedenceGraph

EXPERIMENT_2 = {
    ("cup", "body", "on_ground", None, False),
    ("plier", "handle", "inside", "cup", False),
    ("horse", "leg", "on_ground", None, False),
    ("horse", "body", "on_ground", None, True),
}
EXPERIMENT_1 = {
    ("table", "leg", "on_ground", None, True),
    ("cup", "handle", "on_top_of", "table", False),
    ("chair", "back", "on_ground", None, False),
}


def _class_share(a) -> float:
    """Share of eq. (1)-(2) votes that went to the grasped part's class (all legs together)."""
    votes = a.evidence["votes"]
    mine = sum(n for name, n in votes.items() if name.rstrip("_0123456789") == a.part_class)
    return mine / sum(votes.values())


def _demo(experiment: int, order: str, seed: int):
    script = experiment_script(experiment, order)
    stream = synthesize(script, SynthOptions(seed=seed))
    # A fresh world from the stream alone: what a recorded demonstration goes through.
    result = replay(stream, DemoScene.from_script(script))
    labels = [s.label for s in script.steps]
    return stream, result, recognize_actions(result, labels)


@pytest.fixture(scope="module")
def experiment_1():
    return [_demo(1, "A1B1C1", seed=1), _demo(1, "C1A1B1", seed=2)]


@pytest.fixture(scope="module")
def experiment_2():
    return [_demo(2, "A2B2C2D2", seed=3), _demo(2, "C2D2A2B2", seed=4)]


@pytest.mark.slow
def test_experiment_1_demos_give_exactly_the_three_augmented_actions(experiment_1):
    for stream, result, actions in experiment_1:
        assert len(result.grasps) == 3, [g.object for g in result.grasps]
        assert {a.key for a in actions} == EXPERIMENT_1
        # The grasped part won its vote clearly, and every object came to rest.
        for a in actions:
            assert _class_share(a) > 0.5
            assert a.evidence["settled"]
        # (How much faster than real time the replay runs is measured by
        # benchmarks/bench_replay_ode.py, not asserted: wall time depends on the machine's load.)
        assert result.real_time_factor > 0.0


@pytest.mark.slow
def test_experiment_1_tpg(experiment_1):
    (_, _, first), (_, _, second) = experiment_1
    assert [a.label for a in first] == ["A1", "B1", "C1"]
    tpg = TaskPrecedenceGraph.from_demonstration(first).add_demonstration(second)
    assert tpg.named_edges() == {("A1", "B1")}


@pytest.mark.slow
def test_synthesis_is_seeded(experiment_1):
    stream, _, _ = experiment_1[0]
    again = synthesize(experiment_script(1, "A1B1C1"), SynthOptions(seed=1))
    assert len(again) == len(stream)
    assert (again.joints == stream.joints).all()


@pytest.mark.slow
def test_experiment_2_demos_give_exactly_the_four_augmented_actions(experiment_2):
    for stream, result, actions in experiment_2:
        assert len(result.grasps) == 4, [g.object for g in result.grasps]
        assert {a.key for a in actions} == EXPERIMENT_2
        for a in actions:
            assert _class_share(a) > 0.5


@pytest.mark.slow
def test_experiment_2_tpg(experiment_2):
    (_, _, first), (_, _, second) = experiment_2
    tpg = TaskPrecedenceGraph.from_demonstration(first).add_demonstration(second)
    assert tpg.named_edges() == {("A2", "B2"), ("C2", "D2")}


# More synthesizer seeds than the fixtures' (benchmarks/bench_demo_robustness.py measures 0-19):
# both demonstrations of an experiment with one seed give exactly the paper's actions and TPG.
# Experiment 1's TPG with seed 0 was wrong before the force-closure onset and the release on
# opening (session 3's measurement).
@pytest.mark.slow
@pytest.mark.parametrize(("experiment", "seed"), [(1, 0), (2, 0)])
def test_more_seeds_give_exactly_the_paper_actions_and_tpg(experiment, seed):
    expected = EXPERIMENT_1 if experiment == 1 else EXPERIMENT_2
    orders = ("A1B1C1", "C1A1B1") if experiment == 1 else ("A2B2C2D2", "C2D2A2B2")
    demos = [_demo(experiment, order, seed)[2] for order in orders]
    for actions in demos:
        assert {a.key for a in actions} == expected
        assert len(actions) == len(expected)
    tpg = TaskPrecedenceGraph.from_demonstration(demos[0]).add_demonstration(demos[1])
    want = {("A1", "B1")} if experiment == 1 else {("A2", "B2"), ("C2", "D2")}
    assert tpg.named_edges() == want
