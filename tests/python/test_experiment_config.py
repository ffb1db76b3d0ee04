"""Experiment configs: the built-in ones load, bad keys are named (issue: experiments end to end)."""

from __future__ import annotations

from pathlib import Path

import pytest

from partgrasp.experiments import BUILTIN_CONFIGS, ConfigError, builtin_config, load_config
from partgrasp.experiments.config import __file__ as _config_module

CONFIGS = Path(_config_module).parent / "configs"


@pytest.mark.parametrize("name", BUILTIN_CONFIGS)
def test_builtin_configs_load(name: str) -> None:
    if name.endswith("_shrec"):
        from conftest import SHREC_DIR, shrec_path

        shrec_path(145)
        cfg = builtin_config(name, SHREC_DIR)
    else:
        cfg = builtin_config(name)
    assert cfg.name == name
    assert {o.name for o in cfg.demo_objects} <= {o.name for o in cfg.robot_objects}
    assert len(cfg.demonstrations) == 2
    for d in cfg.demonstrations:
        assert sorted(d.order) == sorted(s.label for s in cfg.steps)
    # Different but similar objects: same kinds, other seeds (or other shapes: SHREC models).
    demo = {o.name: o for o in cfg.demo_objects}
    for o in cfg.robot_objects:
        if o.mesh is None:
            assert o.kind == demo[o.name].kind and o.seed != demo[o.name].seed
        else:
            assert o.mesh.is_file() and demo[o.name].kind is not None
    assert cfg.grasps_per_part == 20 and cfg.baseline_sizes == (90, 270)


def test_obstacle_variant_has_obstacles() -> None:
    assert builtin_config("experiment1_obstacles").obstacles
    assert not builtin_config("experiment1").obstacles


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (('kind = "chair"\nposition = [0.28', 'kind = "sofa"\nposition = [0.28'),
         r"demonstration.objects\[2\] \(chair\).kind: unknown object 'sofa'"),
        (('part = "handle"', 'part = "handle"\ncolour = "red"'),
         r"steps\[1\] \(B1\): unknown key 'colour'"),
        (('target = "table"', 'target = "cupboard"'),
         r"steps\[1\] \(B1\).target: must be another object of the scene, got 'cupboard'"),
        (('order = ["C1", "A1", "B1"]', 'order = ["C1", "A9"]'),
         r"demonstrations\[1\].order: unknown step label\(s\) A9"),
        (("per_part = 20", "per_part = 0"), r"grasps.per_part: must be an integer >= 1, got 0"),
        (("time_limit = 10.0", "time_limit = -1"), "planning.time_limit: must be positive"),
        (('relation = "on_top_of"', 'relation = "under"'), r"steps\[1\] \(B1\).relation: 'under'"),
        (('[robot.goals.A1]', '[robot.goals.Z9]'), r"robot.goals.Z9: no step labelled 'Z9'"),
    ],
)
def test_bad_configs_name_the_key(tmp_path: Path, edit: tuple[str, str], message: str) -> None:
    text = (CONFIGS / "experiment1.toml").read_text()
    bad = text.replace(*edit, 1)
    assert bad != text
    path = tmp_path / "exp.toml"
    path.write_text(bad)
    with pytest.raises(ConfigError, match=rf"exp.toml: {message}"):
        load_config(path)


def test_robot_scene_must_hold_the_demonstrated_objects(tmp_path: Path) -> None:
    text = (CONFIGS / "experiment1.toml").read_text()
    cut = text.split("[[robot.objects]]")
    # Drop the robot's cup (the second robot object).
    bad = "[[robot.objects]]".join([cut[0], cut[1], cut[3]])
    (tmp_path / "exp.toml").write_text(bad)
    with pytest.raises(ConfigError, match="the robot scene lacks the demonstrated object"):
        load_config(tmp_path / "exp.toml")


