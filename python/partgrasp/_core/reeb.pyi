"""
Reeb graphs and part segmentation.
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BoundaryRefinement', 'DualGraph', 'Part', 'PartEdge', 'PartOptions', 'PartSegmentation', 'ReebEdge', 'ReebGraph', 'ReebNode', 'build_reeb_graph', 'cut_capacities', 'dual_graph', 'refine_boundaries', 'segment_parts']
class ReebNode:
    """
    A connected component of one level band.
    """
    @property
    def area(self) -> float:
        ...
    @property
    def centroid(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @property
    def f_max(self) -> float:
        ...
    @property
    def f_min(self) -> float:
        ...
    @property
    def level(self) -> int:
        ...
    @property
    def vertices(self) -> list[int]:
        ...
class ReebEdge:
    """
    Adjacency between components of neighbouring bands.
    """
    @property
    def boundary_length(self) -> float:
        ...
    @property
    def lower(self) -> int:
        ...
    @property
    def upper(self) -> int:
        ...
class ReebGraph:
    """
    Reeb graph of a function at L levels.
    """
    @property
    def edges(self) -> list[ReebEdge]:
        ...
    @property
    def face_node(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def isoline_edge(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def isoline_length(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def isoline_points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def levels(self) -> int:
        ...
    @property
    def nodes(self) -> list[ReebNode]:
        ...
    @property
    def piece_area(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def piece_face(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def piece_node(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def vertex_node(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def vertex_value(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class PartOptions:
    """
    Merge-filter options.
    """
    concavity_along_levels: bool
    concavity_to_narrowest: bool
    flat_merge_keeps_tips_apart: bool
    junction_cut_attribute: bool
    junction_cut_curve_length: bool
    junction_cut_once: bool
    junction_cut_own_part: bool
    junction_cut_refused_on_cut: bool
    junction_cut_sequential: bool
    junction_cut_small_parts: bool
    merge_follows_continuations: bool
    merge_one_level_parts: bool
    merge_starts_part: bool
    narrowing_elongation: bool
    resolve_loop_crossings: bool
    splits_count_absorbed: bool
    def __init__(self) -> None:
        ...
    @property
    def concavity_girth_exponent(self) -> float:
        ...
    @concavity_girth_exponent.setter
    def concavity_girth_exponent(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def concavity_radius(self) -> float:
        ...
    @concavity_radius.setter
    def concavity_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def concavity_threshold(self) -> float:
        ...
    @concavity_threshold.setter
    def concavity_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def concavity_window(self) -> int:
        ...
    @concavity_window.setter
    def concavity_window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def dominance_ratio(self) -> float:
        ...
    @dominance_ratio.setter
    def dominance_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def junction_cut_band_width(self) -> float:
        ...
    @junction_cut_band_width.setter
    def junction_cut_band_width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def junction_cut_convex_eta(self) -> float:
        ...
    @junction_cut_convex_eta.setter
    def junction_cut_convex_eta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_part_area(self) -> float:
        ...
    @min_part_area.setter
    def min_part_area(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def narrowing_ratio(self) -> float:
        ...
    @narrowing_ratio.setter
    def narrowing_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def thin_wall_bridge_thickness(self) -> float:
        ...
    @thin_wall_bridge_thickness.setter
    def thin_wall_bridge_thickness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def thin_wall_share(self) -> float:
        ...
    @thin_wall_share.setter
    def thin_wall_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def thin_wall_thickness(self) -> float:
        ...
    @thin_wall_thickness.setter
    def thin_wall_thickness(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tip_persistence(self) -> float:
        ...
    @tip_persistence.setter
    def tip_persistence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Part:
    """
    A part: Reeb nodes between critical nodes.
    """
    @property
    def area(self) -> float:
        ...
    @property
    def centroid(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @property
    def extents(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @property
    def f_max(self) -> float:
        ...
    @property
    def f_min(self) -> float:
        ...
    @property
    def n_vertices(self) -> int:
        ...
    @property
    def nodes(self) -> list[int]:
        ...
    @property
    def principal_axis(self) -> typing.Annotated[list[float], "FixedSize(3)"]:
        ...
    @property
    def relative_area(self) -> float:
        ...
class PartEdge:
    """
    Adjacency between parts.
    """
    @property
    def a(self) -> int:
        ...
    @property
    def b(self) -> int:
        ...
    @property
    def boundary_length(self) -> float:
        ...
    @property
    def junctions(self) -> int:
        ...
class PartSegmentation:
    """
    Parts, labels and the part graph.
    """
    @property
    def edges(self) -> list[PartEdge]:
        ...
    @property
    def face_part(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def merge_log(self) -> list[str]:
        ...
    @property
    def merged_flat_junctions(self) -> int:
        ...
    @property
    def merged_small_parts(self) -> int:
        ...
    @property
    def merged_thin_walls(self) -> int:
        ...
    @property
    def node_part(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def parts(self) -> list[Part]:
        ...
    @property
    def vertex_part(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
class DualGraph:
    """
    Interior edges as arcs between their two faces.
    """
    @property
    def ang_dist(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def centroid_dist(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def edge_v(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 2]"]:
        ...
    @property
    def face_a(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def face_b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def length(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class BoundaryRefinement:
    """
    What refine_boundaries did.
    """
    @property
    def face_labels(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
        ...
    @property
    def log(self) -> list[str]:
        ...
    @property
    def moved_faces(self) -> int:
        ...
def build_reeb_graph(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], levels: typing.SupportsInt | typing.SupportsIndex) -> ReebGraph:
    """
    Reeb graph of a per-vertex function; see partgrasp.segmentation.
    """
def cut_capacities(graph: DualGraph) -> typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"]:
    """
    Integer minimum-cut capacity of every dual arc; see partgrasp.boundaries.
    """
def dual_graph(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], convex_eta: typing.SupportsFloat | typing.SupportsIndex = 0.03) -> DualGraph:
    """
    Dual graph with Katz & Tal angular distances; see partgrasp.boundaries.dual_graph.
    """
def refine_boundaries(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], face_labels: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 1]"], band_width: typing.SupportsFloat | typing.SupportsIndex = 1.5, convex_eta: typing.SupportsFloat | typing.SupportsIndex = 0.03, max_band_share: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> BoundaryRefinement:
    """
    Minimum-cut boundary refinement; see partgrasp.boundaries.refine_boundaries.
    """
def segment_parts(vertices: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]", "flags.c_contiguous"], faces: typing.Annotated[numpy.typing.NDArray[numpy.int64], "[m, 3]", "flags.c_contiguous"], graph: ReebGraph, options: PartOptions) -> PartSegmentation:
    """
    Merge filter from Reeb nodes to parts.
    """
