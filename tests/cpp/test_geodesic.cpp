// SPDX-License-Identifier: BSD-3-Clause
// Geodesic solvers against exact distances (sphere: great circles; prism: unrolled straight
// lines), their properties (symmetry, multi-source = nearest source), the integral geodesic
// function μ (range, areas, invariance to rotation and scale) and every validation branch.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/geodesic/geodesic.hpp"
#include "test_utils.hpp"

using namespace partgrasp;
using namespace partgrasp::geodesic;
using partgrasp::test::TestMesh;

namespace {

constexpr GeodesicMethod kAllMethods[] = {GeodesicMethod::Heat, GeodesicMethod::Dijkstra,
                                          GeodesicMethod::FastMarching,
                                          GeodesicMethod::FastMarchingIntrinsic};

double mean_edge_length(const TestMesh& m) {
  double sum = 0;
  for (Index f = 0; f < m.f.rows(); ++f)
    for (int c = 0; c < 3; ++c) sum += (m.v.row(m.f(f, c)) - m.v.row(m.f(f, (c + 1) % 3))).norm();
  return sum / (3.0 * static_cast<double>(m.f.rows()));
}

// Closed prism approximating a cylinder: n_theta × (n_z + 1) lateral grid from z = -L/2 to L/2,
// each cap a fan around a centre vertex. The lateral surface is developable, so the mesh's own
// geodesics there are straight lines of the unrolled strip (the test's exact reference).
struct Cylinder {
  TestMesh mesh;
  int n_theta, n_z;
  double radius, length, chord;
  Index vertex(int i, int j) const { return static_cast<Index>(j) * n_theta + (i % n_theta); }
  double z(int j) const { return -length / 2 + length * j / n_z; }
};

Cylinder cylinder(int n_theta = 48, int n_z = 61, double radius = 1.0, double length = 8.0) {
  Cylinder c{{}, n_theta, n_z, radius, length, 2 * radius * std::sin(M_PI / n_theta)};
  const Index n_ring = static_cast<Index>(n_theta) * (n_z + 1);
  c.mesh.v.resize(n_ring + 2, 3);
  for (int j = 0; j <= n_z; ++j)
    for (int i = 0; i < n_theta; ++i) {
      const double t = 2 * M_PI * i / n_theta;
      c.mesh.v.row(c.vertex(i, j)) << radius * std::cos(t), radius * std::sin(t), c.z(j);
    }
  const Index bottom = n_ring, top = n_ring + 1;
  c.mesh.v.row(bottom) << 0, 0, -length / 2;
  c.mesh.v.row(top) << 0, 0, length / 2;
  c.mesh.f.resize(2 * n_theta * n_z + 2 * n_theta, 3);
  Index k = 0;
  for (int j = 0; j < n_z; ++j)
    for (int i = 0; i < n_theta; ++i) {
      const Index a = c.vertex(i, j), b = c.vertex(i + 1, j), cc = c.vertex(i + 1, j + 1),
                  d = c.vertex(i, j + 1);
      c.mesh.f.row(k++) << a, b, cc;
      c.mesh.f.row(k++) << a, cc, d;
    }
  for (int i = 0; i < n_theta; ++i) {
    c.mesh.f.row(k++) << bottom, c.vertex(i + 1, 0), c.vertex(i, 0);
    c.mesh.f.row(k++) << top, c.vertex(i, n_z), c.vertex(i + 1, n_z);
  }
  return c;
}

// The same prism with K extra vertices up every vertical edge, each lateral face (a planar
// rectangle) triangulated as two fans: from the bottom of its right side to every vertex of its
// left side, then from the top of its left side to every vertex of its right side. Nearly every
// lateral triangle is then a sliver (angles up to 179°), on a surface that is still developable:
// the exact geodesic between lateral vertices is the straight line of the unrolled strip.
struct SliverPrism {
  TestMesh mesh;
  int n_theta, k;
  double length, chord;
  std::vector<double> z;  // heights along a vertical edge, bottom (0) to top (k + 1)
  Index vertex(int i, int j) const { return static_cast<Index>(i % n_theta) * (k + 2) + j; }
};

SliverPrism sliver_prism(int n_theta = 48, int k = 8, double radius = 1.0, double length = 8.0) {
  SliverPrism p{{}, n_theta, k, length, 2 * radius * std::sin(M_PI / n_theta), {}};
  for (int j = 0; j <= k + 1; ++j) p.z.push_back(-length / 2 + length * j / (k + 1));
  const Index n_side = static_cast<Index>(n_theta) * (k + 2);
  p.mesh.v.resize(n_side + 2, 3);
  for (int i = 0; i < n_theta; ++i)
    for (int j = 0; j <= k + 1; ++j) {
      const double t = 2 * M_PI * i / n_theta;
      p.mesh.v.row(p.vertex(i, j)) << radius * std::cos(t), radius * std::sin(t), p.z[j];
    }
  const Index bottom = n_side, top = n_side + 1;
  p.mesh.v.row(bottom) << 0, 0, -length / 2;
  p.mesh.v.row(top) << 0, 0, length / 2;
  p.mesh.f.resize(static_cast<Index>(n_theta) * (2 * (k + 1) + 2), 3);
  Index f = 0;
  for (int i = 0; i < n_theta; ++i) {
    for (int j = 0; j <= k; ++j)
      p.mesh.f.row(f++) << p.vertex(i, j), p.vertex(i + 1, 0), p.vertex(i, j + 1);
    for (int j = 0; j <= k; ++j)
      p.mesh.f.row(f++) << p.vertex(i + 1, j), p.vertex(i + 1, j + 1), p.vertex(i, k + 1);
    p.mesh.f.row(f++) << bottom, p.vertex(i + 1, 0), p.vertex(i, 0);
    p.mesh.f.row(f++) << top, p.vertex(i, k + 1), p.vertex(i + 1, k + 1);
  }
  return p;
}

struct ErrorStats {
  double mean = 0, max = 0;
  Index count = 0;
};

// Relative error |d − d*| / d* over the vertices farther than `min_exact` from the source: at
// a point source every discretisation has an O(h) absolute error, which is no statement about
// accuracy once divided by a distance of one edge.
ErrorStats relative_error(const VectorXd& d, const VectorXd& exact, double min_exact) {
  ErrorStats s;
  for (Index i = 0; i < d.size(); ++i) {
    if (exact[i] < min_exact) continue;
    const double e = std::abs(d[i] - exact[i]) / exact[i];
    s.mean += e;
    s.max = std::max(s.max, e);
    ++s.count;
  }
  if (s.count) s.mean /= static_cast<double>(s.count);
  return s;
}

VectorXd great_circle(const TestMesh& m, Index source) {
  VectorXd d(m.v.rows());
  for (Index i = 0; i < m.v.rows(); ++i)
    d[i] = std::acos(std::clamp(m.v.row(i).dot(m.v.row(source)), -1.0, 1.0));
  return d;
}

// Sphere errors of one method at one icosphere level, averaged over a few sources.
ErrorStats sphere_error(GeodesicMethod method, int level) {
  const TestMesh m = test::icosphere(level);
  auto solver = make_geodesic_solver(m.v, m.f, method);
  const double h = mean_edge_length(m);
  ErrorStats total;
  const Index n = m.v.rows();
  for (Index s : {Index{0}, n / 3, n - 1}) {
    const ErrorStats e = relative_error(solver->distance(s), great_circle(m, s), 2 * h);
    total.mean += e.mean / 3;
    total.max = std::max(total.max, e.max);
    total.count += e.count;
  }
  std::printf("[   info   ] sphere level %d (%lld vertices) %-13s mean rel. error %.4f, max %.4f\n",
              level, static_cast<long long>(n), geodesic_method_name(method), total.mean,
              total.max);
  return total;
}

// A shape with no rotational symmetry, so μ has a clear structure and the FPS bases are
// well-defined: an icosphere stretched into a bent, lopsided ellipsoid.
TestMesh lumpy(int level = 3) {
  TestMesh m = test::icosphere(level);
  for (Index i = 0; i < m.v.rows(); ++i) {
    const double x = m.v(i, 0), y = m.v(i, 1), z = m.v(i, 2);
    m.v.row(i) << 2.0 * x, 1.2 * y + 0.15 * x * x, z + 0.4 * x * x + 0.2 * std::max(0.0, x) * y;
  }
  return m;
}

// Rotation about a generic axis, uniform scale and a translation.
TestMesh moved(const TestMesh& m, double scale) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  TestMesh out = m;
  for (Index i = 0; i < m.v.rows(); ++i)
    out.v.row(i) = (scale * R * m.v.row(i).transpose() + Eigen::Vector3d(3, -1, 2)).transpose();
  return out;
}

