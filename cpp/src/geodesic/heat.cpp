// SPDX-License-Identifier: BSD-3-Clause
// The heat-method solver: the only translation unit of the geodesic area that includes CGAL
// (its Heat_method_3 templates, with the intrinsic Delaunay triangulation, dominate compile time).
//
// Heat method (Crane, Weischedel, Wardetzky 2013): integrate the heat flow u̇ = Δu for a short
// time t from a Kronecker delta at the sources, normalise −∇u to a unit field X, and recover the
// distance φ from the Poisson equation Δφ = ∇·X. CGAL factorises (M + tL) and L once at
// construction (SimplicialLDLT), so each query is two back-substitutions and two passes over
// the faces.
#include <CGAL/Heat_method_3/Surface_mesh_geodesic_distances_3.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/exceptions.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/geodesic/geodesic.hpp"
#include "partgrasp/mesh/validation.hpp"
#include "mesh/cgal_surface_mesh.hpp"

namespace partgrasp::geodesic {

using partgrasp::detail::cat;

namespace {

// Simple_cartesian<double>: the heat method is pure floating-point linear algebra (cotan
// weights, gradients, divergences) and the intrinsic Delaunay flips only compare angles, so no
// exact predicates are needed; the filtered Epick kernel would only cost compile and run time.
using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = SurfaceMesh::Vertex_index;
namespace HM = CGAL::Heat_method_3;
using IdtSolver = HM::Surface_mesh_geodesic_distances_3<SurfaceMesh, HM::Intrinsic_Delaunay>;
using DirectSolver = HM::Surface_mesh_geodesic_distances_3<SurfaceMesh, HM::Direct>;

// A writable property map straight into the output vector. It is written by hand (rather than
// Surface_mesh::add_property_map) so that the result needs no copy and no API that differs
// between CGAL 5.5 and 6.0.
struct DistanceMap {
  using key_type = VertexIndex;
  using value_type = double;
  using reference = double&;
  using category = boost::read_write_property_map_tag;
  double* data;
  friend void put(const DistanceMap& map, VertexIndex v, double d) { map.data[v.idx()] = d; }
  friend double get(const DistanceMap& map, VertexIndex v) { return map.data[v.idx()]; }
};


// Splits every edge longer than `ratio` x the mean edge length at its midpoint, longest first,
// until none is longer (see HeatGeodesicSolver's max_edge_ratio for why). Splitting an edge at
// its midpoint and joining the midpoint to the two opposite vertices keeps the polyhedron itself,
// so its exact geodesics are unchanged. Input vertices keep their indices; new vertices are
// appended. Returns false (and leaves the outputs empty) when no edge needs splitting.
bool split_long_edges(const VertexRef& vertices, const FaceRef& faces, double ratio,
                      Vertices& out_v, Faces& out_f) {
  const Index n = vertices.rows(), m = faces.rows();
  std::vector<Eigen::Vector3d> pts(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) pts[i] = vertices.row(i).transpose();
  double sum = 0;
  for (Index f = 0; f < m; ++f)
    for (int k = 0; k < 3; ++k) sum += (pts[faces(f, k)] - pts[faces(f, (k + 1) % 3)]).norm();
  const double max_len = ratio * sum / static_cast<double>(3 * m);  // each edge counted twice
  std::vector<std::array<Index, 3>> tris(static_cast<std::size_t>(m));
  // Directed half-edge (a, b) -> the face that holds it (closed manifold: one face each way).
  auto key = [](Index a, Index b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b); };
  std::unordered_map<std::uint64_t, Index> face_of;
  face_of.reserve(static_cast<std::size_t>(3 * m));
  using Entry = std::pair<double, std::pair<Index, Index>>;
  std::priority_queue<Entry> heap;  // longest first; ties by vertex ids (deterministic)
  for (Index f = 0; f < m; ++f) {
    tris[f] = {faces(f, 0), faces(f, 1), faces(f, 2)};
    for (int k = 0; k < 3; ++k) {
      const Index a = tris[f][k], b = tris[f][(k + 1) % 3];
      face_of[key(a, b)] = f;
      const double len = (pts[a] - pts[b]).norm();
      if (a < b && len > max_len) heap.push({len, {a, b}});
    }
  }
  if (heap.empty()) return false;
  auto third = [&](Index f, Index a, Index b) {
    for (Index v : tris[f])
      if (v != a && v != b) return v;
    return Index{-1};
  };
  auto set_face = [&](Index f, Index x, Index y, Index z) {
    tris[f] = {x, y, z};
    face_of[key(x, y)] = f;
    face_of[key(y, z)] = f;
    face_of[key(z, x)] = f;
  };
  while (!heap.empty()) {
    const auto [a, b] = heap.top().second;
    heap.pop();
    const auto ab = face_of.find(key(a, b));
    if (ab == face_of.end()) continue;  // already split
    const Index f1 = ab->second, f2 = face_of.at(key(b, a));
    const Index c = third(f1, a, b), d = third(f2, a, b);
    const Index mid = static_cast<Index>(pts.size());
    pts.push_back(0.5 * (pts[a] + pts[b]));
    face_of.erase(key(a, b));
    face_of.erase(key(b, a));
    // f1 = (a, b, c) in its orientation -> (a, mid, c) + (mid, b, c); f2 = (b, a, d) likewise.
    const Index f3 = static_cast<Index>(tris.size()), f4 = f3 + 1;
    tris.emplace_back();
    tris.emplace_back();
    set_face(f1, a, mid, c);
    set_face(f3, mid, b, c);
    set_face(f2, b, mid, d);
    set_face(f4, mid, a, d);
    for (const auto& [x, y] : {std::pair<Index, Index>{a, mid}, {mid, b}, {c, mid}, {d, mid}}) {
      const double len = (pts[x] - pts[y]).norm();
      if (len > max_len) heap.push({len, {std::min(x, y), std::max(x, y)}});
    }
  }
  out_v.resize(static_cast<Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) out_v.row(static_cast<Index>(i)) = pts[i].transpose();
  out_f.resize(static_cast<Index>(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) out_f(static_cast<Index>(f), k) = tris[f][k];
  return true;
}

}  // namespace

struct HeatGeodesicSolver::Impl {
  // The CGAL solvers keep a reference to the mesh: it lives here, on the heap, and never moves.
  SurfaceMesh mesh;
  std::unique_ptr<IdtSolver> idt;
  std::unique_ptr<DirectSolver> direct;

