// SPDX-License-Identifier: BSD-3-Clause
// The solver interface, the factory and the integral geodesic function μ (Hilaga et al. 2001).
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/geodesic/geodesic.hpp"

namespace partgrasp::geodesic {

using partgrasp::detail::cat;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Values within this relative distance of the maximum count as tied in the farthest-point
// choices, and the lowest vertex index wins. Vertex indices do not change when the mesh is
// rotated or scaled, but the round-off of the distances does (1e-12 or so after the solves);
// without the band a near-tie on a symmetric shape would pick a different base after a
// rotation. 1e-6 is far above that noise and far below any meaningful difference in spread.
constexpr double kTieTolerance = 1e-6;

// Lowest index among the non-excluded entries within kTieTolerance of the maximum.
Index argmax_with_ties(const VectorXd& value, const std::vector<char>& excluded) {
  double best = -std::numeric_limits<double>::infinity();
  for (Index i = 0; i < value.size(); ++i)
    if (!excluded[i]) best = std::max(best, value[i]);
  const double threshold = best - kTieTolerance * std::abs(best);
  for (Index i = 0; i < value.size(); ++i)
    if (!excluded[i] && value[i] >= threshold) return i;
  return -1;
}

// Uniform double in [0, 1) from the top 53 bits of mt19937_64, whose output sequence the
// standard fixes (std::uniform_real_distribution does not: it differs between libraries).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// k distinct vertices drawn with probability proportional to area, without replacement:
// Efraimidis & Spirakis (2006), keep the k largest keys log(u)/w. Returned by decreasing key,
// i.e. in draw order.
std::vector<Index> area_weighted_sample(const VectorXd& area, Index k, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Index n = area.size();
  std::vector<std::pair<double, Index>> key(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    // 1 − u is in (0, 1], so the log is finite; zero-area vertices cannot exist on a valid mesh.
    const double u = 1.0 - uniform01(rng);
    key[i] = {std::log(u) / area[i], i};
  }
  std::partial_sort(key.begin(), key.begin() + k, key.end(),
                    [](const auto& x, const auto& y) {
                      return x.first > y.first || (x.first == y.first && x.second < y.second);
                    });
  std::vector<Index> out(static_cast<std::size_t>(k));
  for (Index i = 0; i < k; ++i) out[i] = key[i].second;
  return out;
}

}  // namespace

const char* geodesic_method_name(GeodesicMethod method) {
  switch (method) {
    case GeodesicMethod::Heat: return "heat";
    case GeodesicMethod::Dijkstra: return "dijkstra";
    case GeodesicMethod::FastMarching: return "fast_marching";
    case GeodesicMethod::FastMarchingIntrinsic: return "fast_marching_idt";
  }
  return "unknown";
}

const char* base_sampling_name(BaseSampling sampling) {
  switch (sampling) {
    case BaseSampling::FarthestPoint: return "farthest_point";
    case BaseSampling::AreaUniform: return "area_uniform";
  }
  return "unknown";
}

VectorXd vertex_areas(const VertexRef& vertices, const FaceRef& faces) {
  const Index n = vertices.rows();
  VectorXd area = VectorXd::Zero(n);
  for (Index f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c)
      if (faces(f, c) < 0 || faces(f, c) >= n)
        throw InvalidInputError(cat("vertex_areas: face ", f, " has vertex index ", faces(f, c),
                                    " out of range [0, ", n, ")"));
    const Eigen::Vector3d a = vertices.row(faces(f, 0)).transpose();
    const Eigen::Vector3d b = vertices.row(faces(f, 1)).transpose();
    const Eigen::Vector3d c = vertices.row(faces(f, 2)).transpose();
    const double third = (b - a).cross(c - a).norm() / 6.0;
    for (int k = 0; k < 3; ++k) area[faces(f, k)] += third;
  }
  return area;
}

GeodesicSolver::~GeodesicSolver() = default;

VectorXd GeodesicSolver::distance(Index source) { return distance(std::vector<Index>{source}); }

VectorXd GeodesicSolver::distance(const std::vector<Index>& sources) {
  if (sources.empty())
    throw InvalidInputError(
        "geodesic distance: the source list is empty; give at least one vertex");
  for (std::size_t i = 0; i < sources.size(); ++i)
    if (sources[i] < 0 || sources[i] >= n_vertices_)
      throw InvalidInputError(cat("geodesic distance: source vertex ", sources[i],
                                  " (entry ", i, ") is out of range [0, ", n_vertices_, ")"));
  return compute(sources);
}

std::unique_ptr<GeodesicSolver> make_geodesic_solver(const VertexRef& vertices,
                                                     const FaceRef& faces, GeodesicMethod method) {
  switch (method) {
    case GeodesicMethod::Heat: return std::make_unique<HeatGeodesicSolver>(vertices, faces, true);
    case GeodesicMethod::Dijkstra:
      return std::make_unique<DijkstraGeodesicSolver>(vertices, faces, false);
    case GeodesicMethod::FastMarching:
      return std::make_unique<DijkstraGeodesicSolver>(vertices, faces, true);
    case GeodesicMethod::FastMarchingIntrinsic:
      return std::make_unique<DijkstraGeodesicSolver>(vertices, faces, true, true, true);
  }
  throw InvalidInputError(cat("make_geodesic_solver: unknown method ", static_cast<int>(method)));
}