TestMesh open_sphere() {
  TestMesh m = test::icosphere(2);
  Faces f = m.f.bottomRows(m.f.rows() - 1);
  m.f = f;
  return m;
}

}  // namespace

TEST(Geodesic, HeatMatchesGreatCirclesOnIcosphere) {
  const ErrorStats e = sphere_error(GeodesicMethod::Heat, 4);
  EXPECT_LT(e.mean, 0.05);
  EXPECT_LT(e.max, 0.15);
  // Refinement converges: level 5 is more accurate than level 3.
  EXPECT_LT(sphere_error(GeodesicMethod::Heat, 5).mean, sphere_error(GeodesicMethod::Heat, 3).mean);
}

TEST(Geodesic, HeatDirectAlsoWorksOnGoodTriangulations) {
  const TestMesh m = test::icosphere(4);
  HeatGeodesicSolver idt(m.v, m.f, true), direct(m.v, m.f, false);
  EXPECT_TRUE(idt.intrinsic_delaunay());
  EXPECT_FALSE(direct.intrinsic_delaunay());
  const VectorXd exact = great_circle(m, 7);
  const double h = mean_edge_length(m);
  const ErrorStats e_direct = relative_error(direct.distance(7), exact, 2 * h);
  const ErrorStats e_idt = relative_error(idt.distance(7), exact, 2 * h);
  std::printf("[   info   ] icosphere(4) heat direct mean %.4f max %.4f; intrinsic Delaunay mean "
              "%.4f max %.4f\n", e_direct.mean, e_direct.max, e_idt.mean, e_idt.max);
  // The icosphere is already Delaunay: both variants see the same Laplacian.
  EXPECT_LT(e_direct.mean, 0.05);
  EXPECT_NEAR(e_direct.mean, e_idt.mean, 0.01);
}

