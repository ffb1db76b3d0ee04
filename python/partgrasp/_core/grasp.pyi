"""
Wrench-space grasp quality (force closure, ε, volume).
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Quality', 'evaluate_contacts', 'primitive_wrenches', 'wrench_hull_quality']
class Quality:
    """
    Force closure, Ferrari–Canny ε (L1) and hull volume.
    """
    def __bool__(self) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def epsilon(self) -> float:
        ...
    @property
    def force_closure(self) -> bool:
        ...
    @property
    def hull(self) -> int:
        ...
    @property
    def n_wrenches(self) -> int:
        ...
    @property
    def rank(self) -> int:
        ...
    @property
    def stage(self) -> int:
        ...
    @property
    def volume(self) -> float:
        ...
def evaluate_contacts(points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], normals: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], friction: typing.SupportsFloat | typing.SupportsIndex = 0.4, cone_edges: typing.SupportsInt | typing.SupportsIndex = 8, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., torque_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Quality:
    """
    Quality of a contact set (inward normals).
    """
def primitive_wrenches(points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], normals: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], friction: typing.SupportsFloat | typing.SupportsIndex = 0.4, cone_edges: typing.SupportsInt | typing.SupportsIndex = 8, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ..., torque_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Primitive wrenches (k, 6) of friction-cone edges.
    """
def wrench_hull_quality(wrenches: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]", "flags.c_contiguous"], separation_iterations: typing.SupportsInt | typing.SupportsIndex = 1000, qhull: bool = False) -> Quality:
    """
    Quality of the convex hull of (k, 6) wrenches (separation_iterations of the exact rejection before the 6-D hull; 0: the hull alone, the same outcome; qhull: qhull's hull, not partgrasp's verified one).
    """
