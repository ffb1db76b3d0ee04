// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/reeb/boundaries.hpp"
#include "partgrasp/reeb/reeb_graph.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::reeb;

void bind_reeb(py::module_& m) {
  py::class_<ReebNode>(m, "ReebNode", "A connected component of one level band.")
      .def_readonly("level", &ReebNode::level)
      .def_readonly("f_min", &ReebNode::f_min)
      .def_readonly("f_max", &ReebNode::f_max)
      .def_readonly("area", &ReebNode::area)
      .def_readonly("centroid", &ReebNode::centroid)
      .def_readonly("vertices", &ReebNode::vertices);

  py::class_<ReebEdge>(m, "ReebEdge", "Adjacency between components of neighbouring bands.")
      .def_readonly("lower", &ReebEdge::lower)
      .def_readonly("upper", &ReebEdge::upper)
      .def_readonly("boundary_length", &ReebEdge::boundary_length);

  py::class_<ReebGraph>(m, "ReebGraph", "Reeb graph of a function at L levels.")
      .def_readonly("levels", &ReebGraph::levels)
      .def_readonly("nodes", &ReebGraph::nodes)
      .def_readonly("edges", &ReebGraph::edges)
      .def_readonly("vertex_value", &ReebGraph::vertex_value)
      .def_readonly("vertex_node", &ReebGraph::vertex_node)
      .def_readonly("face_node", &ReebGraph::face_node)
      .def_readonly("piece_face", &ReebGraph::piece_face)
      .def_readonly("piece_node", &ReebGraph::piece_node)
      .def_readonly("piece_area", &ReebGraph::piece_area)
      .def_readonly("isoline_points", &ReebGraph::isoline_points)
      .def_readonly("isoline_length", &ReebGraph::isoline_length)
      .def_readonly("isoline_edge", &ReebGraph::isoline_edge);

  m.def("build_reeb_graph", &build_reeb_graph, py::arg("vertices"), py::arg("faces"), py::arg("f"),
        py::arg("levels"), py::call_guard<py::gil_scoped_release>(),
        "Reeb graph of a per-vertex function; see partgrasp.segmentation.");

  py::class_<PartOptions>(m, "PartOptions", "Merge-filter options.")
      .def(py::init<>())
      .def_readwrite("min_part_area", &PartOptions::min_part_area)
      .def_readwrite("dominance_ratio", &PartOptions::dominance_ratio)
      .def_readwrite("concavity_threshold", &PartOptions::concavity_threshold)
      .def_readwrite("concavity_window", &PartOptions::concavity_window)
      .def_readwrite("concavity_along_levels", &PartOptions::concavity_along_levels)
      .def_readwrite("concavity_radius", &PartOptions::concavity_radius)
      .def_readwrite("thin_wall_share", &PartOptions::thin_wall_share)
      .def_readwrite("thin_wall_thickness", &PartOptions::thin_wall_thickness)
      .def_readwrite("merge_starts_part", &PartOptions::merge_starts_part)
      .def_readwrite("concavity_to_narrowest", &PartOptions::concavity_to_narrowest)
      .def_readwrite("concavity_girth_exponent", &PartOptions::concavity_girth_exponent)
      .def_readwrite("merge_follows_continuations", &PartOptions::merge_follows_continuations)
      .def_readwrite("flat_merge_keeps_tips_apart", &PartOptions::flat_merge_keeps_tips_apart)
      .def_readwrite("tip_persistence", &PartOptions::tip_persistence)
      .def_readwrite("splits_count_absorbed", &PartOptions::splits_count_absorbed)
      .def_readwrite("narrowing_ratio", &PartOptions::narrowing_ratio)
      .def_readwrite("narrowing_elongation", &PartOptions::narrowing_elongation)
      .def_readwrite("merge_one_level_parts", &PartOptions::merge_one_level_parts)
      .def_readwrite("thin_wall_bridge_thickness", &PartOptions::thin_wall_bridge_thickness)
      .def_readwrite("resolve_loop_crossings", &PartOptions::resolve_loop_crossings)
      .def_readwrite("junction_cut_band_width", &PartOptions::junction_cut_band_width)
      .def_readwrite("junction_cut_convex_eta", &PartOptions::junction_cut_convex_eta)
      .def_readwrite("junction_cut_attribute", &PartOptions::junction_cut_attribute)
      .def_readwrite("junction_cut_sequential", &PartOptions::junction_cut_sequential)
      .def_readwrite("junction_cut_refused_on_cut", &PartOptions::junction_cut_refused_on_cut)
      .def_readwrite("junction_cut_own_part", &PartOptions::junction_cut_own_part)
      .def_readwrite("junction_cut_curve_length", &PartOptions::junction_cut_curve_length)
      .def_readwrite("junction_cut_small_parts", &PartOptions::junction_cut_small_parts)
      .def_readwrite("junction_cut_once", &PartOptions::junction_cut_once);

  py::class_<Part>(m, "Part", "A part: Reeb nodes between critical nodes.")
      .def_readonly("nodes", &Part::nodes)
      .def_readonly("area", &Part::area)
      .def_readonly("relative_area", &Part::relative_area)
      .def_readonly("f_min", &Part::f_min)
      .def_readonly("f_max", &Part::f_max)
      .def_readonly("centroid", &Part::centroid)
      .def_readonly("principal_axis", &Part::principal_axis)
      .def_readonly("extents", &Part::extents)
      .def_readonly("n_vertices", &Part::n_vertices);

  py::class_<PartEdge>(m, "PartEdge", "Adjacency between parts.")
      .def_readonly("a", &PartEdge::a)
      .def_readonly("b", &PartEdge::b)
      .def_readonly("junctions", &PartEdge::junctions)
      .def_readonly("boundary_length", &PartEdge::boundary_length);

  py::class_<PartSegmentation>(m, "PartSegmentation", "Parts, labels and the part graph.")
      .def_readonly("node_part", &PartSegmentation::node_part)
      .def_readonly("vertex_part", &PartSegmentation::vertex_part)
      .def_readonly("face_part", &PartSegmentation::face_part)
      .def_readonly("parts", &PartSegmentation::parts)
      .def_readonly("edges", &PartSegmentation::edges)
      .def_readonly("merged_small_parts", &PartSegmentation::merged_small_parts)
      .def_readonly("merged_flat_junctions", &PartSegmentation::merged_flat_junctions)
      .def_readonly("merged_thin_walls", &PartSegmentation::merged_thin_walls)
      .def_readonly("merge_log", &PartSegmentation::merge_log);

  m.def("segment_parts", &segment_parts, py::arg("vertices"), py::arg("faces"), py::arg("graph"),
        py::arg("options"), py::call_guard<py::gil_scoped_release>(),
        "Merge filter from Reeb nodes to parts.");
  py::class_<DualGraph>(m, "DualGraph", "Interior edges as arcs between their two faces.")
      .def_readonly("face_a", &DualGraph::face_a)
      .def_readonly("face_b", &DualGraph::face_b)
      .def_readonly("edge_v", &DualGraph::edge_v)
      .def_readonly("length", &DualGraph::length)
      .def_readonly("centroid_dist", &DualGraph::centroid_dist)
      .def_readonly("ang_dist", &DualGraph::ang_dist);

  m.def("dual_graph", &dual_graph, py::arg("vertices"), py::arg("faces"),
        py::arg("convex_eta") = 0.03, py::call_guard<py::gil_scoped_release>(),
        "Dual graph with Katz & Tal angular distances; see partgrasp.boundaries.dual_graph.");
  m.def("cut_capacities", &cut_capacities, py::arg("graph"),
        py::call_guard<py::gil_scoped_release>(),
        "Integer minimum-cut capacity of every dual arc; see partgrasp.boundaries.");

  py::class_<BoundaryRefinement>(m, "BoundaryRefinement", "What refine_boundaries did.")
      .def_readonly("face_labels", &BoundaryRefinement::face_labels)
      .def_readonly("moved_faces", &BoundaryRefinement::moved_faces)
      .def_readonly("log", &BoundaryRefinement::log);

  m.def("refine_boundaries", &refine_boundaries, py::arg("vertices"), py::arg("faces"),
        py::arg("face_labels"), py::arg("band_width") = 1.5, py::arg("convex_eta") = 0.03,
        py::arg("max_band_share") = 0.5, py::call_guard<py::gil_scoped_release>(),
        "Minimum-cut boundary refinement; see partgrasp.boundaries.refine_boundaries.");

}

}  // namespace partgrasp::bindings
