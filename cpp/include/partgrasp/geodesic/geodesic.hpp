// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Geodesic distances on closed triangle meshes and the integral geodesic function μ that the
/// segmentation (paper §III) builds its Reeb graph on.
///
/// Two families of solvers share one interface (GeodesicSolver): the heat method, which
/// factorises two sparse matrices once and then costs two back-substitutions per source, and
/// Dijkstra on the edge graph, optionally with triangle (fast-marching) updates that remove most
/// of plain Dijkstra's metrication error. Every solver is built once per mesh and then queried
/// for as many sources as needed, because μ needs tens of them.
///
/// @par External documentation
/// K. Crane, C. Weischedel, M. Wardetzky, "Geodesics in Heat: A New Approach to Computing
/// Distance Based on Heat Flow", ACM TOG 32(5), 2013 (the heat method; CGAL Heat_method_3
/// implements it, optionally on the intrinsic Delaunay triangulation of M. Fisher,
/// B. Springborn, P. Schröder, A. Bobenko, "An algorithm for the construction of intrinsic
/// Delaunay triangulations with applications to digital geometry processing", Computing 81, 2007).
/// @par
/// M. Hilaga, Y. Shinagawa, T. Kohmura, T. L. Kunii, "Topology matching for fully automatic
/// similarity estimation of 3D shapes", SIGGRAPH 2001 (μ, base vertices and their areas).
/// @par
/// R. Kimmel, J. A. Sethian, "Computing geodesic paths on manifolds", PNAS 95, 1998, and
/// M. Novotni, R. Klein, "Computing geodesic distances on triangular meshes", WSCG 2002 (the
/// triangle update of the refined Dijkstra solver).
///
/// This header does not include CGAL: the heat solver keeps its CGAL state behind a pointer.

#include <cstdint>
#include <memory>
#include <vector>

#include "partgrasp/common/types.hpp"

namespace partgrasp::geodesic {

/// @brief Which geodesic distance algorithm to use.
///
/// Mean relative errors against exact polyhedral geodesics (MMP) measured by the tests and
/// benchmarks/bench_geodesic.py: icosphere(4) heat 1.0%, Dijkstra 6-9%, fast marching 0.2%;
/// SHREC'07 model 1 (4,706 vertices) heat 1.5-2.5%, Dijkstra 6-7%, fast marching 0.6-1.2%.
enum class GeodesicMethod {
  Heat,          ///< heat method (CGAL, intrinsic Delaunay): smooth, one factorisation per mesh
  Dijkstra,      ///< shortest paths along edges: fastest, but overestimates (metrication error)
  FastMarching,  ///< Dijkstra order with triangle-unfolding updates: most accurate, no factoring
  /// Fast marching on the intrinsic Delaunay triangulation of the same vertices (edge flips,
  /// no slivers); see DijkstraGeodesicSolver's `intrinsic_delaunay`.
  FastMarchingIntrinsic,
};

/// @brief Stable lower-case name of a method ("heat", "dijkstra", "fast_marching",
/// "fast_marching_idt").
const char* geodesic_method_name(GeodesicMethod method);

/// @brief Per-vertex area: one third of the area of every incident face (barycentric cells).
/// The areas sum to the surface area. No validation beyond index ranges.
VectorXd vertex_areas(const VertexRef& vertices, const FaceRef& faces);

/// @brief Common interface of the geodesic solvers: build once per mesh, query per source set.
///
/// `distance` returns, for every vertex, the geodesic distance to the nearest of the sources.
/// Sources are validated here, once for every solver: the list must be non-empty and every index
/// in [0, n_vertices); otherwise InvalidInputError names the offending index. Solvers are not
/// safe to query from several threads at once (the heat solver keeps its right-hand sides in
/// the CGAL object); build one solver per thread instead.
class GeodesicSolver {
 public:
  virtual ~GeodesicSolver();
  GeodesicSolver(const GeodesicSolver&) = delete;
  GeodesicSolver& operator=(const GeodesicSolver&) = delete;

  /// @brief Distances from one source vertex.
  VectorXd distance(Index source);
  /// @brief Distances to the nearest of several source vertices (duplicates are harmless).
  VectorXd distance(const std::vector<Index>& sources);
  /// @brief Number of vertices of the mesh the solver was built on.
  Index n_vertices() const { return n_vertices_; }
  /// @brief The algorithm this solver runs.
  virtual GeodesicMethod method() const = 0;

