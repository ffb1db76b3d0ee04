// SPDX-License-Identifier: BSD-3-Clause
// The min-cut boundary refinement (Katz & Tal 2003, §4). The expected figures are those of the
// Python reference, partgrasp.boundaries._refine_boundaries_py, on the same mesh
// (tests/python/test_boundaries.py builds it identically and checks the same numbers), so this
// suite pins the C++ to the Python without running Python.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/reeb/boundaries.hpp"
#include "test_utils.hpp"

using namespace partgrasp;
using namespace partgrasp::reeb;

namespace {

// A thick cylinder (radius 1, z in [-2, 0]) under a thin one (radius 0.5, z in [0, 2]), its
// circles rounded to multiples of 1/64 so that the C++ and numpy builders give the same bits:
// a concave crease where the thin one meets the step (z = 0, radius 0.5).
test::TestMesh dyadic_stepped_cylinder(int n_around = 32, int per_unit = 8) {
  const double corners[4][2] = {{1.0, -2.0}, {1.0, 0.0}, {0.5, 0.0}, {0.5, 2.0}};
  std::vector<std::pair<double, double>> profile{{corners[0][0], corners[0][1]}};
  for (int c = 0; c < 3; ++c) {
    const double r0 = corners[c][0], z0 = corners[c][1], r1 = corners[c + 1][0],
                 z1 = corners[c + 1][1];
    const int k =
        std::max(1, static_cast<int>(std::lround(std::hypot(r1 - r0, z1 - z0) * per_unit)));
    for (int i = 1; i <= k; ++i) {
      const double t = static_cast<double>(i) / k;
      profile.emplace_back(r0 + (r1 - r0) * t, z0 + (z1 - z0) * t);
    }
  }
  const Index rings = static_cast<Index>(profile.size());
  test::TestMesh m;
  m.v.resize(rings * n_around + 2, 3);
  m.v.row(0) << 0.0, 0.0, -2.0;
  for (Index i = 0; i < rings; ++i)
    for (int j = 0; j < n_around; ++j) {
      const double theta = 2 * M_PI * j / n_around;
      const double cx = std::nearbyint(64 * std::cos(theta)) / 64;
      const double cy = std::nearbyint(64 * std::sin(theta)) / 64;
      m.v.row(1 + i * n_around + j) << profile[i].first * cx, profile[i].first * cy,
          profile[i].second;
    }
  const Index top = m.v.rows() - 1;
  m.v.row(top) << 0.0, 0.0, 2.0;
  auto ring = [&](Index i, int j) { return 1 + i * n_around + (j % n_around); };
  // Face order as numpy's builder stacks them: the bottom fan, then per band of the profile
  // all its first triangles and then all its second ones, then the top fan.
  std::vector<std::array<Index, 3>> ordered;
  for (int j = 0; j < n_around; ++j) ordered.push_back({0, ring(0, j + 1), ring(0, j)});
  for (Index i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < n_around; ++j)
      ordered.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
    for (int j = 0; j < n_around; ++j)
      ordered.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
  }
  for (int j = 0; j < n_around; ++j)
    ordered.push_back({ring(rings - 1, j), ring(rings - 1, j + 1), top});
  m.f.resize(static_cast<Index>(ordered.size()), 3);
  for (Index r = 0; r < m.f.rows(); ++r) m.f.row(r) << ordered[r][0], ordered[r][1], ordered[r][2];
  return m;
}

Eigen::Vector3d centroid(const test::TestMesh& m, Index f) {
  // numpy's mean over the three corners: ((p0 + p1) + p2) / 3.
  return ((m.v.row(m.f(f, 0)) + m.v.row(m.f(f, 1))) + m.v.row(m.f(f, 2))).transpose() / 3.0;
}

IndexVector labels_above(const test::TestMesh& m, double z, double z2 = INFINITY) {
  IndexVector lab(m.f.rows());
  for (Index f = 0; f < m.f.rows(); ++f) {
    const double c = centroid(m, f).z();
    lab[f] = c > z2 ? 2 : (c > z ? 1 : 0);
  }
  return lab;
}

}  // namespace

TEST(Boundaries, DyadicCylinderIsTheOneThePythonTestBuilds) {
  const auto m = dyadic_stepped_cylinder();
  EXPECT_EQ(m.v.rows(), 1186);
  EXPECT_EQ(m.f.rows(), 2368);
}