  // Vertices of the working mesh (the input plus the midpoints of split edges, appended).
  Index n_work = 0;

  template <typename Solver>
  static VectorXd single(Solver& solver, Index source, Index n, Index n_work) {
    solver.clear_sources();
    solver.add_source(VertexIndex(static_cast<std::uint32_t>(source)));
    VectorXd out(n_work);
    solver.estimate_geodesic_distances(DistanceMap{out.data()});
    return out.head(n);
  }

  // Several sources: the minimum of one solve per distinct source (see the header for why not
  // CGAL's one-solve set source).
  template <typename Solver>
  static VectorXd run(Solver& solver, const std::vector<Index>& sources, Index n, Index n_work) {
    std::vector<Index> unique(sources);
    std::sort(unique.begin(), unique.end());
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    VectorXd out = single(solver, unique[0], n, n_work);
    for (std::size_t i = 1; i < unique.size(); ++i)
      out = out.cwiseMin(single(solver, unique[i], n, n_work));
    return out;
  }
};

HeatGeodesicSolver::HeatGeodesicSolver(const VertexRef& vertices, const FaceRef& faces,
                                       bool intrinsic_delaunay, double max_edge_ratio)
    : GeodesicSolver(vertices.rows()),
      intrinsic_delaunay_(intrinsic_delaunay),
      max_edge_ratio_(max_edge_ratio) {
  // Below 1 every mesh would be split over and over (the mean itself moves with each split).
  if (!(max_edge_ratio == 0 || (max_edge_ratio >= 1 && std::isfinite(max_edge_ratio))))
    throw InvalidInputError(cat("HeatGeodesicSolver: max_edge_ratio must be 0 (off) or a finite "
                                "number >= 1, got ", max_edge_ratio));
  // The heat method needs a closed manifold: boundaries would need their own boundary
  // condition, and non-manifold edges break the cotan Laplacian. One component, because the
  // Poisson solve is only determined up to a constant per component.
  mesh::check_closed_manifold(vertices, faces, "HeatGeodesicSolver");
  impl_ = std::make_unique<Impl>();
  Vertices split_v;
  Faces split_f;
  if (max_edge_ratio_ > 0 && split_long_edges(vertices, faces, max_edge_ratio_, split_v, split_f))
    impl_->mesh = mesh::detail::to_surface_mesh<Kernel::Point_3>("HeatGeodesicSolver", split_v, split_f);
  else
    impl_->mesh = mesh::detail::to_surface_mesh<Kernel::Point_3>("HeatGeodesicSolver", vertices, faces);
  impl_->n_work = static_cast<Index>(impl_->mesh.number_of_vertices());
  try {
    // Construction factorises; it fails (CGAL_error_msg throws Failure_exception) only when the
    // matrices are not positive definite, i.e. on geometry validation should have rejected.
    if (intrinsic_delaunay_)
      impl_->idt = std::make_unique<IdtSolver>(impl_->mesh);
    else
      impl_->direct = std::make_unique<DirectSolver>(impl_->mesh);
  } catch (const CGAL::Failure_exception& e) {
    throw GeometryError(cat("HeatGeodesicSolver: the heat-method factorisation failed (",
                            e.message(), "); the mesh is probably nearly degenerate"));
  }
}

HeatGeodesicSolver::~HeatGeodesicSolver() = default;

VectorXd HeatGeodesicSolver::compute(const std::vector<Index>& sources) {
  try {
    return intrinsic_delaunay_ ? Impl::run(*impl_->idt, sources, n_vertices(), impl_->n_work)
                               : Impl::run(*impl_->direct, sources, n_vertices(), impl_->n_work);
  } catch (const CGAL::Failure_exception& e) {
    throw GeometryError(cat("HeatGeodesicSolver::distance: the heat-method solve failed (",
                            e.message(), ")"));
  }
}

}  // namespace partgrasp::geodesic
