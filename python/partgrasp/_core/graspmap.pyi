"""
Algorithm 1: the part-based grasp sampler.
"""
from __future__ import annotations
import numpy
import numpy.typing
import partgrasp._core.hand
import typing
__all__: list[str] = ['KeptGrasp', 'PartGraspStats', 'PartVoter', 'SamplerOptions', 'part_frame', 'sample_part_grasps']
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
class SamplerOptions:
    """
    Sampling parameters of Algorithm 1.
    """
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
    def local_radius(self) -> float:
        ...
    @local_radius.setter
    def local_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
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