 protected:
  explicit GeodesicSolver(Index n_vertices) : n_vertices_(n_vertices) {}
  /// Sources are already validated (non-empty, in range).
  virtual VectorXd compute(const std::vector<Index>& sources) = 0;

 private:
  Index n_vertices_;
};

/// @brief Heat-method geodesic distances (Crane et al. 2013) through CGAL's
/// `Heat_method_3::Surface_mesh_geodesic_distances_3`.
///
/// Construction assembles the cotan Laplacian and mass matrix and factorises (M + tL) and L
/// (time step t = h², h the mean edge length); each query then costs two sparse triangular
/// solves and two linear passes over the faces. By default the matrices are built on the
/// intrinsic Delaunay triangulation of the mesh, which keeps the cotan weights positive and is
/// much more accurate on poor (sliver-ridden, decimated, CAD) triangulations (SHREC'07 model 1:
/// 1.5-2.5% mean error against 4.8% for the input triangulation); `intrinsic_delaunay = false`
/// uses the input triangulation as is.
///
/// Known limits: the heat method smooths distances (it underestimates near the cut locus), and
/// CGAL fixes t from the *mean* edge length (Crane et al. §3.2.4 assume a roughly uniform mesh),
/// which is accurate only where edges are about that long. Where edges are much longer, one
/// backward-Euler step decays the heat by about t / l² per element of size l, the values sink
/// under the solve's round-off within a few elements and the normalised gradient there is noise:
/// max relative error of μ (32 bases, against MMP) 18% on SHREC'07 cup 21 as shipped (edges up
/// to 15 times the mean), 30% and 31% on table 141 and chair 101 decimated to 10K vertices.
/// `max_edge_ratio` > 0 (>= 1) runs the heat method on a copy whose edges longer than that many
/// mean edge lengths are split at their midpoints (the same polyhedron, so the same exact
/// geodesics; input vertices keep their indices and distances are returned for them only): with
/// 2, those errors drop to 2.2%, 1.8% and 1.6%. Off by default (0) because the merge filter's
/// thresholds were chosen with the unsplit μ (see partgrasp.segmentation). Where features are
/// much finer than the mean edge one t remains too long (6.9% mean error on a cylinder with 60:1
/// sliver sides, 4.9% split), and μ stays 3.1% / 3.4% off at thin extremities of SHREC'07 models
/// 1 and 381 either way (fast marching: 1.2% / 0.8%).
/// Several sources are answered as the minimum of single-source solves: CGAL's one-solve set
/// source smooths across the medial axis between the sources (max error 0.10 against 0.028 on
/// icosphere(3) with three sources), and the minimum gives the same meaning as the other solvers.
///
/// Precondition: a closed, oriented, single-component 2-manifold (checked; GeometryError).
class HeatGeodesicSolver final : public GeodesicSolver {
 public:
  HeatGeodesicSolver(const VertexRef& vertices, const FaceRef& faces,
                     bool intrinsic_delaunay = true, double max_edge_ratio = 0.0);
  ~HeatGeodesicSolver() override;

  /// @brief True when the solver works on the intrinsic Delaunay triangulation.
  bool intrinsic_delaunay() const { return intrinsic_delaunay_; }
  /// @brief Edges longer than this many mean edge lengths are split first (0: none).
  double max_edge_ratio() const { return max_edge_ratio_; }
  GeodesicMethod method() const override { return GeodesicMethod::Heat; }

