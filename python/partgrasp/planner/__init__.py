"""Part-based manipulation planning for the WAM arm and the BarrettHand (paper §IV-C).

>>> from partgrasp.planner import experiment1, plan_task, stand_in_grasp_maps
>>> scene, tpg = experiment1()                       # cup, table, chair; TPG {(A1, B1)}
>>> result = plan_task(scene, tpg, stand_in_grasp_maps(scene, per_part=20))
>>> result.status, result.sequence                  # doctest: +SKIP
('success', ('A1', 'B1', 'C1'))

The compiled pieces (WAM kinematics, IK, the FCL collision world, RRTConnect) are in
``partgrasp._core.planning`` and ``partgrasp._core.collision``.
"""

from __future__ import annotations

from partgrasp.planner.experiment_plan import (
    ExperimentPlan,
    GraspMapSource,
    plan_experiment,
    scene_grasp_maps,
)
from partgrasp.planner.experiments import (
    StandInGraspMap,
    experiment1,
    experiment1_paths,
    stand_in_grasp_maps,
)
from partgrasp.planner.grasps import (
    GraspBlock,
    GraspBlockArrays,
    ObjectGraspMap,
    as_block,
    stand_in_block,
)
from partgrasp.planner.manipulation import (
    STATUSES,
    PlanRequest,
    PlanResult,
    Segment,
    Step,
    goal_poses,
    plan_task,
    recheck,
)
from partgrasp.planner.scene import Goal, Obstacle, Scene, SceneObject, load_scene, scene_from_dict
from partgrasp.planner.tpg import TaskGraph, as_task_graph, load_tpg

__all__ = [
    "STATUSES",
    "ExperimentPlan",
    "Goal",
    "GraspBlock",
    "GraspBlockArrays",
    "GraspMapSource",
    "ObjectGraspMap",
    "Obstacle",
    "PlanRequest",
    "PlanResult",
    "Scene",
    "SceneObject",
    "Segment",
    "StandInGraspMap",
    "Step",
    "TaskGraph",
    "as_block",
    "as_task_graph",
    "experiment1",
    "experiment1_paths",
    "goal_poses",
    "load_scene",
    "load_tpg",
    "plan_experiment",
    "plan_task",
    "recheck",
    "scene_from_dict",
    "scene_grasp_maps",
    "stand_in_block",
    "stand_in_grasp_maps",
]