TEST(Boundaries, CutMovesAnOffsetBoundaryOntoTheConcaveCrease) {
  const auto m = dyadic_stepped_cylinder();
  const IndexVector lab = labels_above(m, 0.8);
  const auto r = refine_boundaries(m.v, m.f, lab, 2.0);
  // The Python reference's result on this mesh.
  ASSERT_EQ(r.log.size(), 1u);
  EXPECT_EQ(r.log[0], "parts 0-1: 416 faces moved, cut 88336 -> 304");
  EXPECT_EQ(r.moved_faces, 416);
  EXPECT_EQ(r.face_labels.sum(), 1056);
  // Exactly the thin cylinder's faces are part 1 now.
  for (Index f = 0; f < m.f.rows(); ++f) {
    const Eigen::Vector3d c = centroid(m, f);
    EXPECT_EQ(r.face_labels[f], (c.z() > 0 && std::hypot(c.x(), c.y()) < 0.75) ? 1 : 0) << f;
  }
}

TEST(Boundaries, TiesBetweenMinimumCutsGoToTheMinimalSourceSide) {
  // Part 1-2's boundary lies on a straight cylinder: every ring costs the same, so several cuts
  // are minimum; the Python takes the residual reachability from the source, the minimal one.
  const auto m = dyadic_stepped_cylinder();
  const auto r = refine_boundaries(m.v, m.f, labels_above(m, 0.8, 1.5));
  ASSERT_EQ(r.log.size(), 2u);
  EXPECT_EQ(r.log[0], "parts 0-1: 416 faces moved, cut 88336 -> 304");
  EXPECT_EQ(r.log[1], "parts 1-2: 320 faces moved, cut 31280 -> 31280");
}

TEST(Boundaries, NarrowBandMovesOnlyInsideIt) {
  const auto m = dyadic_stepped_cylinder();
  const auto r = refine_boundaries(m.v, m.f, labels_above(m, 0.8), 0.2);
  ASSERT_EQ(r.log.size(), 1u);
  EXPECT_EQ(r.log[0], "parts 0-1: 96 faces moved, cut 88336 -> 31280");
}

TEST(Boundaries, ZeroBandWidthOrOnePartChangesNothing) {
  const auto m = dyadic_stepped_cylinder();
  const IndexVector lab = labels_above(m, 0.8);
  const auto r = refine_boundaries(m.v, m.f, lab, 0.0);
  EXPECT_EQ(r.moved_faces, 0);
  EXPECT_TRUE(r.log.empty());
  EXPECT_TRUE((r.face_labels.array() == lab.array()).all());
  const auto one = refine_boundaries(m.v, m.f, IndexVector::Zero(m.f.rows()));
  EXPECT_EQ(one.moved_faces, 0);
}

TEST(Boundaries, CutCreasesReadTheCreaseOnTheCutNotOnTheOffsetBoundary) {
  // The boundary at z = 0.8 lies on the thin cylinder (no crease); the cut refine_boundaries
  // takes runs round the 90° concave crease at z = 0 (radius 0.5), so its crease per unit length
  // is π/2 and its length the crease ring's 32 edges.
  const auto m = dyadic_stepped_cylinder();
  const IndexVector lab = labels_above(m, 0.8);
  const auto before = boundary_creases(m.v, m.f, lab);
  ASSERT_EQ(before.size(), 1u);
  EXPECT_EQ(before[0].a, 0);
  EXPECT_EQ(before[0].b, 1);
  // (The circles rounded to 1/64 leave dihedral angles of ~1e-8 rad along the cylinder.)
  EXPECT_LT(before[0].crease / before[0].length, 1e-6);
  EXPECT_EQ(before[0].midpoints.size(), before[0].lengths.size());
  for (const bool sequential : {false, true}) {
    IndexVector cut_labels;
    const auto cut = cut_creases(m.v, m.f, lab, 2.0, 0.03, 0.5, sequential, &cut_labels);
    ASSERT_EQ(cut.size(), 1u);
    EXPECT_NEAR(cut[0].crease / cut[0].length, M_PI / 2, 1e-9) << sequential;
    EXPECT_EQ(cut[0].lengths.size(), 32u);
    for (const auto& p : cut[0].midpoints) EXPECT_NEAR(p[2], 0.0, 1e-12);
    // The scoring form applies no cut; the sequential one returns the refined labels.
    EXPECT_EQ(cut_labels.sum(), sequential ? 1056 : lab.sum());
  }
  // refine_boundaries itself is unchanged by its scoring form.
  EXPECT_EQ(refine_boundaries(m.v, m.f, lab, 2.0).log[0],
            "parts 0-1: 416 faces moved, cut 88336 -> 304");
}