 protected:
  VectorXd compute(const std::vector<Index>& sources) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool intrinsic_delaunay_;
  double max_edge_ratio_;
};

/// @brief Single-source shortest paths on the mesh, O(n log n) per query.
///
/// Plain mode (`triangle_updates = false`) is Dijkstra on the edge graph with Euclidean edge
/// lengths. Paths are then restricted to edges, so distances are overestimated by a factor
/// that depends on the direction relative to the triangulation (metrication error: 7-9% mean on
/// an icosphere, up to √2 − 1 ≈ 41% across a grid whose diagonals all run the other way).
/// With `triangle_updates = true` each vertex may also be reached through the interior of a
/// triangle whose other two vertices are final (Kimmel & Sethian's fast marching, with the
/// point-source unfolding of Novotni & Klein): the error drops to a few tenths of a percent on
/// good meshes (exact on developable ones) and about 1% on decimated scans, at two to three
/// times the cost of plain Dijkstra. At an obtuse angle the update through the opposite edge is
/// not causal (the front can reach the vertex before both base vertices); with `unfold_obtuse`
/// (the default) each obtuse angle is split by a virtual edge to a vertex found by unfolding the
/// neighbouring triangles into its plane (Kimmel & Sethian 1998), so both halves are acute
/// triangle updates; without it only the edge update remains there. Distances are never longer
/// than plain Dijkstra's. With several sources a triangle update only combines vertices reached
/// from the same source. An update whose virtual source is contradicted by the triangle on the
/// far side of its edge (that triangle's apex lies between the source and the edge but is more
/// than 10% farther than the source would make it) is refused: the two ends of a long edge
/// reached round different sides of a feature otherwise invent a source and underestimate
/// (SHREC'07 table 141 at 10K vertices: μ 4.1% -> 2.0% off). `unfold_obtuse` is ignored without
/// `triangle_updates`.
///
/// With `intrinsic_delaunay = true` the solver first turns the mesh into the intrinsic Delaunay
/// triangulation of the same vertex set (Bobenko & Springborn 2007; Sharp, Soliman & Crane 2019,
/// "Navigating intrinsic triangulations"): edges whose two opposite angles sum to more than π
/// are flipped, the new edge's length from the law of cosines in the unfolded quad, until every
/// edge is Delaunay. The surface and its exact geodesics are unchanged and no vertex moves, so
/// distances at the input vertices come out directly, but the slivers fast marching is least
/// accurate on are gone. Everything after (edge graph, wings, obtuse-corner unfolding) then
/// works from intrinsic edge lengths. A flip that would create a multi-edge or a self-adjacent
/// face is refused (the graph has one edge per vertex pair); refused_flips() counts them. The
/// flips are done once, at construction (8-13 ms at 10K vertices). Measured against exact
/// geodesics (MMP; μ's max relative error, benchmarks/bench_mu_accuracy.py): SHREC'07 bearing
/// 344 6.55% -> 0.40% (its sliver fan round a 332° cone vertex), table 141 at 10K vertices
/// 2.00% -> 0.60%, all 100 dev meshes within 2% (99 before); off by default until the
/// segmentation is measured on it.
///
/// Precondition: a closed, oriented, single-component 2-manifold (checked; GeometryError).
class DijkstraGeodesicSolver final : public GeodesicSolver {
 public:
  DijkstraGeodesicSolver(const VertexRef& vertices, const FaceRef& faces,
                         bool triangle_updates = false, bool unfold_obtuse = true,
                         bool intrinsic_delaunay = false);
  ~DijkstraGeodesicSolver() override;

  /// @brief True when the solver works on the intrinsic Delaunay triangulation.
  bool intrinsic_delaunay() const { return intrinsic_delaunay_; }
  /// @brief Edges flipped to reach the intrinsic Delaunay triangulation (0 without it).
  Index intrinsic_flips() const { return intrinsic_flips_; }
  /// @brief Flips refused because they would create a multi-edge or a self-adjacent face
  /// (counted per refusal: an edge checked again after a neighbouring flip may count twice).
  Index refused_flips() const { return intrinsic_refused_; }

  /// @brief True when triangle (fast-marching) updates are on.
  bool triangle_updates() const { return triangle_updates_; }
  /// @brief True when obtuse angles are split by unfolding (only with triangle updates).
  bool unfold_obtuse() const { return unfold_obtuse_; }
  GeodesicMethod method() const override {
    if (!triangle_updates_) return GeodesicMethod::Dijkstra;
    return intrinsic_delaunay_ ? GeodesicMethod::FastMarchingIntrinsic
                               : GeodesicMethod::FastMarching;
  }

 protected:
  VectorXd compute(const std::vector<Index>& sources) override;

