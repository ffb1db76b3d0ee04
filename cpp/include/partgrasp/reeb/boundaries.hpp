// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Part boundaries refined by a minimum cut in a fuzzy band between two adjacent parts.
///
/// @par External documentation
/// S. Katz, A. Tal, "Hierarchical mesh decomposition using fuzzy clustering and cuts", ACM
/// SIGGRAPH 2003, §4 (the fuzzy region and its minimum cut on the dual graph, the angular
/// distance η (1 − cos α)). The maximum flow is Boykov & Kolmogorov's ("An experimental
/// comparison of min-cut/max-flow algorithms for energy minimization in vision", IEEE PAMI
/// 26(9), 2004).
///
/// This is the C++ form of partgrasp.boundaries.refine_boundaries (its docstring describes the
/// method); it returns the same labels, moved-face counts and log lines, because it takes the same
/// cut: the source side is the set reachable from the source in the residual graph, the minimal
/// minimum cut, which every maximum flow shares.

#include <array>
#include <string>
#include <vector>

#include "partgrasp/common/types.hpp"

namespace partgrasp::reeb {

/// @brief Largest integer capacity of one arc (partgrasp.boundaries._CAP_SCALE).
inline constexpr double kCapScale = 10000.0;

/// @brief Interior edges of a closed mesh as arcs between their two faces, edges in order of
/// their sorted vertex pair (partgrasp.boundaries.DualGraph).
struct DualGraph {
  IndexVector face_a;  ///< the face of the edge's first half-edge (lower face-corner index)
  IndexVector face_b;  ///< the other face
  Eigen::Matrix<Index, Eigen::Dynamic, 2, Eigen::RowMajor> edge_v;  ///< sorted vertex pair
  VectorXd length;         ///< edge length
  VectorXd centroid_dist;  ///< distance between the two face centroids
  VectorXd ang_dist;       ///< Katz & Tal's angular distance η (1 − cos α)
  VectorXd concave_angle;  ///< the dihedral angle α on concave edges, 0 on convex ones
};

/// @brief The dual graph of a closed, consistently oriented mesh with Katz & Tal's angular
/// distances: η = 1 on concave edges, @p convex_eta on convex ones.
/// @throws InvalidInputError on a vertex index out of range or a non-finite vertex.
DualGraph dual_graph(VertexRef vertices, FaceRef faces, double convex_eta = 0.03);

/// @brief Integer capacity of every dual arc of @p g for the minimum cut:
/// max(rint(length / (1 + ang_dist / mean ang_dist) · kCapScale / max capacity), 1).
IndexVector cut_capacities(const DualGraph& g);

/// @brief What refine_boundaries did (partgrasp.boundaries.BoundaryRefinement).
struct BoundaryRefinement {
  IndexVector face_labels;        ///< the refined per-face labels
  Index moved_faces = 0;          ///< faces whose label changed
  std::vector<std::string> log;   ///< one line per adjacent pair
};

/// @brief Moves each boundary between two adjacent parts onto a minimum cut in a band around it
/// (Katz & Tal 2003, §4); pairs in order of their part ids, each on the labels the previous left.
/// @param band_width geodesic half-width of the band on each side, in boundary radii; 0 = off
/// @param convex_eta η of convex edges
/// @param max_band_share the band reaches at most this share of a part's depth
/// @throws InvalidInputError on malformed input (shapes, indices, negative labels, options).
BoundaryRefinement refine_boundaries(VertexRef vertices, FaceRef faces,
                                     const Eigen::Ref<const IndexVector>& face_labels,
                                     double band_width = 1.5, double convex_eta = 0.03,
                                     double max_band_share = 0.5);

/// @brief The crease along one pair's minimum cut (cut_creases).
struct PairCrease {
  Index a = 0;            ///< the pair's part ids, a < b
  Index b = 0;
  double crease = 0.0;    ///< Σ dihedral angle × length over the cut's concave mesh edges
  double length = 0.0;    ///< Σ length over the cut's mesh edges
  std::vector<std::array<double, 3>> midpoints;  ///< the cut's mesh edges: midpoints
  std::vector<double> lengths;                   ///< and lengths
  std::vector<std::array<Index, 2>> ends;        ///< and end vertices
  /// Length of the curve through the edges' midpoints (the zigzag's curve; see boundaries.cpp).
  double curve_length = 0.0;
  /// A cut refine_boundaries refused (cut_creases' refused_on_cut), not a boundary of the labels.
  bool refused = false;
};

/// @brief The minimum cut refine_boundaries would take between each pair of adjacent parts, each
/// pair from @p face_labels as given (none applied to the next, none refused), and the concave
/// crease along it: how sharply the surface folds where the cut, which seeks concave creases,
/// separates the two parts. The merge filter's junction test (PartOptions::junction_cut_band_width).
/// Pairs in order of their part ids; the parameters as refine_boundaries'. With @p sequential the
/// cuts are taken in turn, shortest boundary first, as refine_boundaries takes and refuses them,
/// and @p labels_out receives the labels they leave (else the input labels). @p graph, when
/// given, is dual_graph(vertices, faces, convex_eta) built once by the caller (the mesh is then
/// not checked again). With @p sequential and @p refused_on_cut, every cut refine_boundaries
/// refuses (it would disconnect a part or change the part graph; the labels keep the pair's
/// boundary) follows the boundaries as one more entry of its pair, marked `refused`.
std::vector<PairCrease> cut_creases(VertexRef vertices, FaceRef faces,
                                    const Eigen::Ref<const IndexVector>& face_labels,
                                    double band_width = 1.5, double convex_eta = 0.03,
                                    double max_band_share = 0.5, bool sequential = false,
                                    IndexVector* labels_out = nullptr,
                                    const DualGraph* graph = nullptr,
                                    bool refused_on_cut = false);

/// @brief The crease along each pair's boundary in @p face_labels as it is (Σ dihedral × length
/// over its concave mesh edges, its length and its edges' midpoints), pairs in order of their ids.
/// @p graph: the mesh's dual graph, if the caller has it (any η: only lengths and angles are read).
std::vector<PairCrease> boundary_creases(VertexRef vertices, FaceRef faces,
                                         const Eigen::Ref<const IndexVector>& face_labels,
                                         const DualGraph* graph = nullptr);

/// @brief The length of the curve through the midpoints of @p pc's edges (its curve_length): at
/// a vertex where two of them meet, the distance between their midpoints; elsewhere half of each.
double cut_curve_length(const PairCrease& pc);

}  // namespace partgrasp::reeb