def test_unreadable_and_unknown(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read config"):
        load_config(tmp_path / "absent.toml")
    (tmp_path / "x.toml").write_text("format = [")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(tmp_path / "x.toml")
    with pytest.raises(ConfigError, match="no built-in config 'experiment9'"):
        builtin_config("experiment9")


MINI = """format = "partgrasp-experiment"
version = 1
name = "mini"
[[demonstration.objects]]
name = "table"
kind = "table"
[[steps]]
label = "A"
object = "table"
part = "PART"
relation = "on_ground"
[[demonstrations]]
order = ["A"]
[[robot.objects]]
name = "table"
kind = "table"
seed = 3
position = [0.55, 0.0]
"""


# Few grasps and a small baseline keep the pipeline tests short; the full sizes run in the
# examples (tests/python/test_examples.py) and benchmarks.
FEW_GRASPS = """[grasps]
per_part = 4
baseline = [12]
"""


def test_run_rejects_a_part_the_object_lacks(tmp_path: Path) -> None:
    from partgrasp.cli import main

    (tmp_path / "mini.toml").write_text(MINI.replace("PART", "handle"))
    from partgrasp.errors import InvalidInputError
    from partgrasp.experiments.runner import run_experiment

    with pytest.raises(InvalidInputError) as info:
        run_experiment(load_config(tmp_path / "mini.toml"), tmp_path / "out", pictures=False)
    assert ("step A: the demonstration scene's table (recognised as table) has no part tagged "
            "'handle'; its parts: leg, top") in str(info.value)
    assert main(["run", str(tmp_path / "mini.toml"), "--out", str(tmp_path / "o2"),
                 "--no-pictures", "-q"]) == 2


def test_run_writes_the_report(tmp_path: Path) -> None:
    import json

    from partgrasp.experiments.runner import run_experiment

    (tmp_path / "mini.toml").write_text(MINI.replace("PART", "leg") + FEW_GRASPS)
    report = run_experiment(load_config(tmp_path / "mini.toml"), tmp_path / "out", pictures=False)
    assert report.stages["perception"]["status"] == "done"
    data = json.loads((tmp_path / "out" / "report.json").read_text())
    assert [o["class"] for o in data["objects"]] == ["table", "table"]
    md = (tmp_path / "out" / "report.md").read_text()
    assert "| robot | table | table |" in md
    demo = report.stages["demonstration"]
    assert demo["status"] == "done"
    assert demo["demonstrations"][0]["actions"] == ["place table (by leg) on the ground"]
    assert demo["tpg_edges"] == [] and demo["linear_extensions"] == 1
    assert (tmp_path / "out" / "demo1_A.actions.json").is_file()
    # The Table I layout: one column per approach, the baseline's beside the part-based one.
    cols = data["phase_table"]["columns"]
    assert list(cols) == ["part_based", "baseline_12"]
    assert cols["part_based"]["grasps"] == "4 per part"
    assert cols["baseline_12"]["grasps"] == "12 per object"
    assert cols["baseline_12"]["segmentation_s"] is None
    assert "| phase | part based | baseline 12 |" in md
    gm = report.stages["grasp_maps"]["approaches"]
    assert gm["part_based"]["objects"]["table"]["on_demonstrated_parts"]["leg"] >= 4
    assert gm["baseline_12"]["objects"]["table"]["total"] == 12
    for approach in ("part_based", "baseline_12"):
        plan = report.stages["planning"]["approaches"][approach]
        assert plan["plan_status"] in {"success", "no_ik", "no_path", "infeasible", "timeout"}
        if plan["plan_status"] == "success":
            assert plan["steps"]["A"]["part_tag"] == "leg" or approach != "part_based"
        else:
            assert "action A" in plan["message"]
    assert (tmp_path / "out" / "plan.json").is_file()
    assert (tmp_path / "out" / "plan_baseline_12.json").is_file()
    assert data["phase_table"]["total_s"] > 0


def test_same_config_and_seed_give_the_same_report(tmp_path: Path) -> None:
    import json

    from partgrasp.experiments.runner import run_experiment, without_timings

    (tmp_path / "mini.toml").write_text(MINI.replace("PART", "leg") + FEW_GRASPS)
    reports = []
    for k in range(2):
        run_experiment(load_config(tmp_path / "mini.toml"), tmp_path / f"out{k}", pictures=False)
        reports.append({f: json.loads((tmp_path / f"out{k}" / f).read_text())
                        for f in ("report.json", "plan.json", "plan_baseline_12.json",
                                  "tpg.json", "demo1_A.actions.json")})
    first, second = (without_timings(r) for r in reports)
    assert first == second
    # Timings were present and were what was removed.
    assert reports[0]["report.json"]["stages"]["grasp_maps"]["seconds"] > 0


def test_unreachable_object_and_goal_are_reported_failures(tmp_path: Path) -> None:
    from partgrasp.experiments.runner import run_experiment

    # The robot's table 3 m away from the WAM (reach about 1 m): the action fails, named.
    far = MINI.replace("PART", "leg").replace("position = [0.55, 0.0]", "position = [3.0, 0.0]")
    (tmp_path / "far.toml").write_text(far + "[grasps]\nper_part = 4\nbaseline = []\n")
    report = run_experiment(load_config(tmp_path / "far.toml"), tmp_path / "o1", pictures=False)
    plan = report.stages["planning"]
    assert plan["plan_status"] in {"no_ik", "infeasible"}
    assert plan["status"].startswith("failed") and "action A" in plan["message"]
    # A reachable table but a goal on the floor out of reach: the placement fails, named.
    goal = (MINI.replace("PART", "leg") + "[robot.goals.A]\nposition = [0.0, 2.5]\n"
            + "[grasps]\nper_part = 4\nbaseline = []\n")
    (tmp_path / "goal.toml").write_text(goal)
    report = run_experiment(load_config(tmp_path / "goal.toml"), tmp_path / "o2", pictures=False)
    plan = report.stages["planning"]
    assert plan["plan_status"] in {"no_ik", "infeasible"}
    assert "action A" in plan["message"]


def test_shrec_variant_needs_its_data_folder(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"robot.objects\[0\] \(table\).mesh: names the data "
                                          r"folder \(\{data\}\); give it with --data DIR"):
        builtin_config("experiment1_shrec")
    with pytest.raises(ConfigError, match=r"robot.objects\[0\] \(table\).mesh: no such file"):
        builtin_config("experiment1_shrec", tmp_path)


def test_shrec_variant_puts_the_models_upright(tmp_path: Path) -> None:
    import numpy as np

    from conftest import shrec_path
    from partgrasp.experiments.runner import build_mesh, upright_rotation

    data = shrec_path(145).parents[1]
    cfg = builtin_config("experiment1_shrec", data)
    table = next(o for o in cfg.robot_objects if o.name == "table")
    mesh = build_mesh(table)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    assert lo[2] == pytest.approx(0.0, abs=1e-12) and hi[2] == pytest.approx(0.30)
    assert abs(lo[0] + hi[0]) < 1e-9 and abs(lo[1] + hi[1]) < 1e-9
    # The round top is up: the top 10 % of the height holds a disc wider than the legs' base.
    V = mesh.vertices
    top, foot = V[V[:, 2] > 0.9 * hi[2]], V[V[:, 2] < 0.1 * hi[2]]
    assert np.ptp(top[:, 0]) > 0.9 * np.ptp(V[:, 0]) and len(foot) < len(top)
    for up in ("+x", "-x", "+y", "-y", "+z", "-z"):
        R = upright_rotation(up)
        assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
        axis = {"x": 0, "y": 1, "z": 2}[up[1]]
        e = np.zeros(3)
        e[axis] = 1.0 if up[0] == "+" else -1.0
        assert np.allclose(R @ e, [0, 0, 1])


def test_mesh_object_keys_are_validated(tmp_path: Path) -> None:
    mesh = tmp_path / "t.off"
    mesh.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    text = MINI.replace("PART", "leg").replace('kind = "table"\nseed = 3',
                                               f'mesh = "{mesh}"\nup = "UP"')
    (tmp_path / "a.toml").write_text(text.replace("UP", "y"))
    with pytest.raises(ConfigError, match=r"robot.objects\[0\] \(table\).up: must be one of"):
        load_config(tmp_path / "a.toml")
    (tmp_path / "b.toml").write_text(text.replace("UP", "+y") + "")
    assert load_config(tmp_path / "b.toml").robot_objects[0].up == "+y"


# MINI's table, to be put inside a cup (TOML lets an array of tables go on after others).
IMPOSSIBLE = MINI.replace("PART", "leg").replace(
    'relation = "on_ground"', 'relation = "inside"\ntarget = "cup"') + """[[demonstration.objects]]
name = "cup"
kind = "cup"
position = [-0.26, -0.06]
[[robot.objects]]
name = "cup"
kind = "cup"
seed = 3
position = [0.50, 0.30]
[grasps]
per_part = 4
baseline = []
"""


def test_an_impossible_placement_is_a_reported_failure(tmp_path: Path) -> None:
    import json

    from partgrasp.experiments.runner import run_experiment

    # A table cannot go inside a cup: the demonstrator tries, the scene shows something else,
    # and the run reports that step as not performed instead of learning a wrong task.
    (tmp_path / "x.toml").write_text(IMPOSSIBLE)
    report = run_experiment(load_config(tmp_path / "x.toml"), tmp_path / "out", pictures=False)
    demo = report.stages["demonstration"]
    assert demo["status"] == "failed"
    assert demo["reason"].startswith("demonstration 1: step A (table by its leg, inside cup) "
                                     "was not performed: the scene shows")
    assert report.stages["planning"]["status"] == "skipped"
    data = json.loads((tmp_path / "out" / "report.json").read_text())
    assert data["phase_table"]["total_s"] is None
    assert "| demonstration | failed: demonstration 1: step A" in (
        tmp_path / "out" / "report.md").read_text()


def test_paper_tables_follow_the_experiment_a_config_reproduces() -> None:
    from partgrasp.experiments.runner import paper_table

    assert paper_table("experiment1_obstacles")["table"] == "I"
    t1 = paper_table("experiment1")["columns"]
    assert t1["part_based"]["grasp_maps_s"] == 39.0 and t1["baseline_270"]["planning_s"] == 81.0
    t2 = paper_table("experiment2_shrec")["columns"]
    assert t2["part_based"]["planning_s"] == 73.0 and t2["baseline_90"]["planning_s"] == "dnf"
    assert t2["baseline_90"]["segmentation_s"] is None
    assert paper_table("my_task") is None
