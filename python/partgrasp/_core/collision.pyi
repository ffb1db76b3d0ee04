"""
FCL collision world: scene objects, robot links, attachments.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['CollisionWorld', 'Contact', 'DistanceResult', 'Shape']
class Shape:
    """
    A primitive shape of a robot link, posed in the link frame.
    """
    class Kind:
        """
        Members:
        
          box
        
          sphere
        
          capsule
        
          cylinder
        """
        __members__: typing.ClassVar[dict[str, Shape.Kind]]
        box: typing.ClassVar[Shape.Kind]
        capsule: typing.ClassVar[Shape.Kind]
        cylinder: typing.ClassVar[Shape.Kind]
        sphere: typing.ClassVar[Shape.Kind]
        @typing.overload
        def __eq__(self, other: Shape.Kind) -> bool:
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
        def __ne__(self, other: Shape.Kind) -> bool:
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
    @staticmethod
    def box(size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], X_LS: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> Shape:
        ...
    @staticmethod
    def capsule(radius: typing.SupportsFloat | typing.SupportsIndex, a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> Shape:
        ...
    @staticmethod
    def cylinder(radius: typing.SupportsFloat | typing.SupportsIndex, a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> Shape:
        ...
    @staticmethod
    def sphere(radius: typing.SupportsFloat | typing.SupportsIndex, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> Shape:
        ...
    @property
    def X_LS(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def kind(self) -> Shape.Kind:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class Contact:
    """
    A colliding pair, by name ('link:hand', 'object:cup').
    """
    def __repr__(self) -> str:
        ...
    @property
    def first(self) -> str:
        ...
    @property
    def second(self) -> str:
        ...
class DistanceResult:
    """
    The closest checked pair.
    """
    @property
    def distance(self) -> float:
        ...
    @property
    def first(self) -> str:
        ...
    @property
    def point_first(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def point_second(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def second(self) -> str:
        ...
class CollisionWorld:
    """
    FCL collision world: scene objects, robot links, attachments.
    """
    def __init__(self) -> None:
        ...
    def add_box(self, name: str, size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], X_WO: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> int:
        ...
    def add_link(self, name: str, shapes: collections.abc.Sequence[Shape]) -> int:
        ...
    def add_mesh(self, name: str, vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], X_WO: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> int:
        ...
    def attach(self, object: typing.SupportsInt | typing.SupportsIndex, link: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def attached_link(self, object: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def contacts(self) -> list[Contact]:
        """
        Every colliding checked pair.
        """
    def detach(self, object: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def distance(self) -> DistanceResult:
        ...
    def in_collision(self) -> bool:
        ...
    def link_id(self, name: str) -> int:
        ...
    def link_name(self, id: typing.SupportsInt | typing.SupportsIndex) -> str:
        ...
    def link_pose(self, link: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    def n_links(self) -> int:
        ...
    def n_objects(self) -> int:
        ...
    def object_collides_at(self, object: typing.SupportsInt | typing.SupportsIndex, X_WO: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"], ignore: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> bool:
        """
        Would the object at X_WO hit another enabled, unattached object outside `ignore`?
        """
    def object_id(self, name: str) -> int:
        ...
    def object_name(self, id: typing.SupportsInt | typing.SupportsIndex) -> str:
        ...
    def object_pose(self, id: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    def set_link_object_allowed(self, link: typing.SupportsInt | typing.SupportsIndex, object: typing.SupportsInt | typing.SupportsIndex, allowed: bool) -> None:
        ...
    def set_link_pair_allowed(self, a: typing.SupportsInt | typing.SupportsIndex, b: typing.SupportsInt | typing.SupportsIndex, allowed: bool) -> None:
        ...
    def set_link_pose(self, link: typing.SupportsInt | typing.SupportsIndex, X_WL: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
    def set_link_shapes(self, link: typing.SupportsInt | typing.SupportsIndex, shapes: collections.abc.Sequence[Shape]) -> None:
        ...
    def set_object_enabled(self, id: typing.SupportsInt | typing.SupportsIndex, enabled: bool) -> None:
        ...
    def set_object_pair_allowed(self, a: typing.SupportsInt | typing.SupportsIndex, b: typing.SupportsInt | typing.SupportsIndex, allowed: bool) -> None:
        ...
    def set_object_pose(self, id: typing.SupportsInt | typing.SupportsIndex, X_WO: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
    def shapes_collide(self, shapes: collections.abc.Sequence[Shape], X_WL: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"], ignore: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> bool:
        """
        Would `shapes` at X_WL hit an enabled, unattached object outside `ignore`? (no links)
        """