TEST(Geodesic, DijkstraAndFastMarchingOnIcosphere) {
  const ErrorStats plain = sphere_error(GeodesicMethod::Dijkstra, 4);
  const ErrorStats fmm = sphere_error(GeodesicMethod::FastMarching, 4);
  // Plain Dijkstra's metrication error does not vanish under refinement; the triangle update
  // removes most of it.
  EXPECT_LT(plain.mean, 0.12);
  EXPECT_LT(fmm.mean, 0.02);
  EXPECT_LT(fmm.mean, plain.mean / 2);
  EXPECT_LT(fmm.max, 0.1);
}

TEST(Geodesic, FastMarchingNeverLongerThanDijkstra) {
  // Triangle updates only ever lower a tentative distance below the edge-path one.
  const TestMesh m = lumpy(3);
  DijkstraGeodesicSolver plain(m.v, m.f, false), fmm(m.v, m.f, true);
  for (Index s : {Index{0}, Index{77}, m.v.rows() - 1}) {
    const VectorXd gap = plain.distance(s) - fmm.distance(s);
    EXPECT_GE(gap.minCoeff(), -1e-12);
    EXPECT_GT(gap.maxCoeff(), 0.01);  // and they do improve on it
  }
}

TEST(Geodesic, UnrolledDistancesOnCylinder) {
  const Cylinder c = cylinder();
  const int j0 = c.n_z / 2;
  const Index source = c.vertex(0, j0);
  VectorXd exact = VectorXd::Constant(c.mesh.v.rows(), -1);
  for (int j = 0; j <= c.n_z; ++j) {
    // Far from the caps only: there the unrolled strip is the whole story.
    if (std::abs(c.z(j)) > c.length / 2 - 1.5) continue;
    for (int i = 0; i < c.n_theta; ++i) {
      const int k = std::min(i, c.n_theta - i);
      exact[c.vertex(i, j)] = std::hypot(k * c.chord, c.z(j) - c.z(j0));
    }
  }
  const double h = mean_edge_length(c.mesh);
  for (GeodesicMethod method : kAllMethods) {
    auto solver = make_geodesic_solver(c.mesh.v, c.mesh.f, method);
    const VectorXd d = solver->distance(source);
    const ErrorStats e = relative_error(d, exact, 2 * h);  // exact = −1 marks "no reference"
    std::printf("[   info   ] cylinder (%lld vertices) %-13s mean rel. error %.4f, max %.4f\n",
                static_cast<long long>(c.mesh.v.rows()), geodesic_method_name(method), e.mean,
                e.max);
    EXPECT_GT(e.count, 1000);
    if (method == GeodesicMethod::Dijkstra) {
      // All diagonals run one way: paths against them zig-zag, up to √2 − 1 too long.
      EXPECT_LT(e.mean, 0.25);
      EXPECT_LT(e.max, 0.42);
    } else {
      EXPECT_LT(e.mean, 0.03);
      EXPECT_LT(e.max, 0.15);
    }
  }
}