VectorXd geodesic_distance(const VertexRef& vertices, const FaceRef& faces,
                           const std::vector<Index>& sources, GeodesicMethod method) {
  // Check the cheap argument first so an empty source list does not cost a factorisation.
  if (sources.empty())
    throw InvalidInputError(
        "geodesic_distance: the source list is empty; give at least one vertex");
  return make_geodesic_solver(vertices, faces, method)->distance(sources);
}

IntegralGeodesicResult integral_geodesic(const VertexRef& vertices, const FaceRef& faces,
                                         const IntegralGeodesicOptions& options) {
  const auto t_start = Clock::now();
  if (options.n_bases < 1)
    throw InvalidInputError(cat("integral_geodesic: n_bases must be at least 1, got ",
                                options.n_bases));
  if (options.sampling != BaseSampling::FarthestPoint &&
      options.sampling != BaseSampling::AreaUniform)
    throw InvalidInputError(cat("integral_geodesic: unknown sampling ",
                                static_cast<int>(options.sampling)));

  // The solver validates the mesh (closed, oriented, one component) before anything else.
  std::unique_ptr<GeodesicSolver> solver;
  if (options.method == GeodesicMethod::Heat && options.heat_max_edge_ratio != 0)
    solver = std::make_unique<HeatGeodesicSolver>(vertices, faces, true,
                                                  options.heat_max_edge_ratio);
  else if (options.method == GeodesicMethod::FastMarching ||
           options.method == GeodesicMethod::FastMarchingIntrinsic)
    solver = std::make_unique<DijkstraGeodesicSolver>(
        vertices, faces, true, options.unfold_obtuse,
        options.method == GeodesicMethod::FastMarchingIntrinsic);
  else
    solver = make_geodesic_solver(vertices, faces, options.method);
  IntegralGeodesicResult out;
  out.seconds_factorize = seconds_since(t_start);

  const auto t_dist = Clock::now();
  const Index n = vertices.rows();
  const Index k = std::min(options.n_bases, n);
  const VectorXd area = vertex_areas(vertices, faces);

  // g(v, b) for every base, one column each. Kept because area(b) is known only once every
  // base's Voronoi cell is: k·n doubles (5 MB at k = 64, n = 10K).
  Eigen::MatrixXd g(n, k);
  VectorXd nearest_d = VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  std::vector<Index> nearest_b(static_cast<std::size_t>(n), -1);
  std::vector<char> is_base(static_cast<std::size_t>(n), 0);
  out.bases.resize(k);

  auto add_base = [&](Index j, Index b) {
    out.bases[j] = b;
    is_base[b] = 1;
    g.col(j) = solver->distance(b);
    // Strict '<' assigns a vertex equidistant from two bases to the earlier one.
    for (Index v = 0; v < n; ++v)
      if (g(v, j) < nearest_d[v]) {
        nearest_d[v] = g(v, j);
        nearest_b[v] = j;
      }
  };

  if (options.sampling == BaseSampling::FarthestPoint) {
    // Start from the vertex farthest from the area-weighted centroid of the surface: a choice
    // that depends only on the shape (not on the vertex order or the pose), and one that lands
    // on an extremity, which farthest-point sampling would visit early anyway.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    double total = 0;
    for (Index f = 0; f < faces.rows(); ++f) {
      const Eigen::Vector3d a = vertices.row(faces(f, 0)).transpose();
      const Eigen::Vector3d b = vertices.row(faces(f, 1)).transpose();
      const Eigen::Vector3d c = vertices.row(faces(f, 2)).transpose();
      const double w = 0.5 * (b - a).cross(c - a).norm();
      centroid += w * (a + b + c) / 3.0;
      total += w;
    }
    centroid /= total;
    VectorXd radius(n);
    for (Index v = 0; v < n; ++v) radius[v] = (vertices.row(v).transpose() - centroid).norm();
    add_base(0, argmax_with_ties(radius, is_base));
    // Each next base is the vertex farthest (geodesically) from all bases so far; its distance
    // field is then both the next FPS update and a column of μ: nothing is computed twice.
    for (Index j = 1; j < k; ++j) add_base(j, argmax_with_ties(nearest_d, is_base));
  } else {
    const std::vector<Index> drawn = area_weighted_sample(area, k, options.seed);
    for (Index j = 0; j < k; ++j) add_base(j, drawn[j]);
  }

  // area(b): the area of b's geodesic Voronoi cell, from the barycentric vertex areas. The
  // weights make μ a quadrature of ∫_S g(v, p) dS(p) whatever the sampling density.
  out.base_areas = VectorXd::Zero(k);
  for (Index v = 0; v < n; ++v) out.base_areas[nearest_b[v]] += area[v];
  out.mu_raw = g * out.base_areas;
  out.seconds_distances = seconds_since(t_dist);

  const double lo = out.mu_raw.minCoeff();
  const double hi = out.mu_raw.maxCoeff();
  // A flat μ (possible only on tiny or perfectly symmetric meshes with k = n) has no level
  // structure; report zeros rather than dividing by zero.
  out.mu = hi > lo ? VectorXd((out.mu_raw.array() - lo) / (hi - lo)) : VectorXd::Zero(n);
  out.seconds_total = seconds_since(t_start);
  return out;
}

}  // namespace partgrasp::geodesic
