"""
WAM kinematics, IK, RRTConnect motion planning.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import partgrasp._core.collision
import typing
__all__: list[str] = ['CartesianRequest', 'IkRequest', 'IkResult', 'MotionRequest', 'MotionResult', 'N_JOINTS', 'PALM_Z', 'PlanStatus', 'PoseRequest', 'SHOULDER_HEIGHT', 'WamArm', 'WamWorld', 'hand_shapes', 'open_hand', 'plan_cartesian', 'plan_motion', 'plan_to_pose', 'solve_ik', 'wam_link_shapes']
class WamArm:
    """
    Barrett WAM 7-DoF kinematics (DH, Spong convention).
    """
    @staticmethod
    def dh_table() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Rows (a, α, d) of the DH table.
        """
    @staticmethod
    def home() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @staticmethod
    def lower_limits() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @staticmethod
    def ready() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @staticmethod
    def upper_limits() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def __init__(self, X_WB: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"] = ...) -> None:
        ...
    def fk(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        X_WH (= X_W7) for configuration q.
        """
    def jacobian(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def link_frames(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
        """
        X_W0 .. X_W7.
        """
    def within_limits(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> bool:
        ...
    @property
    def X_WB(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
class IkRequest:
    """
    Options of solve_ik.
    """
    def __init__(self) -> None:
        ...
    @property
    def X_WH(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @X_WH.setter
    def X_WH(self, arg1: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
    @property
    def damping(self) -> float:
        ...
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def distinct(self) -> float:
        ...
    @distinct.setter
    def distinct(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @initial.setter
    def initial(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        ...
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_solutions(self) -> int:
        ...
    @max_solutions.setter
    def max_solutions(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def orientation_tolerance(self) -> float:
        ...
    @orientation_tolerance.setter
    def orientation_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_tolerance(self) -> float:
        ...
    @position_tolerance.setter
    def position_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def restarts(self) -> int:
        ...
    @restarts.setter
    def restarts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class IkResult:
    """
    Distinct IK solutions, closest to `initial` first.
    """
    def success(self) -> bool:
        ...
    @property
    def attempts(self) -> int:
        ...
    @property
    def converged(self) -> int:
        ...
    @property
    def seconds(self) -> float:
        ...
    @property
    def solutions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class PlanStatus:
    """
    Outcome of a motion query.
    
    Members:
    
      success
    
      no_ik
    
      invalid_start
    
      invalid_goal
    
      no_path
    
      timeout
    """
    __members__: typing.ClassVar[dict[str, PlanStatus]]
    invalid_goal: typing.ClassVar[PlanStatus]
    invalid_start: typing.ClassVar[PlanStatus]
    no_ik: typing.ClassVar[PlanStatus]
    no_path: typing.ClassVar[PlanStatus]
    success: typing.ClassVar[PlanStatus]
    timeout: typing.ClassVar[PlanStatus]
    @typing.overload
    def __eq__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PlanStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class WamWorld:
    """
    The WAM and its hand in an FCL collision world.
    """
    def __init__(self, X_WB: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"] = ..., with_floor: bool = True) -> None:
        ...
    def add_box(self, name: str, size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], X_WO: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> int:
        ...
    def add_mesh(self, name: str, vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], X_WO: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> int:
        ...
    def attach(self, object: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def clearance(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> partgrasp._core.collision.DistanceResult:
        ...
    def contacts(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> list[partgrasp._core.collision.Contact]:
        ...
    def detach(self, object: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def first_invalid(self, path: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"], resolution: typing.SupportsFloat | typing.SupportsIndex) -> int:
        """
        Index of the first invalid segment of a (k, 7) path, -1 when all are valid.
        """
    def hand_free(self, X_WH: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"], joints: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], ignore: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> bool:
        """
        The hand alone (no arm) at X_WH with these joints touches no scene object outside `ignore`.
        """
    def is_valid(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> bool:
        """
        Within the joint limits and collision-free.
        """
    def set_configuration(self, q: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        ...
    def set_hand_joints(self, joints: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        ...
    def set_hand_object_allowed(self, object: typing.SupportsInt | typing.SupportsIndex, allowed: bool) -> None:
        ...
    def solve_ik(self, request: IkRequest) -> IkResult:
        """
        solve_ik keeping only collision-free solutions.
        """
    @property
    def arm(self) -> WamArm:
        ...
    @property
    def collision(self) -> partgrasp._core.collision.CollisionWorld:
        ...
    @property
    def hand_joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def hand_link(self) -> int:
        ...
    @property
    def n_checks(self) -> int:
        """
        Configurations tested by is_valid (and everything built on it) so far.
        """
class MotionRequest:
    """
    RRTConnect between two configurations.
    """
    goal: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]
    start: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]
    def __init__(self) -> None:
        ...
    @property
    def goals(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Alternative goals (k, 7); when not empty `goal` is ignored and the path ends at whichever is reached (MotionResult.goal_index).
        """
    @goals.setter
    def goals(self, arg1: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
    @property
    def max_checks(self) -> int:
        """
        RRTConnect's budget in configuration checks (0: none); load-independent.
        """
    @max_checks.setter
    def max_checks(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def resolution(self) -> float:
        ...
    @resolution.setter
    def resolution(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def simplify_rounds(self) -> int:
        ...
    @simplify_rounds.setter
    def simplify_rounds(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def simplify_time(self) -> float:
        ...
    @simplify_time.setter
    def simplify_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def time_limit(self) -> float:
        ...
    @time_limit.setter
    def time_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MotionResult:
    """
    Status, path (k, 7) and timings of a motion query.
    """
    def success(self) -> bool:
        ...
    @property
    def checks(self) -> int:
        ...
    @property
    def dense_check_ok(self) -> bool:
        ...
    @property
    def goal_index(self) -> int:
        ...
    @property
    def message(self) -> str:
        ...
    @property
    def path(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def raw_waypoints(self) -> int:
        ...
    @property
    def seconds_check(self) -> float:
        ...
    @property
    def seconds_plan(self) -> float:
        ...
    @property
    def seconds_simplify(self) -> float:
        ...
    @property
    def status(self) -> PlanStatus:
        ...
class PoseRequest:
    """
    Plan to a hand pose through collision-free IK.
    """
    ik: IkRequest
    motion: MotionRequest
    start: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]
    def __init__(self) -> None:
        ...
    @property
    def X_WH(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @X_WH.setter
    def X_WH(self, arg1: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
class CartesianRequest:
    """
    A straight-line hand motion.
    """
    start: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]
    def __init__(self) -> None:
        ...
    @property
    def X_WH_goal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @X_WH_goal.setter
    def X_WH_goal(self, arg1: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
    @property
    def max_joint_step(self) -> float:
        ...
    @max_joint_step.setter
    def max_joint_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def resolution(self) -> float:
        ...
    @resolution.setter
    def resolution(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step(self) -> float:
        ...
    @step.setter
    def step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
def hand_shapes(joints: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> list[partgrasp._core.collision.Shape]:
    """
    Collision shapes of the hand in H for (spread, θ1, θ2, θ3).
    """
def open_hand() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    The open hand the arm moves with when empty: spread 0, proximal links upright (pi/2).
    """
def plan_cartesian(world: WamWorld, request: CartesianRequest) -> MotionResult:
    """
    Straight-line hand motion by IK along the line.
    """
def plan_motion(world: WamWorld, request: MotionRequest) -> MotionResult:
    """
    RRTConnect + simplification + dense re-check.
    """
def plan_to_pose(world: WamWorld, request: PoseRequest) -> MotionResult:
    """
    Collision-free IK, then plan_motion to each solution.
    """
def solve_ik(arm: WamArm, request: IkRequest) -> IkResult:
    """
    Damped-least-squares IK with joint limits and random restarts.
    """
def wam_link_shapes() -> list[list[partgrasp._core.collision.Shape]]:
    """
    Collision shapes of links 0..7 in their DH frames.
    """
N_JOINTS: int = 7
PALM_Z: float = 0.076
SHOULDER_HEIGHT: float = 0.346
