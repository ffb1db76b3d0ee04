"""
Algorithm 1: the part-based grasp sampler.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import partgrasp._core.hand
import typing
__all__: list[str] = ['KeptGrasp', 'PartGraspStats', 'PartVoter', 'SamplerOptions', 'SupportPlane', 'WRIST_CYLINDER_RADIUS', 'WRIST_OFFSET', 'WRIST_SPHERE_RADIUS', 'part_frame', 'sample_part_grasps', 'support_margins']
class PartVoter:
    """
    The eq. (1)-(2) vote over a labelled surface sample (exact nearest neighbours).
    """
    def __init__(self, points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], labels: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]) -> None:
        ...
    def nearest(self, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> int:
        """
        Index of the nearest sample.
        """
    def vote(self, contacts: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"]) -> tuple[int, float]:
        """
        (winning part, its share of the votes) of contacts (c, 3).
        """
class SupportPlane:
    """
    A half-space the hand must stay in, object frame: normal . x <= offset for every hand point; `approach`: the open hand at the pregrasp and on the approach too (a pick pose), else the closed hand only.
    """
    approach: bool
    def __init__(self, normal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], offset: typing.SupportsFloat | typing.SupportsIndex, approach: bool = True) -> None:
        ...
    @property
    def normal(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @normal.setter
    def normal(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def offset(self) -> float:
        ...
    @offset.setter
    def offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SamplerOptions:
    """
    Sampling parameters of Algorithm 1.
    """
    support_predict: bool
    support_wrist: bool
    vote_stop: bool
    def __init__(self) -> None:
        ...
    @property
    def axis_fraction(self) -> float:
        ...
    @axis_fraction.setter
    def axis_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clearance(self) -> float:
        ...
    @clearance.setter
    def clearance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def end_approach_probability(self) -> float:
        ...
    @end_approach_probability.setter
    def end_approach_probability(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def junction_radius(self) -> float:
        ...
    @junction_radius.setter
    def junction_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def junction_reach(self) -> float:
        ...
    @junction_reach.setter
    def junction_reach(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def local_radius(self) -> float:
        ...
    @local_radius.setter
    def local_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_draws(self) -> int:
        ...
    @max_draws.setter
    def max_draws(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_offset(self) -> float:
        ...
    @max_offset.setter
    def max_offset(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_pre_proximal(self) -> float:
        ...
    @max_pre_proximal.setter
    def max_pre_proximal(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_spread(self) -> float:
        ...
    @max_spread.setter
    def max_spread(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_trials(self) -> int:
        ...
    @max_trials.setter
    def max_trials(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_pre_proximal(self) -> float:
        ...
    @min_pre_proximal.setter
    def min_pre_proximal(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def per_part(self) -> int:
        ...
    @per_part.setter
    def per_part(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pre_jitter(self) -> float:
        ...
    @pre_jitter.setter
    def pre_jitter(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def roll_deg(self) -> float:
        ...
    @roll_deg.setter
    def roll_deg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def support_tilt_deg(self) -> float:
        ...
    @support_tilt_deg.setter
    def support_tilt_deg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def supports(self) -> list[SupportPlane]:
        ...
    @supports.setter
    def supports(self, arg0: collections.abc.Sequence[SupportPlane]) -> None:
        ...
    @property
    def surface_probability(self) -> float:
        ...
    @surface_probability.setter
    def surface_probability(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def t_preshape_probability(self) -> float:
        ...
    @t_preshape_probability.setter
    def t_preshape_probability(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tilt_deg(self) -> float:
        ...
    @tilt_deg.setter
    def tilt_deg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def zero_offset_probability(self) -> float:
        ...
    @zero_offset_probability.setter
    def zero_offset_probability(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class KeptGrasp:
    """
    A force-closure grasp of Algorithm 1.
    """
    @property
    def offset(self) -> float:
        ...
    @property
    def result(self) -> partgrasp._core.hand.ClosingResult:
        ...
    @property
    def roll(self) -> float:
        ...
    @property
    def share(self) -> float:
        ...
    @property
    def surface_mode(self) -> bool:
        ...
class PartGraspStats:
    """
    Where the trials of one part ended.
    """
    def to_dict(self) -> dict:
        ...
def part_frame(points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"], float, float]:
    """
    (centroid (3,), axes (3, 3) columns e1 e2 e3, half length, radius).
    """
def sample_part_grasps(simulator: partgrasp._core.hand.GraspSimulator, voter: PartVoter, part: typing.SupportsInt | typing.SupportsIndex, vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], sample_points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], sample_normals: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], options: SamplerOptions, seed: typing.SupportsInt | typing.SupportsIndex) -> tuple[list[KeptGrasp], PartGraspStats]:
    """
    Algorithm 1 for one part: (kept grasps, stats). The GIL is released.
    """
def support_margins(X_OH: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], joints: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], distal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], supports: collections.abc.Sequence[SupportPlane], approach_only: bool = False, wrist: bool = True) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    Per hand pose X_OH (n, 4, 4) with joints (n, 4) and distal angles (n, 3): the smallest margin offset - normal . x over the supports (or the approach supports only), (n,); negative where the hand crosses one, +inf for none.
    """
WRIST_CYLINDER_RADIUS: float = 0.045
WRIST_OFFSET: float = 0.06
WRIST_SPHERE_RADIUS: float = 0.05