TEST(IntrinsicDelaunay, AtLeastAsAccurateOnIcosphere) {
  // The icosphere is already (intrinsically) Delaunay: no flip, and the same answer up to the
  // round-off of reading edge lengths instead of positions.
  const ErrorStats fmm = sphere_error(GeodesicMethod::FastMarching, 4);
  const ErrorStats idt = sphere_error(GeodesicMethod::FastMarchingIntrinsic, 4);
  EXPECT_LE(idt.mean, fmm.mean * (1 + 1e-6));
  EXPECT_LE(idt.max, fmm.max * (1 + 1e-6));
  const TestMesh m = test::icosphere(3);
  EXPECT_EQ(DijkstraGeodesicSolver(m.v, m.f, true, true, true).intrinsic_flips(), 0);
}

TEST(IntrinsicDelaunay, SliverStripsOnPrismAreExactAndNeverShort) {
  // The lateral strips are flat, so fast marching on a Delaunay triangulation of them is exact
  // for a point source: the iDT variant must be exact up to the single-precision wings (about
  // 1e-7 relative) and never below the exact distance by more than that, while the slivers cost
  // the input triangulation measurable error (measured: max 9e-5, min -2.6e-6 relative).
  const SliverPrism p = sliver_prism();
  const int j0 = (p.k + 1) / 2;
  const Index source = p.vertex(0, j0);
  VectorXd exact = VectorXd::Constant(p.mesh.v.rows(), -1);
  for (int i = 0; i < p.n_theta; ++i)
    for (int j = 0; j <= p.k + 1; ++j)
      if (std::abs(p.z[j]) <= p.length / 2 - 1.5)  // far from the caps
        exact[p.vertex(i, j)] = std::hypot(std::min(i, p.n_theta - i) * p.chord, p.z[j] - p.z[j0]);
  DijkstraGeodesicSolver fmm(p.mesh.v, p.mesh.f, true), idt(p.mesh.v, p.mesh.f, true, true, true);
  EXPECT_GT(idt.intrinsic_flips(), 0);
  EXPECT_EQ(idt.refused_flips(), 0);
  const VectorXd d_fmm = fmm.distance(source), d_idt = idt.distance(source);
  const ErrorStats e_fmm = relative_error(d_fmm, exact, 0.3);
  const ErrorStats e_idt = relative_error(d_idt, exact, 0.3);
  std::printf("[   info   ] sliver prism: fast marching mean %.2e max %.2e; on the iDT (%lld flips) "
              "mean %.2e max %.2e\n", e_fmm.mean, e_fmm.max,
              static_cast<long long>(idt.intrinsic_flips()), e_idt.mean, e_idt.max);
  EXPECT_GT(e_fmm.count, 200);
  EXPECT_LT(e_idt.max, 1e-6);
  EXPECT_LT(e_idt.mean, e_fmm.mean);
  EXPECT_LE(e_idt.max, e_fmm.max);
  for (Index v = 0; v < d_idt.size(); ++v)
    if (exact[v] > 0) EXPECT_GE(d_idt[v], exact[v] * (1 - 1e-6)) << v;
  // The lateral surface and its distances do not depend on the triangulation: both variants
  // agree with each other everywhere, caps included, to the input variant's error.
  EXPECT_LT((d_fmm - d_idt).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Geodesic, HeatOnLongEdgesAnswersForTheInputVertices) {
  // Three rings over a length of 8: the sides are 2.7-long slivers beside 0.13-long ring edges,
  // so with max_edge_ratio the heat solver works on a copy with the long edges split (heat.cpp).
  // The answer is still one distance per input vertex, zero at the source, and growing along the
  // ring away from it (its accuracy against exact geodesics is measured in test_geodesic.py and
  // benchmarks/bench_mu_accuracy.py).
  const Cylinder c = cylinder(48, 3);
  HeatGeodesicSolver heat(c.mesh.v, c.mesh.f, true, 2.0);
  EXPECT_EQ(heat.max_edge_ratio(), 2.0);
  EXPECT_THROW(HeatGeodesicSolver(c.mesh.v, c.mesh.f, true, 0.5), InvalidInputError);
  const Index source = c.vertex(0, 1);
  const VectorXd d = heat.distance(source);
  ASSERT_EQ(d.size(), c.mesh.v.rows());
  EXPECT_NEAR(d[source], 0.0, 1e-9);
  for (int k = 1; k <= 12; ++k) EXPECT_GT(d[c.vertex(k, 1)], d[c.vertex(k - 1, 1)]) << k;
  EXPECT_GT(d.minCoeff(), -1e-9);
  EXPECT_TRUE(d.allFinite());
}

TEST(Geodesic, DistancesAreSymmetric) {
  const TestMesh m = lumpy(4);
  const Index a = 5, b = m.v.rows() - 17;
  for (GeodesicMethod method : kAllMethods) {
    auto solver = make_geodesic_solver(m.v, m.f, method);
    const double ab = solver->distance(a)[b], ba = solver->distance(b)[a];
    std::printf("[   info   ] %-13s d(a,b) = %.6f, d(b,a) = %.6f\n", geodesic_method_name(method),
                ab, ba);
    // Shortest paths in an undirected graph are symmetric to round-off; the approximations
    // only up to their error (the heat method's is ~1-3% on this stretched mesh).
    const double tolerance = method == GeodesicMethod::Dijkstra ? 1e-12
                             : method == GeodesicMethod::Heat   ? 0.03
                                                                : 0.005;
    EXPECT_NEAR(ab, ba, tolerance * ab);
  }
}

TEST(Geodesic, SourceHasZeroDistanceAndOthersPositive) {
  const TestMesh m = test::torus();
  for (GeodesicMethod method : kAllMethods) {
    VectorXd d = geodesic_distance(m.v, m.f, {3}, method);
    EXPECT_NEAR(d[3], 0.0, 1e-12) << geodesic_method_name(method);
    d[3] = 1;
    EXPECT_GT(d.minCoeff(), 0.0) << geodesic_method_name(method);
    EXPECT_TRUE(d.allFinite());
  }
}

TEST(Geodesic, SeveralSourcesGiveTheNearest) {
  const TestMesh m = test::icosphere(3);
  const std::vector<Index> sources{0, 100, 500};
  for (GeodesicMethod method : kAllMethods) {
    auto solver = make_geodesic_solver(m.v, m.f, method);
    const VectorXd multi = solver->distance(sources);
    VectorXd nearest = solver->distance(sources[0]);
    for (std::size_t i = 1; i < sources.size(); ++i)
      nearest = nearest.cwiseMin(solver->distance(sources[i]));
    const double max_dev = (multi - nearest).cwiseAbs().maxCoeff();
    std::printf("[   info   ] %-13s multi-source vs min of singles: max deviation %.2e\n",
                geodesic_method_name(method), max_dev);
    // Heat takes the minimum of single-source solves and Dijkstra is exact on its graph; fast
    // marching near the boundary between two fronts may settle a vertex through a different
    // triangle than any single-source run would, a difference of the order of its error.
    const bool fmm = method == GeodesicMethod::FastMarching ||
                     method == GeodesicMethod::FastMarchingIntrinsic;
    EXPECT_LT(max_dev, fmm ? 0.01 : 1e-12);
    for (Index s : sources) EXPECT_NEAR(multi[s], 0.0, 1e-12);
    // Duplicates change nothing.
    EXPECT_LT((solver->distance({0, 100, 500, 100}) - multi).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Geodesic, SolverReportsItself) {
  const TestMesh m = test::icosphere(2);
  HeatGeodesicSolver heat(m.v, m.f);
  DijkstraGeodesicSolver dijkstra(m.v, m.f), fmm(m.v, m.f, true);
  EXPECT_EQ(heat.n_vertices(), m.v.rows());
  EXPECT_EQ(heat.method(), GeodesicMethod::Heat);
  EXPECT_EQ(dijkstra.method(), GeodesicMethod::Dijkstra);
  EXPECT_EQ(fmm.method(), GeodesicMethod::FastMarching);
  EXPECT_STREQ(geodesic_method_name(GeodesicMethod::FastMarching), "fast_marching");
  DijkstraGeodesicSolver idt(m.v, m.f, true, true, true);
  EXPECT_EQ(idt.method(), GeodesicMethod::FastMarchingIntrinsic);
  EXPECT_TRUE(idt.intrinsic_delaunay());
  EXPECT_FALSE(fmm.intrinsic_delaunay());
  EXPECT_EQ(fmm.intrinsic_flips(), 0);
  EXPECT_STREQ(geodesic_method_name(GeodesicMethod::FastMarchingIntrinsic), "fast_marching_idt");
  EXPECT_STREQ(base_sampling_name(BaseSampling::AreaUniform), "area_uniform");
  // The factorisation is reused: repeated queries agree exactly.
  EXPECT_EQ(heat.distance(4), heat.distance(4));
}

TEST(Geodesic, VertexAreasSumToSurfaceArea) {
  const TestMesh m = test::cube();
  const VectorXd a = vertex_areas(m.v, m.f);
  EXPECT_NEAR(a.sum(), 6.0, 1e-12);
  EXPECT_GT(a.minCoeff(), 0.0);
}

TEST(IntegralGeodesic, RangeAreasAndBases) {
  const TestMesh m = lumpy(3);
  const double area = vertex_areas(m.v, m.f).sum();
  for (GeodesicMethod method : kAllMethods)
    for (BaseSampling sampling : {BaseSampling::FarthestPoint, BaseSampling::AreaUniform}) {
      IntegralGeodesicOptions o;
      o.n_bases = 32;
      o.method = method;
      o.sampling = sampling;
      const auto r = integral_geodesic(m.v, m.f, o);
      SCOPED_TRACE(std::string(geodesic_method_name(method)) + "/" + base_sampling_name(sampling));
      ASSERT_EQ(r.mu.size(), m.v.rows());
      EXPECT_NEAR(r.mu.minCoeff(), 0.0, 1e-15);
      EXPECT_NEAR(r.mu.maxCoeff(), 1.0, 1e-15);
      EXPECT_GT(r.mu_raw.minCoeff(), 0.0);
      ASSERT_EQ(r.bases.size(), 32);
      EXPECT_EQ(std::set<Index>(r.bases.data(), r.bases.data() + 32).size(), 32u);
      EXPECT_NEAR(r.base_areas.sum(), area, 1e-9 * area);
      EXPECT_GT(r.base_areas.minCoeff(), 0.0);
      EXPECT_GE(r.seconds_factorize, 0.0);
      EXPECT_GE(r.seconds_total, r.seconds_distances);
      // μ is largest at extremities: the two tips of the stretched axis (x = ±2).
      Index arg_max = 0;
      r.mu.maxCoeff(&arg_max);
      EXPECT_GT(std::abs(m.v(arg_max, 0)), 1.5);
    }
}

TEST(IntegralGeodesic, FarthestPointBasesAreSpread) {
  // On the sphere FPS with k bases leaves no vertex farther than ~ the spacing of k evenly
  // spread points: covering radius ≈ sqrt(4π / k) for the unit sphere, up to a constant.
  const TestMesh m = test::icosphere(3);
  IntegralGeodesicOptions o;
  o.n_bases = 24;
  o.method = GeodesicMethod::FastMarching;
  const auto r = integral_geodesic(m.v, m.f, o);
  DijkstraGeodesicSolver solver(m.v, m.f, true);
  const std::vector<Index> bases(r.bases.data(), r.bases.data() + r.bases.size());
  const double covering = solver.distance(bases).maxCoeff();
  std::printf("[   info   ] 24 FPS bases on the unit sphere: covering radius %.3f (ideal ~ %.3f)\n",
              covering, std::sqrt(4 * M_PI / 24));
  EXPECT_LT(covering, 1.1 * std::sqrt(4 * M_PI / 24));
  // Voronoi cells of evenly spread bases have similar areas.
  EXPECT_LT(r.base_areas.maxCoeff() / r.base_areas.minCoeff(), 3.0);
}

TEST(IntegralGeodesic, InvariantToRotationAndScale) {
  const TestMesh m = lumpy(3);
  const TestMesh m2 = moved(m, 3.7);
  for (GeodesicMethod method : kAllMethods)
    for (BaseSampling sampling : {BaseSampling::FarthestPoint, BaseSampling::AreaUniform}) {
      IntegralGeodesicOptions o;
      o.n_bases = 32;
      o.method = method;
      o.sampling = sampling;
      o.seed = 11;
      const auto a = integral_geodesic(m.v, m.f, o);
      const auto b = integral_geodesic(m2.v, m2.f, o);
      const double dev = (a.mu - b.mu).cwiseAbs().maxCoeff();
      std::printf("[   info   ] %-13s %-14s rotation+scale: max |Δμ| = %.2e\n",
                  geodesic_method_name(method), base_sampling_name(sampling), dev);
      SCOPED_TRACE(std::string(geodesic_method_name(method)) + "/" + base_sampling_name(sampling));
      EXPECT_EQ(a.bases, b.bases);
      EXPECT_LT(dev, 1e-6);
      // Raw μ is a length times an area.
      EXPECT_NEAR(b.mu_raw.sum() / a.mu_raw.sum(), std::pow(3.7, 3), 1e-6 * std::pow(3.7, 3));
    }
}

TEST(IntegralGeodesic, SeedsAreDeterministic) {
  const TestMesh m = lumpy(3);
  IntegralGeodesicOptions o;
  o.n_bases = 16;
  o.sampling = BaseSampling::AreaUniform;
  o.method = GeodesicMethod::Dijkstra;
  o.seed = 5;
  const auto a = integral_geodesic(m.v, m.f, o), b = integral_geodesic(m.v, m.f, o);
  EXPECT_EQ(a.bases, b.bases);
  EXPECT_EQ(a.mu, b.mu);
  o.seed = 6;
  EXPECT_NE(integral_geodesic(m.v, m.f, o).bases, a.bases);
}

TEST(IntegralGeodesic, MethodsAgree) {
  // The solvers differ by a few percent pointwise (and pick slightly different FPS bases); μ, a
  // normalised sum over many bases, differs by about as much.
  const TestMesh m = lumpy(4);
  IntegralGeodesicOptions o;
  o.n_bases = 32;
  o.method = GeodesicMethod::Heat;
  const auto heat = integral_geodesic(m.v, m.f, o);
  o.method = GeodesicMethod::FastMarching;
  const auto fmm = integral_geodesic(m.v, m.f, o);
  const double dev = (heat.mu - fmm.mu).cwiseAbs().maxCoeff();
  const double mean_dev = (heat.mu - fmm.mu).cwiseAbs().mean();
  std::printf("[   info   ] μ heat vs fast marching: max |Δμ| = %.3f, mean %.4f\n", dev, mean_dev);
  EXPECT_LT(dev, 0.1);
  EXPECT_LT(mean_dev, 0.03);
}

TEST(IntegralGeodesic, BasesClampedToVertexCountAndTorusWorks) {
  const TestMesh t = test::tetrahedron();
  IntegralGeodesicOptions o;
  o.n_bases = 100;
  o.method = GeodesicMethod::Dijkstra;
  EXPECT_EQ(integral_geodesic(t.v, t.f, o).bases.size(), 4);
  const TestMesh torus = test::torus();
  o.n_bases = 16;
  o.method = GeodesicMethod::Heat;
  const auto r = integral_geodesic(torus.v, torus.f, o);
  EXPECT_TRUE(r.mu.allFinite());
  EXPECT_NEAR(r.mu.maxCoeff(), 1.0, 1e-15);
}

TEST(GeodesicErrors, OpenMeshIsAGeometryError) {
  const TestMesh m = open_sphere();
  EXPECT_THROW(HeatGeodesicSolver(m.v, m.f), GeometryError);
  EXPECT_THROW(DijkstraGeodesicSolver(m.v, m.f), GeometryError);
  EXPECT_THROW(geodesic_distance(m.v, m.f, {0}, GeodesicMethod::FastMarching), GeometryError);
  EXPECT_THROW(integral_geodesic(m.v, m.f), GeometryError);
  try {
    HeatGeodesicSolver solver(m.v, m.f);
    FAIL() << "no exception";
  } catch (const GeometryError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("HeatGeodesicSolver"), std::string::npos) << msg;
    EXPECT_NE(msg.find("boundary"), std::string::npos) << msg;
  }
}

TEST(GeodesicErrors, TwoComponentsAreAGeometryError) {
  const TestMesh m = test::two_copies(test::icosphere(1), 3.0);
  EXPECT_THROW(HeatGeodesicSolver(m.v, m.f), GeometryError);
  EXPECT_THROW(DijkstraGeodesicSolver(m.v, m.f), GeometryError);
}

TEST(GeodesicErrors, SourceOutOfRangeNamesTheIndex) {
  const TestMesh m = test::icosphere(2);  // 162 vertices
  for (GeodesicMethod method : kAllMethods) {
    auto solver = make_geodesic_solver(m.v, m.f, method);
    for (Index bad : {Index{162}, Index{-1}}) {
      try {
        solver->distance(std::vector<Index>{0, bad});
        FAIL() << "no exception for source " << bad;
      } catch (const InvalidInputError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("source vertex " + std::to_string(bad)), std::string::npos) << msg;
        EXPECT_NE(msg.find("[0, 162)"), std::string::npos) << msg;
      }
    }
    EXPECT_THROW(solver->distance(Index{1000}), InvalidInputError);
  }
}

TEST(GeodesicErrors, EmptySourceList) {
  const TestMesh m = test::icosphere(1);
  HeatGeodesicSolver solver(m.v, m.f);
  EXPECT_THROW(solver.distance(std::vector<Index>{}), InvalidInputError);
  EXPECT_THROW(geodesic_distance(m.v, m.f, {}), InvalidInputError);
}

TEST(GeodesicErrors, BadBaseCount) {
  const TestMesh m = test::icosphere(1);
  IntegralGeodesicOptions o;
  o.n_bases = 0;
  EXPECT_THROW(integral_geodesic(m.v, m.f, o), InvalidInputError);
}