TEST(Boundaries, SequentialCutCreasesReturnTheCutsRefineBoundariesRefuses) {
  // A third part (2) holds a sector of the thick cylinder and its step, up to the crease. The
  // cut of 0-1 runs round the crease, which it reaches beside part 2 as well, so taking it would
  // make parts 1 and 2 adjacent: refine_boundaries refuses it and keeps the offset boundary at
  // z = 0.8, where the surface does not fold. With refused_on_cut the sequential scoring also
  // returns the cut it refused (its 0-1 edges on the 90° crease: π/2), marked, after the
  // boundaries, which are those refine_boundaries leaves (the kept one ~0). Built-in fourleg 9's
  // hind leg is this case: its crease passes within a face of the rump's part.
  const auto m = dyadic_stepped_cylinder();
  IndexVector lab = labels_above(m, 0.8);
  for (Index f = 0; f < m.f.rows(); ++f) {
    const Eigen::Vector3d c = centroid(m, f);
    if (c.z() <= 0 && std::abs(std::atan2(c.y(), c.x())) < 0.6) lab[f] = 2;
  }
  // The Python reference's log (partgrasp.boundaries._refine_boundaries_py) on these labels.
  const auto refined = refine_boundaries(m.v, m.f, lab, 2.0);
  ASSERT_EQ(refined.log.size(), 2u);
  EXPECT_EQ(refined.log[0], "parts 0-1: kept (the cut would change the part graph)");
  EXPECT_EQ(refined.log[1], "parts 0-2: unchanged (cut 66222)");
  for (const bool on_cut : {false, true}) {
    IndexVector cut_labels;
    const auto cut =
        cut_creases(m.v, m.f, lab, 2.0, 0.03, 0.5, true, &cut_labels, nullptr, on_cut);
    ASSERT_EQ(cut.size(), on_cut ? 3u : 2u);
    EXPECT_TRUE((cut_labels.array() == lab.array()).all()) << "a refused cut is not applied";
    for (int k = 0; k < 2; ++k) {  // the boundaries, pairs in order, as boundary_creases reads
      EXPECT_EQ(cut[k].a, 0);
      EXPECT_EQ(cut[k].b, k + 1);
      EXPECT_FALSE(cut[k].refused);
    }
    EXPECT_LT(cut[0].crease / cut[0].length, 1e-6);  // the kept boundary at z = 0.8
    if (!on_cut) continue;
    EXPECT_TRUE(cut[2].refused);
    EXPECT_EQ(cut[2].a, 0);
    EXPECT_EQ(cut[2].b, 1);
    EXPECT_NEAR(cut[2].crease / cut[2].length, M_PI / 2, 1e-9);
    for (const auto& p : cut[2].midpoints) EXPECT_NEAR(p[2], 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(cut[2].curve_length, cut_curve_length(cut[2]));
  }
}

TEST(Boundaries, DualGraphTellsConcaveFromConvexEdges) {
  const auto m = dyadic_stepped_cylinder();
  const auto g = dual_graph(m.v, m.f, 0.1);
  int crease = 0, rim = 0;
  for (Index e = 0; e < g.face_a.size(); ++e) {
    const auto p = m.v.row(g.edge_v(e, 0)), q = m.v.row(g.edge_v(e, 1));
    if (p.z() != 0 || q.z() != 0) continue;
    const double rp = std::hypot(p.x(), p.y()), rq = std::hypot(q.x(), q.y());
    if (std::abs(rp - 0.5) < 0.05 && std::abs(rq - 0.5) < 0.05) {
      ++crease;
      EXPECT_NEAR(g.ang_dist[e], 1.0, 1e-3);  // a right angle, concave: η = 1
    } else if (std::abs(rp - 1.0) < 0.05 && std::abs(rq - 1.0) < 0.05) {
      ++rim;
      EXPECT_NEAR(g.ang_dist[e], 0.1, 1e-4);  // a right angle, convex: η = 0.1
    }
  }
  EXPECT_EQ(crease, 32);
  EXPECT_EQ(rim, 32);
  // Every edge of a closed mesh once: E = 3F / 2.
  EXPECT_EQ(g.face_a.size(), 3 * m.f.rows() / 2);
  const IndexVector c = cut_capacities(g);
  EXPECT_EQ(c.maxCoeff(), 10000);
  EXPECT_GE(c.minCoeff(), 1);
}

TEST(Boundaries, RejectsMalformedInput) {
  auto m = dyadic_stepped_cylinder();
  IndexVector lab = labels_above(m, 0.8);
  EXPECT_THROW(refine_boundaries(m.v, m.f, lab.head(10)), InvalidInputError);
  IndexVector neg = lab;
  neg[0] = -1;
  EXPECT_THROW(refine_boundaries(m.v, m.f, neg), InvalidInputError);
  EXPECT_THROW(refine_boundaries(m.v, m.f, lab, 1.5, 0.03, 0.0), InvalidInputError);
  Faces bad = m.f;
  bad(3, 1) = m.v.rows();
  EXPECT_THROW(refine_boundaries(m.v, bad, lab), InvalidInputError);
  EXPECT_THROW(dual_graph(m.v, bad), InvalidInputError);
  Vertices nan = m.v;
  nan(0, 0) = NAN;
  EXPECT_THROW(refine_boundaries(nan, m.f, lab), InvalidInputError);
}
