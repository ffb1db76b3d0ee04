"""Every script in examples/ runs (each in seconds) and does what it says."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.py"))


# The experiment examples and what each must learn and plan (issue 8: they succeed end to end).
EXPERIMENTS = {
    "experiment1": ([["A1", "B1"]], {"A1": "leg", "B1": "handle", "C1": "back"}),
    "experiment1_obstacles": ([["A1", "B1"]], {"A1": "leg", "B1": "handle", "C1": "back"}),
    "experiment2": ([["A2", "B2"], ["C2", "D2"]],
                    {"A2": "body", "B2": "handle", "C2": "leg", "D2": "body"}),
}


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(f"example_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_there_are_examples():
    assert EXAMPLES


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(path, capsys, tmp_path):
    experiment = path.stem in EXPERIMENTS
    result = _load(path).main(["--out", str(tmp_path)] if experiment else [])
    assert capsys.readouterr().out
    if experiment:
        edges, steps = EXPERIMENTS[path.stem]
        assert result["tpg_edges"] == edges
        assert (tmp_path / "report.md").is_file() and (tmp_path / "report.json").is_file()
        table = "II" if path.stem.startswith("experiment2") else "I"
        assert f"The paper's Table {table} for comparison" in (tmp_path / "report.md").read_text()
        # Issue 8 asks for success with the demonstrated parts: every experiment has it.
        assert result["plan_status"] == "success", result
        assert result["steps"] == steps
        assert result["dense_check_ok"]
    if path.stem == "mesh_preprocessing":
        assert result["genus_before"] == result["genus_after"] == 0
    if path.stem == "segment_objects":
        assert result["builtin:table"].n_parts == 5
        assert result["builtin:cup"].cycle_rank == 1
    if path.stem == "plan_experiment1":
        assert result["status"] == "success"
        assert result["steps"] == {"A1": "leg", "B1": "handle", "C1": "back"}
        assert result["dense_check_ok"]
    if path.stem == "record_and_learn":
        # The hand closed to a fist and opened again; the wrist stayed 20 cm above the table
        # and moved 20 cm in x; the injected line noise was skipped; experiment 1's TPG.
        assert result["closure"].max() > 0.9 and result["closure"].min() < 0.1
        x, z = result["stream"].X_WT[:, 0, 3], result["stream"].X_WT[:, 2, 3]
        assert abs(z.mean() - 0.2) < 1e-3 and x.max() - x.min() > 0.15
        assert result["bytes_skipped"] > 0
        assert result["tpg"].named_edges() == {("A1", "B1")}
    if path.stem == "grasp_map":
        blocks = result["map"].blocks
        assert blocks and all(len(b) == 2 and (b.touched == pid).all() for pid, b in blocks.items())


@pytest.mark.slow
def test_experiment1_reproduces_the_papers_table1(tmp_path):
    # Table I of the paper: the part-based maps succeed, the OpenRAVE-style baseline fails at A1
    # with 90 grasps per object (none on a table leg) and succeeds with 270. Measured on the
    # whole pipeline (perceived parts, the learned TPG, maps on the floor), not on stand-ins.
    import json

    path = next(p for p in EXAMPLES if p.stem == "experiment1")
    result = _load(path).main(["--out", str(tmp_path), "--baseline"])
    assert result["plan_status"] == "success"
    rows = json.loads((tmp_path / "report.json").read_text())["stages"]["planning"]["approaches"]
    assert rows["part_based"]["plan_status"] == "success"
    assert rows["baseline_90"]["plan_status"] == "infeasible"
    assert rows["baseline_90"]["failed_action"] == "A1"
    assert "(leg)" in rows["baseline_90"]["reason"]
    assert rows["baseline_270"]["plan_status"] == "success", rows["baseline_270"]
    steps = rows["baseline_270"]["steps"]
    assert {k: v["part_tag"] for k, v in steps.items()} == {"A1": "leg", "B1": "handle",
                                                           "C1": "back"}
    assert rows["baseline_270"]["dense_check_ok"]