 private:
  struct Graph;
  /// `points` null: the intrinsic edge lengths already in the graph.
  void build_virtual_wings(const std::vector<Eigen::Vector3d>* points, const FaceRef& faces);
  std::unique_ptr<Graph> graph_;
  bool triangle_updates_;
  bool unfold_obtuse_;
  bool intrinsic_delaunay_;
  Index intrinsic_flips_ = 0;
  Index intrinsic_refused_ = 0;
};

/// @brief Builds the solver for `method` (Heat: intrinsic Delaunay; FastMarching: Dijkstra with
/// triangle updates; FastMarchingIntrinsic: the same on the intrinsic Delaunay triangulation).
std::unique_ptr<GeodesicSolver> make_geodesic_solver(const VertexRef& vertices,
                                                     const FaceRef& faces, GeodesicMethod method);

/// @brief One-off distances to the nearest of `sources`. Builds a solver and throws it away:
/// for several queries on one mesh keep a solver instead.
VectorXd geodesic_distance(const VertexRef& vertices, const FaceRef& faces,
                           const std::vector<Index>& sources,
                           GeodesicMethod method = GeodesicMethod::Heat);

/// @brief How the base vertices of the integral geodesic function are chosen.
enum class BaseSampling {
  /// Farthest-point sampling in geodesic distance, started from the vertex farthest from the
  /// area-weighted centroid: deterministic, spread evenly, invariant to rigid motion and scale.
  FarthestPoint,
  /// Vertices drawn without replacement with probability proportional to their area (seeded;
  /// the draw depends on areas only, so it is also invariant to rigid motion and scale).
  AreaUniform,
};

/// @brief Stable lower-case name ("farthest_point", "area_uniform").
const char* base_sampling_name(BaseSampling sampling);

/// @brief Options of integral_geodesic.
///
/// The defaults come from measurements against the exact μ (MMP geodesics from every vertex) of
/// SHREC'07 model 1 decimated to 2,000 vertices: max / mean |Δμ| was 0.023 / 0.003 for fast
/// marching with 32 bases, 0.062 / 0.008 for Dijkstra and 0.068 / 0.018 for heat, and more bases
/// did not help any method (its own distance error dominates from about 16-32 bases on).
/// Fast marching is also the cheapest accurate solver per source (no factorisation).
struct IntegralGeodesicOptions {
  /// Number of base vertices (clamped to the vertex count); one distance query each.
  Index n_bases = 32;
  BaseSampling sampling = BaseSampling::FarthestPoint;
  GeodesicMethod method = GeodesicMethod::FastMarching;
  /// Seed of the AreaUniform draw (ignored by FarthestPoint).
  std::uint64_t seed = 0;
  /// Heat only: HeatGeodesicSolver's max_edge_ratio (0: the mesh as given).
  double heat_max_edge_ratio = 0.0;
  /// FastMarching and FastMarchingIntrinsic: DijkstraGeodesicSolver's unfold_obtuse (false: the edge fallback at
  /// obtuse angles, as before session 6; kept for comparisons).
  bool unfold_obtuse = true;
};

/// @brief The integral geodesic function and how it was obtained.
struct IntegralGeodesicResult {
  VectorXd mu;          ///< (n,) (μ_raw − min) / (max − min), in [0, 1]; all 0 if μ_raw is flat
  VectorXd mu_raw;      ///< (n,) Σ_b g(v, b) · area(b) (units: length³)
  IndexVector bases;    ///< (k,) base vertices, in the order they were chosen
  VectorXd base_areas;  ///< (k,) area of each base's geodesic Voronoi cell; sums to the area
  double seconds_factorize = 0;  ///< building the solver (factorisation for Heat)
  double seconds_distances = 0;  ///< the k distance queries (and FPS bookkeeping)
  double seconds_total = 0;      ///< everything, validation included
};

/// @brief μ(v) = Σ_b g(v, b) · area(b) over k base vertices b (Hilaga et al. 2001), the paper's
/// mapping function for the Reeb graph (§III), normalised to [0, 1].
///
/// area(b) is the area of b's geodesic Voronoi cell, accumulated from the barycentric vertex
/// areas, so the sum is a quadrature of ∫_S g(v, p) dS(p). One solver serves both farthest-point
/// sampling and μ: the distance field of each new base is computed once and used for both.
/// Invariant to rotation, translation and uniform scaling of the input (μ_raw scales by s³; the
/// normalised μ not at all), up to the solver's floating-point noise.
///
/// Throws GeometryError for meshes that are not closed manifolds, InvalidInputError for
/// n_bases < 1.
IntegralGeodesicResult integral_geodesic(const VertexRef& vertices, const FaceRef& faces,
                                         const IntegralGeodesicOptions& options = {});

}  // namespace partgrasp::geodesic
