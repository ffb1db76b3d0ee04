"""
BarrettHand kinematics and closing on Bullet.
"""
from __future__ import annotations
import numpy
import numpy.typing
import partgrasp._core.grasp
import typing
__all__: list[str] = ['A1', 'A2', 'A3', 'AW', 'ClosingOptions', 'ClosingResult', 'ClosingStatus', 'D3', 'DISTAL_MAX', 'DISTAL_OFFSET', 'DISTAL_RATIO', 'GraspSimulator', 'KNUCKLE_HEIGHT', 'Link', 'N_LINKS', 'PALM_DIAMETER', 'PALM_Z', 'PROXIMAL_MAX', 'SPREAD_MAX', 'check_joints', 'clamp_joints', 'collision_boxes', 'coupled_distal', 'fingertip', 'knuckle_frame', 'link_name', 'urdf']
class Link:
    """
    BarrettHand links in collision_boxes() order.
    
    Members:
    
      palm
    
      f1_proximal
    
      f1_distal
    
      f2_proximal
    
      f2_distal
    
      f3_proximal
    
      f3_distal
    """
    __members__: typing.ClassVar[dict[str, Link]]
    f1_distal: typing.ClassVar[Link]
    f1_proximal: typing.ClassVar[Link]
    f2_distal: typing.ClassVar[Link]
    f2_proximal: typing.ClassVar[Link]
    f3_distal: typing.ClassVar[Link]
    f3_proximal: typing.ClassVar[Link]
    palm: typing.ClassVar[Link]
    @typing.overload
    def __eq__(self, other: Link) -> bool:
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
    def __ne__(self, other: Link) -> bool:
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
class ClosingOptions:
    """
    Options of approach and closing.
    """
    bullet_candidates: bool
    evaluate_quality: bool
    def __init__(self) -> None:
        ...
    @property
    def angle_step(self) -> float:
        ...
    @angle_step.setter
    def angle_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def angle_tolerance(self) -> float:
        ...
    @angle_tolerance.setter
    def angle_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def approach_step(self) -> float:
        ...
    @approach_step.setter
    def approach_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def approach_tolerance(self) -> float:
        ...
    @approach_tolerance.setter
    def approach_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def contact_distance(self) -> float:
        ...
    @contact_distance.setter
    def contact_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def contact_merge(self) -> float:
        ...
    @contact_merge.setter
    def contact_merge(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_approach(self) -> float:
        ...
    @max_approach.setter
    def max_approach(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_contacts_per_link(self) -> int:
        ...
    @max_contacts_per_link.setter
    def max_contacts_per_link(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ClosingStatus:
    """
    How an approach-and-close trial ended.
    
    Members:
    
      closed
    
      no_contact
    
      start_in_collision
    
      stopped
    """
    __members__: typing.ClassVar[dict[str, ClosingStatus]]
    closed: typing.ClassVar[ClosingStatus]
    no_contact: typing.ClassVar[ClosingStatus]
    start_in_collision: typing.ClassVar[ClosingStatus]
    stopped: typing.ClassVar[ClosingStatus]
    @typing.overload
    def __eq__(self, other: ClosingStatus) -> bool:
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
    def __ne__(self, other: ClosingStatus) -> bool:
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
class ClosingResult:
    """
    Outcome of one approach-and-close trial.
    """
    @property
    def X_OH(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def breakaway(self) -> typing.Annotated[list[bool], "FixedSize(3)"]:
        ...
    @property
    def contact_distances(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def contact_faces(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def contact_links(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def contact_normals(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def contact_points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def distal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def finger_contact(self) -> typing.Annotated[list[bool], "FixedSize(3)"]:
        ...
    @property
    def joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        ...
    @property
    def joints_pre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        ...
    @property
    def n_contacts(self) -> int:
        ...
    @property
    def n_queries(self) -> int:
        ...
    @property
    def quality(self) -> partgrasp._core.grasp.Quality:
        ...
    @property
    def standoff(self) -> float:
        ...
    @property
    def status(self) -> ClosingStatus:
        ...
class GraspSimulator:
    """
    An object in a Bullet collision world, for approach and closing.
    """
    def __init__(self, vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], options: ClosingOptions = ..., friction: typing.SupportsFloat | typing.SupportsIndex = 0.4, cone_edges: typing.SupportsInt | typing.SupportsIndex = 8, torque_scale: typing.SupportsFloat | typing.SupportsIndex = 0.0, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] | None = None) -> None:
        ...
    def close(self, X_OH: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], joints_pre: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> ClosingResult:
        """
        Close at a fixed pose and evaluate.
        """
    def contacts(self, X_OH: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], distal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] | None = None, max_distance: typing.SupportsFloat | typing.SupportsIndex | None = None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]]:
        """
        Contacts of the hand at a fixed configuration: (points (c, 3), inward normals (c, 3), links (c,)); links within max_distance (default: the closing's contact_distance).
        """
    def in_collision(self, X_OH: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], distal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] | None = None) -> bool:
        """
        Whether the hand touches the object.
        """
    def raycast(self, origins: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], directions: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], max_length: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]]:
        """
        First hits of n rays: (hit (n,), points (n, 3), outward normals (n, 3), faces (n,)).
        """
    def simulate(self, X_OH_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], joints_pre: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], offset: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> ClosingResult:
        """
        Approach along +z_H, back off offset, close, evaluate.
        """
    def simulate_batch(self, X_OH_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], joints_pre: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], offsets: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> list[ClosingResult]:
        """
        simulate() for n trials: (n, 4, 4), (n, 4), (n,).
        """
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def cone_edges(self) -> int:
        ...
    @property
    def friction(self) -> float:
        ...
    @property
    def torque_scale(self) -> float:
        ...
def check_joints(joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> None:
    """
    Raise unless joints are within limits.
    """
def clamp_joints(joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
    """
    Clamp joints into their limits.
    """
def collision_boxes(joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], distal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] | None = None) -> list:
    """
    Seven (link, X_HB (4, 4), half_extents (3,)) tuples.
    """
def coupled_distal(joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Distal angles θ/3 + 42° (3,).
    """
def fingertip(finger: typing.SupportsInt | typing.SupportsIndex, spread: typing.SupportsFloat | typing.SupportsIndex, theta: typing.SupportsFloat | typing.SupportsIndex, phi: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Fingertip point in H (3,).
    """
def knuckle_frame(finger: typing.SupportsInt | typing.SupportsIndex, spread: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    Knuckle frame of a finger in H (4, 4).
    """
def link_name(link: typing.SupportsInt | typing.SupportsIndex) -> str:
    """
    Name of a link index.
    """
def urdf() -> str:
    """
    URDF of the hand.
    """
A1: float = 0.05
A2: float = 0.07
A3: float = 0.05
AW: float = 0.025
D3: float = 0.0095
DISTAL_MAX: float = 1.5475252701016387
DISTAL_OFFSET: float = 0.7330382858376184
DISTAL_RATIO: float = 0.3333333333333333
KNUCKLE_HEIGHT: float = 0.008
N_LINKS: int = 7
PALM_DIAMETER: float = 0.089
PALM_Z: float = 0.076
PROXIMAL_MAX: float = 2.443460952792061
SPREAD_MAX: float = 3.141592653589793
