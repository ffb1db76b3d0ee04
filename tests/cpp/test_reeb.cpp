// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <set>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/reeb/reeb_graph.hpp"
#include "test_utils.hpp"

using namespace partgrasp;
using namespace partgrasp::reeb;

namespace {
double mesh_area(const test::TestMesh& m) {
  double a = 0;
  for (Index f = 0; f < m.f.rows(); ++f) {
    const Eigen::Vector3d p = m.v.row(m.f(f, 0)), q = m.v.row(m.f(f, 1)), r = m.v.row(m.f(f, 2));
    a += 0.5 * (q - p).cross(r - p).norm();
  }
  return a;
}
}  // namespace

TEST(ReebGraph, HeightOnSphereIsAChain) {
  const auto m = test::icosphere(4);
  const VectorXd z = m.v.col(2);
  const Index L = 8;
  const auto g = build_reeb_graph(m.v, m.f, z, L);
  ASSERT_EQ(static_cast<Index>(g.nodes.size()), L);
  ASSERT_EQ(static_cast<Index>(g.edges.size()), L - 1);
  double area = 0;
  for (Index k = 0; k < L; ++k) {
    EXPECT_EQ(g.nodes[k].level, k);
    area += g.nodes[k].area;
    // Archimedes: a band of height h on the unit sphere has area 2πh; the mesh is slightly inside.
    EXPECT_NEAR(g.nodes[k].area, 2 * M_PI * (2.0 / L), 0.02 * 2 * M_PI * (2.0 / L));
  }
  EXPECT_NEAR(area, mesh_area(m), 1e-9);
  for (const auto& e : g.edges) {
    EXPECT_EQ(e.upper, e.lower + 1);
    const double zc = -1.0 + 2.0 * (e.lower + 1) / L;  // isoline height
    EXPECT_NEAR(e.boundary_length, 2 * M_PI * std::sqrt(1 - zc * zc), 0.02);
  }
  // Every vertex and face maps to the node of its band.
  for (Index v = 0; v < m.v.rows(); ++v) {
    const Index k = std::min<Index>(L - 1, static_cast<Index>(std::floor((z(v) + 1) / 2 * L)));
    EXPECT_NEAR(static_cast<double>(g.nodes[g.vertex_node(v)].level), static_cast<double>(k), 1.0);
  }
}

TEST(ReebGraph, PiecesPartitionEveryFace) {
  const auto m = test::torus(32, 16);
  const VectorXd x = m.v.col(0);
  const auto g = build_reeb_graph(m.v, m.f, x, 12);
  VectorXd per_face = VectorXd::Zero(m.f.rows());
  for (Index i = 0; i < g.piece_face.size(); ++i) per_face(g.piece_face(i)) += g.piece_area(i);
  for (Index f = 0; f < m.f.rows(); ++f) {
    const Eigen::Vector3d p = m.v.row(m.f(f, 0)), q = m.v.row(m.f(f, 1)), r = m.v.row(m.f(f, 2));
    EXPECT_NEAR(per_face(f), 0.5 * (q - p).cross(r - p).norm(), 1e-12);
  }
}

TEST(ReebGraph, TorusHasALoop) {
  // A torus lying flat, function x: one component at each end, two arcs in between.
  const auto m = test::torus(48, 24);
  const VectorXd x = m.v.col(0);
  const auto g = build_reeb_graph(m.v, m.f, x, 10);
  std::map<Index, int> per_level;
  for (const auto& n : g.nodes) per_level[n.level]++;
  EXPECT_EQ(per_level[0], 1);
  EXPECT_EQ(per_level[9], 1);
  EXPECT_EQ(per_level[5], 2);
  // Cycle rank E - V + 1 of a connected graph = number of independent loops = genus here.
  EXPECT_EQ(static_cast<Index>(g.edges.size()) - static_cast<Index>(g.nodes.size()) + 1, 1);
}

TEST(ReebGraph, ConstantFunctionIsOneNode) {
  const auto m = test::icosphere(2);
  const auto g = build_reeb_graph(m.v, m.f, VectorXd::Constant(m.v.rows(), 0.3), 16);
  EXPECT_EQ(g.nodes.size(), 1u);
  EXPECT_TRUE(g.edges.empty());
}

