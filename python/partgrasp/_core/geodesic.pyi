"""
Geodesic distances and the integral geodesic μ.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BaseSampling', 'DijkstraGeodesicSolver', 'GeodesicMethod', 'GeodesicSolver', 'HeatGeodesicSolver', 'IntegralGeodesicOptions', 'IntegralGeodesicResult', 'geodesic_distance', 'integral_geodesic', 'vertex_areas']
class GeodesicMethod:
    """
    Geodesic distance algorithm.
    
    Members:
    
      heat
    
      dijkstra
    
      fast_marching
    
      fast_marching_idt
    """
    __members__: typing.ClassVar[dict[str, GeodesicMethod]]
    dijkstra: typing.ClassVar[GeodesicMethod]
    fast_marching: typing.ClassVar[GeodesicMethod]
    fast_marching_idt: typing.ClassVar[GeodesicMethod]
    heat: typing.ClassVar[GeodesicMethod]
    @typing.overload
    def __eq__(self, other: GeodesicMethod) -> bool:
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
    def __ne__(self, other: GeodesicMethod) -> bool:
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
class BaseSampling:
    """
    How the base vertices of μ are chosen.
    
    Members:
    
      farthest_point
    
      area_uniform
    """
    __members__: typing.ClassVar[dict[str, BaseSampling]]
    area_uniform: typing.ClassVar[BaseSampling]
    farthest_point: typing.ClassVar[BaseSampling]
    @typing.overload
    def __eq__(self, other: BaseSampling) -> bool:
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
    def __ne__(self, other: BaseSampling) -> bool:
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
class GeodesicSolver:
    """
    Geodesic distances from source vertices.
    """
    @typing.overload
    def distance(self, source: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Distances from one source vertex.
        """
    @typing.overload
    def distance(self, sources: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Distances to the nearest of several source vertices.
        """
    def method(self) -> GeodesicMethod:
        ...
    def n_vertices(self) -> int:
        ...
class HeatGeodesicSolver(GeodesicSolver):
    """
    Heat-method geodesics (CGAL).
    """
    def __init__(self, vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], intrinsic_delaunay: bool = True, max_edge_ratio: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def intrinsic_delaunay(self) -> bool:
        ...
    def max_edge_ratio(self) -> float:
        ...
class DijkstraGeodesicSolver(GeodesicSolver):
    """
    Dijkstra / fast-marching geodesics.
    """
    def __init__(self, vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], triangle_updates: bool = False, unfold_obtuse: bool = True, intrinsic_delaunay: bool = False) -> None:
        ...
    def intrinsic_delaunay(self) -> bool:
        ...
    def intrinsic_flips(self) -> int:
        ...
    def refused_flips(self) -> int:
        ...
    def triangle_updates(self) -> bool:
        ...
    def unfold_obtuse(self) -> bool:
        ...
class IntegralGeodesicOptions:
    """
    Options of integral_geodesic.
    """
    method: GeodesicMethod
    sampling: BaseSampling
    unfold_obtuse: bool
    def __init__(self) -> None:
        ...
    @property
    def heat_max_edge_ratio(self) -> float:
        ...
    @heat_max_edge_ratio.setter
    def heat_max_edge_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n_bases(self) -> int:
        ...
    @n_bases.setter
    def n_bases(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class IntegralGeodesicResult:
    """
    μ and how it was obtained.
    """
    @property
    def base_areas(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def bases(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def mu(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def mu_raw(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def seconds_distances(self) -> float:
        ...
    @property
    def seconds_factorize(self) -> float:
        ...
    @property
    def seconds_total(self) -> float:
        ...
def geodesic_distance(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], sources: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], method: GeodesicMethod = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    One-off distances to the nearest source.
    """
def integral_geodesic(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], options: IntegralGeodesicOptions = ...) -> IntegralGeodesicResult:
    """
    The integral geodesic function of Hilaga et al., normalised to [0, 1].
    """
def vertex_areas(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    One third of the incident face areas per vertex.
    """