TEST(ReebGraph, ValuesOnLevelBoundariesAreHandled) {
  // Quantised values land exactly on boundaries: the perturbation must keep the graph valid.
  const auto m = test::icosphere(3);
  VectorXd z = m.v.col(2);
  for (Index i = 0; i < z.size(); ++i) z(i) = std::round(z(i) * 4) / 4;
  const auto g = build_reeb_graph(m.v, m.f, z, 8);
  double area = 0;
  for (const auto& n : g.nodes) area += n.area;
  EXPECT_NEAR(area, mesh_area(m), 1e-9);
  for (const auto& e : g.edges) EXPECT_EQ(g.nodes[e.upper].level, g.nodes[e.lower].level + 1);
}

TEST(ReebGraph, RejectsBadInput) {
  const auto m = test::icosphere(1);
  const VectorXd z = m.v.col(2);
  EXPECT_THROW(build_reeb_graph(m.v, m.f, VectorXd::Zero(3), 8), InvalidInputError);
  EXPECT_THROW(build_reeb_graph(m.v, m.f, z, 0), InvalidInputError);
  VectorXd bad = z;
  bad(4) = NAN;
  try {
    build_reeb_graph(m.v, m.f, bad, 8);
    FAIL();
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 4"), std::string::npos);
  }
  Faces open = m.f.topRows(m.f.rows() - 1);
  EXPECT_THROW(build_reeb_graph(m.v, open, z, 8), GeometryError);
}

TEST(Parts, SymmetricSplitGivesThreeParts) {
  // |z| on a sphere: minimum ring at the equator, two caps of equal girth: neither dominates.
  const auto m = test::icosphere(4);
  const VectorXd f = m.v.col(2).cwiseAbs();
  const auto g = build_reeb_graph(m.v, m.f, f, 8);
  PartOptions structural;
  structural.concavity_threshold = 0;  // the structural rules alone
  const auto s = segment_parts(m.v, m.f, g, structural);
  ASSERT_EQ(s.parts.size(), 3u);
  EXPECT_NEAR(s.parts[0].relative_area, s.parts[1].relative_area, 0.02);
  EXPECT_NEAR(s.parts[0].relative_area + s.parts[1].relative_area + s.parts[2].relative_area, 1.0, 1e-9);
  EXPECT_EQ(s.edges.size(), 2u);
  // The two caps are on opposite sides.
  std::set<Index> north, south;
  for (Index v = 0; v < m.v.rows(); ++v) {
    if (m.v(v, 2) > 0.6) north.insert(s.vertex_part(v));
    if (m.v(v, 2) < -0.6) south.insert(s.vertex_part(v));
  }
  ASSERT_EQ(north.size(), 1u);
  ASSERT_EQ(south.size(), 1u);
  EXPECT_NE(*north.begin(), *south.begin());
}

TEST(Parts, FlatJunctionsAreMerged) {
  // The same split on a smooth sphere has no concave crease at either junction: by the minima
  // rule it is no part boundary, and the concavity criterion merges it away.
  const auto m = test::icosphere(4);
  const VectorXd f = m.v.col(2).cwiseAbs();
  const auto g = build_reeb_graph(m.v, m.f, f, 8);
  PartOptions minima_rule_only;
  minima_rule_only.flat_merge_keeps_tips_apart = false;
  const auto s = segment_parts(m.v, m.f, g, minima_rule_only);
  EXPECT_EQ(s.parts.size(), 1u);
  EXPECT_EQ(s.merged_flat_junctions, 2);
  // Each pole is a maximum of f persisting over its whole range (the second one dies only at the
  // equator, 8 levels down): two tips, which a creaseless merge keeps apart by default.
  const auto tips = segment_parts(m.v, m.f, g, PartOptions{});
  EXPECT_EQ(tips.parts.size(), 2u);
  EXPECT_EQ(tips.merged_flat_junctions, 1);
}

TEST(Parts, FlatJunctionsAreMergedInWindowMode) {
  const auto m = test::icosphere(4);
  const VectorXd f = m.v.col(2).cwiseAbs();
  const auto g = build_reeb_graph(m.v, m.f, f, 8);
  PartOptions window;
  window.concavity_radius = 0;  // creases counted over a window of levels instead
  window.flat_merge_keeps_tips_apart = false;
  const auto s = segment_parts(m.v, m.f, g, window);
  EXPECT_EQ(s.parts.size(), 1u);
}

TEST(ReebGraph, IsolinesSumToEdgeLengths) {
  const auto m = test::torus(32, 16);
  const VectorXd x = m.v.col(0);
  const auto g = build_reeb_graph(m.v, m.f, x, 9);
  VectorXd per_edge = VectorXd::Zero(static_cast<Index>(g.edges.size()));
  for (Index i = 0; i < g.isoline_edge.size(); ++i) per_edge(g.isoline_edge(i)) += g.isoline_length(i);
  for (std::size_t e = 0; e < g.edges.size(); ++e)
    EXPECT_NEAR(per_edge(static_cast<Index>(e)), g.edges[e].boundary_length, 1e-12);
}

TEST(Parts, DominantContinuationStaysInThePart) {
  // Height on a sphere: a 1 -> 1 chain everywhere: one part whatever the levels.
  const auto m = test::icosphere(3);
  const VectorXd z = m.v.col(2);
  const auto g = build_reeb_graph(m.v, m.f, z, 16);
  const auto s = segment_parts(m.v, m.f, g, PartOptions{});
  EXPECT_EQ(s.parts.size(), 1u);
  EXPECT_TRUE(s.edges.empty());
}

TEST(Parts, LoopSurvivesAsTwoJunctions) {
  const auto m = test::torus(48, 24);
  const VectorXd x = m.v.col(0);
  const auto g = build_reeb_graph(m.v, m.f, x, 10);
  PartOptions structural;
  structural.concavity_threshold = 0;
  const auto s = segment_parts(m.v, m.f, g, structural);
  // Bottom cap, then two comparable arcs that close at the top into one part.
  ASSERT_EQ(s.parts.size(), 2u);
  ASSERT_EQ(s.edges.size(), 1u);
  EXPECT_EQ(s.edges[0].junctions, 2);
}

TEST(Parts, SmallPartsAreMerged) {
  const auto m = test::torus(48, 24);
  const VectorXd x = m.v.col(0);
  const auto g = build_reeb_graph(m.v, m.f, x, 10);
  PartOptions o;
  o.min_part_area = 0.4;  // the end cap holds 31% of the area
  const auto s = segment_parts(m.v, m.f, g, o);
  EXPECT_EQ(s.parts.size(), 1u);
  EXPECT_GE(s.merged_small_parts, 1);
  for (Index f = 0; f < m.f.rows(); ++f) EXPECT_EQ(s.face_part(f), 0);
}

TEST(Parts, AttributesArePrincipalAxes) {
  // An elongated ellipsoid: one part whose principal axis is x and whose extent is its length.
  auto m = test::icosphere(3);
  m.v.col(0) *= 3.0;
  const VectorXd z = m.v.col(2);
  const auto g = build_reeb_graph(m.v, m.f, z, 4);
  const auto s = segment_parts(m.v, m.f, g, PartOptions{});
  ASSERT_EQ(s.parts.size(), 1u);
  EXPECT_NEAR(std::abs(s.parts[0].principal_axis[0]), 1.0, 1e-3);
  EXPECT_NEAR(s.parts[0].extents[0], 6.0, 0.05);
  EXPECT_NEAR(s.parts[0].relative_area, 1.0, 1e-12);
}

TEST(Parts, RejectsBadOptionsAndMismatchedGraph) {
  const auto m = test::icosphere(2);
  const VectorXd z = m.v.col(2);
  const auto g = build_reeb_graph(m.v, m.f, z, 4);
  PartOptions bad;
  bad.min_part_area = 1.5;
  EXPECT_THROW(segment_parts(m.v, m.f, g, bad), InvalidInputError);
  bad = PartOptions{};
  bad.dominance_ratio = 0.5;
  EXPECT_THROW(segment_parts(m.v, m.f, g, bad), InvalidInputError);
  bad = PartOptions{};
  bad.tip_persistence = 1.5;
  EXPECT_THROW(segment_parts(m.v, m.f, g, bad), InvalidInputError);
  const auto other = test::icosphere(1);
  EXPECT_THROW(segment_parts(other.v, other.f, g, PartOptions{}), InvalidInputError);
}

