// SPDX-License-Identifier: BSD-3-Clause
// Algorithm 1 in C++: the eq. (1)-(2) voter, the part frame, and the trial loop on a bar.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/graspmap/algorithm1.hpp"

using namespace partgrasp;
using namespace partgrasp::graspmap;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Closed cylinder along z (radius r, from z0 to z1, n segments, rings along the length so the
// triangles stay small), outward oriented; samples on its side with outward normals.
void bar(double r, double z0, double z1, int n, int rings, Vertices& V, Faces& F) {
  V.resize(n * (rings + 1) + 2, 3);
  for (int j = 0; j <= rings; ++j) {
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * kPi * i / n;
      V.row(j * n + i) << r * std::cos(a), r * std::sin(a), z0 + (z1 - z0) * j / rings;
    }
  }
  const int b = n * (rings + 1), t = b + 1;
  V.row(b) << 0, 0, z0;
  V.row(t) << 0, 0, z1;
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < n; ++i) {
      const int i1 = (i + 1) % n;
      f.push_back({j * n + i, j * n + i1, (j + 1) * n + i1});
      f.push_back({j * n + i, (j + 1) * n + i1, (j + 1) * n + i});
    }
  }
  for (int i = 0; i < n; ++i) {
    const int i1 = (i + 1) % n;
    f.push_back({b, i1, i});
    f.push_back({t, rings * n + i, rings * n + i1});
  }
  F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) F.row(static_cast<Eigen::Index>(k)) = f[k].cast<Index>().transpose();
}

void side_samples(double r, double z0, double z1, int n, Vertices& P, Vertices& N) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> ua(0, 2 * kPi), uz(z0, z1);
  P.resize(n, 3);
  N.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = ua(g);
    N.row(i) << std::cos(a), std::sin(a), 0.0;
    P.row(i) << r * std::cos(a), r * std::sin(a), uz(g);
  }
}

}  // namespace

TEST(PartVoter, NearestIsExact) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Vertices P(500, 3);
  for (int i = 0; i < 500; ++i) P.row(i) << u(g), 0.2 * u(g), 0.01 * u(g);  // a flat cloud
  IndexVector L = IndexVector::Zero(500);
  for (int i = 0; i < 500; ++i) L[i] = P(i, 0) > 0 ? 1 : 0;
  const PartVoter v(P, L);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d q(1.5 * u(g), 1.5 * u(g), 1.5 * u(g));  // inside and outside the grid
    Eigen::Index best = 0;
    (P.rowwise() - q.transpose()).rowwise().squaredNorm().minCoeff(&best);
    EXPECT_EQ(v.nearest(q), best);
  }
  // Two contacts on part 1, one on part 0: part 1 wins with 2/3; a tie goes to the smaller label.
  const PartVoter::Vote w = v.vote({{0.5, 0, 0}, {0.7, 0, 0}, {-0.6, 0, 0}});
  EXPECT_EQ(w.part, 1);
  EXPECT_NEAR(w.share, 2.0 / 3.0, 1e-15);
  EXPECT_EQ(v.vote({{0.5, 0, 0}, {-0.6, 0, 0}}).part, 0);
  EXPECT_EQ(v.vote({}).part, -1);
  EXPECT_THROW(PartVoter(P, IndexVector::Zero(3)), InvalidInputError);
}

TEST(PartVoter, DistanceToOtherIsExact) {
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Vertices P(400, 3);
  for (int i = 0; i < 400; ++i) P.row(i) << u(g), 0.3 * u(g), 0.05 * u(g);
  IndexVector L(400);
  for (int i = 0; i < 400; ++i) L[i] = P(i, 0) > 0.4 ? 2 : (P(i, 0) > -0.2 ? 1 : 0);
  const PartVoter v(P, L);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d q(1.5 * u(g), 1.5 * u(g), 1.5 * u(g));
    const Index part = static_cast<Index>(k % 3);
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 400; ++i) {
      if (L[i] != part) best = std::min(best, (P.row(i).transpose() - q).norm());
    }
    EXPECT_EQ(v.distance_to_other(q, part), best);
  }
  // No sample of another part: infinitely far.
  const PartVoter one(P, IndexVector::Zero(400));
  EXPECT_EQ(one.distance_to_other(Eigen::Vector3d::Zero(), 0),
            std::numeric_limits<double>::infinity());
}

TEST(PartFrame, PrincipalAxisOfABar) {
  Vertices V;
  Faces F;
  bar(0.015, -0.1, 0.1, 24, 10, V, F);
  const PartFrame f = part_frame(V);
  EXPECT_NEAR(std::abs(f.axes.col(0).z()), 1.0, 1e-9);
  EXPECT_NEAR(f.half_length, 0.1, 1e-12);
  EXPECT_NEAR(f.radius, 0.015, 1e-12);
  EXPECT_NEAR(f.axes.determinant(), 1.0, 1e-12);
}

TEST(Algorithm1, BarGetsForceClosureGraspsDeterministically) {
  Vertices V, P, N;
  Faces F;
  bar(0.015, -0.1, 0.1, 32, 20, V, F);
  side_samples(0.015, -0.1, 0.1, 2000, P, N);
  hand::GraspSimulator sim(V, F);
  const PartVoter voter(P, IndexVector::Zero(P.rows()));
  PartSurface s{V, P, N};
  SamplerOptions o;
  o.per_part = 5;
  o.max_trials = 400;
  const PartGraspResult a = sample_part_grasps(sim, voter, 0, s, o, 11);
  ASSERT_EQ(a.kept.size(), 5u);
  EXPECT_EQ(a.stats.force_closure, 5);
  EXPECT_LE(a.stats.trials - a.stats.start_in_collision, o.max_trials);
  EXPECT_EQ(a.stats.trials, a.stats.start_in_collision + a.stats.no_contact +
                                a.stats.closed_off_part + a.stats.rejected_rank +
                                a.stats.rejected_projection + a.stats.rejected_hull +
                                a.stats.force_closure);
  for (const KeptGrasp& k : a.kept) {
    EXPECT_TRUE(k.result.quality.force_closure);
    EXPECT_GT(k.result.quality.epsilon, 0.0);
    EXPECT_GT(k.result.quality.volume, 0.0);
    // Closed links rest on the bar: no contact deeper than the bisection tolerance allows.
    for (const auto& ct : k.result.contacts) EXPECT_GT(ct.distance, -0.002);
  }
  std::printf("trials %d sic %d nc %d off %d rank %d proj %d hull %d fc %d; %.3f s (closing %.3f, "
              "quality %.3f)\n", a.stats.trials, a.stats.start_in_collision, a.stats.no_contact,
              a.stats.closed_off_part, a.stats.rejected_rank, a.stats.rejected_projection,
              a.stats.rejected_hull, a.stats.force_closure, a.stats.seconds,
              a.stats.seconds_closing, a.stats.seconds_quality);
  const PartGraspResult b = sample_part_grasps(sim, voter, 0, s, o, 11);
  ASSERT_EQ(b.kept.size(), a.kept.size());
  for (size_t i = 0; i < a.kept.size(); ++i) {
    EXPECT_TRUE(a.kept[i].result.X_OH.matrix() == b.kept[i].result.X_OH.matrix());
    EXPECT_TRUE(a.kept[i].result.joints == b.kept[i].result.joints);
  }
  const PartGraspResult c = sample_part_grasps(sim, voter, 0, s, o, 12);
  EXPECT_FALSE(c.kept.front().result.X_OH.matrix() == a.kept.front().result.X_OH.matrix());
  // A part nobody's contacts vote for yields nothing, within the budget.
  o.max_trials = 30;
  const PartGraspResult d = sample_part_grasps(sim, voter, 3, s, o, 11);
  EXPECT_TRUE(d.kept.empty());
  EXPECT_EQ(d.stats.trials, 30);
}

// The junction weights of the surface draw: saturated (every sample at least junction_radius
// from another part's samples) they draw exactly as the uniform draw does; with supports they
// are off; near a neighbour they move the kept grasps away from it.
TEST(Algorithm1, JunctionWeightsOfTheSurfaceDraw) {
  Vertices V, P, N;
  Faces F;
  bar(0.015, -0.1, 0.1, 32, 20, V, F);
  side_samples(0.015, -0.1, 0.1, 2000, P, N);
  hand::GraspSimulator sim(V, F);
  PartSurface s{V, P, N};
  auto same = [](const PartGraspResult& a, const PartGraspResult& b) {
    if (a.kept.size() != b.kept.size() || a.stats.trials != b.stats.trials) return false;
    for (size_t i = 0; i < a.kept.size(); ++i) {
      if (!(a.kept[i].result.X_OH.matrix() == b.kept[i].result.X_OH.matrix())) return false;
    }
    return true;
  };
  // Voter samples: the bar's own (part 0) and a neighbour (part 1), either 5 m away or a ring
  // of samples just above the bar's top end (a table top over a leg, not in the mesh).
  auto voter_with = [&](double z, double radius) {
    Vertices Q(P.rows() + 200, 3);
    Q.topRows(P.rows()) = P;
    IndexVector L = IndexVector::Zero(Q.rows());
    for (int i = 0; i < 200; ++i) {
      const double a = 2.0 * kPi * i / 200;
      Q.row(P.rows() + i) << radius * std::cos(a), radius * std::sin(a), z;
      L[P.rows() + i] = 1;
    }
    return PartVoter(Q, L);
  };
  SamplerOptions o;
  o.per_part = 10;
  o.max_trials = 2000;
  o.surface_probability = 1.0;
  const PartVoter far = voter_with(5.0, 0.015);
  const PartGraspResult uniform = sample_part_grasps(sim, far, 0, s, o, 21);
  ASSERT_EQ(uniform.kept.size(), 10u);
  o.junction_radius = 0.05;
  EXPECT_TRUE(same(uniform, sample_part_grasps(sim, far, 0, s, o, 21)));
  // A neighbour beyond junction_reach leaves the weights at 1 as well.
  {
    SamplerOptions r = o;
    r.junction_reach = 0.05;
    EXPECT_TRUE(same(uniform, sample_part_grasps(sim, far, 0, s, r, 21)));
  }
  const PartVoter near = voter_with(0.102, 0.015);
  const PartGraspResult weighted = sample_part_grasps(sim, near, 0, s, o, 21);
  ASSERT_EQ(weighted.kept.size(), 10u);
  EXPECT_FALSE(same(uniform, weighted));
  // Weights min(1, d / 0.05): the top 5 cm of the bar are drawn less, so the kept grasps'
  // contacts lie lower than the uniform draw's.
  auto mean_z = [](const PartGraspResult& r) {
    double z = 0.0;
    int n = 0;
    for (const KeptGrasp& k : r.kept) {
      for (const auto& c : k.result.contacts) {
        z += c.point.z();
        ++n;
      }
    }
    return z / n;
  };
  const PartGraspResult uniform_near = [&] {
    SamplerOptions u = o;
    u.junction_radius = 0.0;
    return sample_part_grasps(sim, near, 0, s, u, 21);
  }();
  std::printf("mean contact z: uniform %.4f, weighted %.4f\n", mean_z(uniform_near),
              mean_z(weighted));
  EXPECT_LT(mean_z(weighted), mean_z(uniform_near) - 0.005);
  // Any support turns the weights off: the same grasps as the uniform draw.
  o.supports = {{-Eigen::Vector3d::UnitZ(), 10.0, true}};
  SamplerOptions u = o;
  u.junction_radius = 0.0;
  EXPECT_TRUE(same(sample_part_grasps(sim, near, 0, s, u, 21),
                   sample_part_grasps(sim, near, 0, s, o, 21)));
  o.junction_radius = -1.0;
  EXPECT_THROW(sample_part_grasps(sim, near, 0, s, o, 21), InvalidInputError);
  o.junction_radius = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(sample_part_grasps(sim, near, 0, s, o, 21), InvalidInputError);
}

// junction_reach: the weight of a target falls with how far its neighbour lies ahead of the
// approaching palm (against the target's outward normal). A neighbour (voter samples only, not
// in the mesh, too far for a contact on the bar to vote for it) runs along the bar 35 mm off its
// +x side. With junction_reach 1 m a target on the -x side, the neighbour straight ahead 65 mm
// away, has weight 0.065, one on the +y or -y side about 0.39, one on the +x side 1, so most
// kept grasps have the hand on the +x side, against about half for the uniform draw.
TEST(Algorithm1, JunctionReachDrawsLessWhereTheNeighbourIsAhead) {
  Vertices V, P, N;
  Faces F;
  bar(0.015, -0.1, 0.1, 32, 20, V, F);
  side_samples(0.015, -0.1, 0.1, 2000, P, N);
  hand::GraspSimulator sim(V, F);
  PartSurface s{V, P, N};
  Vertices Q(P.rows() + 201, 3);
  Q.topRows(P.rows()) = P;
  IndexVector L = IndexVector::Zero(Q.rows());
  for (int i = 0; i <= 200; ++i) {
    Q.row(P.rows() + i) << 0.05, 0.0, -0.1 + 0.001 * i;
    L[P.rows() + i] = 1;
  }
  const PartVoter voter(Q, L);
  SamplerOptions o;
  o.per_part = 40;
  o.max_trials = 12000;
  o.surface_probability = 1.0;
  auto from_plus_x = [](const PartGraspResult& r) {
    int n = 0;
    for (const KeptGrasp& k : r.kept) n += k.result.X_OH.translation().x() > 0.0 ? 1 : 0;
    return n;
  };
  const PartGraspResult uniform = sample_part_grasps(sim, voter, 0, s, o, 31);
  o.junction_reach = 1.0;
  const PartGraspResult ahead = sample_part_grasps(sim, voter, 0, s, o, 31);
  ASSERT_EQ(uniform.kept.size(), 40u);
  ASSERT_EQ(ahead.kept.size(), 40u);
  std::printf("kept grasps with the hand on the +x side: uniform %d, junction_reach %d of 40\n",
              from_plus_x(uniform), from_plus_x(ahead));
  // About 4/5 of the weight lies on the +x half (1 down to 0.39 at the +-y sides, against 0.39
  // down to 0.065): about 32 of 40 if both halves succeed alike.
  EXPECT_GE(from_plus_x(ahead), 27);
  EXPECT_GT(from_plus_x(ahead), from_plus_x(uniform) + 6);
  o.junction_reach = -0.1;
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, s, o, 31), InvalidInputError);
  o.junction_reach = std::numeric_limits<double>::infinity();
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, s, o, 31), InvalidInputError);
}

TEST(PartVoter, NearestOtherIsExact) {
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> u(-1, 1);
  Vertices P(300, 3);
  for (int i = 0; i < 300; ++i) P.row(i) << u(g), 0.2 * u(g), u(g);
  IndexVector L(300);
  for (int i = 0; i < 300; ++i) L[i] = P(i, 2) > 0.0 ? 1 : 0;
  const PartVoter v(P, L);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d q(1.5 * u(g), 1.5 * u(g), 1.5 * u(g));
    const Index part = static_cast<Index>(k % 2);
    Index best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 300; ++i) {
      const double d = (P.row(i).transpose() - q).norm();
      if (L[i] != part && d < bd) {
        bd = d;
        best = i;
      }
    }
    EXPECT_EQ(v.nearest_other(q, part), best);
  }
  EXPECT_EQ(PartVoter(P, IndexVector::Zero(300)).nearest_other(Eigen::Vector3d::Zero(), 0), -1);
}

TEST(Algorithm1, RejectsBadOptions) {
  Vertices V, P, N;
  Faces F;
  bar(0.015, -0.1, 0.1, 16, 4, V, F);
  side_samples(0.015, -0.1, 0.1, 50, P, N);
  hand::GraspSimulator sim(V, F);
  const PartVoter voter(P, IndexVector::Zero(P.rows()));
  SamplerOptions o;
  o.per_part = 0;
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, {V, P, N}, o, 1), InvalidInputError);
  o = SamplerOptions();
  o.surface_probability = 1.5;
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, {V, P, N}, o, 1), InvalidInputError);
  o = SamplerOptions();
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, {V, Vertices(0, 3), Vertices(0, 3)}, o, 1),
               InvalidInputError);
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, {V.topRows(2), P, N}, o, 1), InvalidInputError);
}

TEST(Algorithm1, SupportAwareGraspsOnABarStandingOnTheFloor) {
  // A 15 mm bar 0.2 m tall standing on the floor z = 0: the hand (and the WAM wrist behind it)
  // must keep 1 mm above the floor, open at the pregrasp and the grasp pose, and closed.
  Vertices V, P, N;
  Faces F;
  bar(0.015, 0.0, 0.2, 32, 20, V, F);
  side_samples(0.015, 0.0, 0.2, 2000, P, N);
  hand::GraspSimulator sim(V, F);
  const PartVoter voter(P, IndexVector::Zero(P.rows()));
  PartSurface s{V, P, N};
  SamplerOptions o;
  o.per_part = 5;
  o.max_trials = 600;
  o.supports = {{-Eigen::Vector3d::UnitZ(), -0.001, true}};
  const PartGraspResult a = sample_part_grasps(sim, voter, 0, s, o, 5);
  ASSERT_EQ(a.kept.size(), 5u);
  const PartGraspStats& st = a.stats;
  EXPECT_EQ(st.draws, st.trials + st.rejected_support_draw);
  EXPECT_GT(st.rejected_support_draw, 0);  // low targets: no roll keeps the palm off the floor
  EXPECT_EQ(st.trials, st.start_in_collision + st.no_contact + st.rejected_support +
                           st.closed_off_part + st.rejected_rank + st.rejected_projection +
                           st.rejected_hull + st.force_closure);
  for (const KeptGrasp& k : a.kept) {
    const auto& r = k.result;
    EXPECT_TRUE(r.quality.force_closure);
    EXPECT_GE(support_margin(r.X_OH, r.joints, r.distal, o.supports, false, true), 0.0);
    const hand::DistalAngles d = hand::coupled_distal(r.joints_pre);
    EXPECT_GE(support_margin(r.X_OH, r.joints_pre, d, o.supports, true, true), 0.0);
    Eigen::Isometry3d pre = r.X_OH;
    pre.translation() -= r.standoff * r.X_OH.linear().col(2);
    EXPECT_GE(support_margin(pre, r.joints_pre, d, o.supports, true, true), 0.0);
    // The wrist sphere alone puts the hand axis >= 51 mm up for a level approach.
    EXPECT_GT((r.X_OH.translation() - WRIST_OFFSET * r.X_OH.linear().col(2)).z(),
              WRIST_SPHERE_RADIUS);
  }
  const PartGraspResult b = sample_part_grasps(sim, voter, 0, s, o, 5);
  ASSERT_EQ(b.kept.size(), a.kept.size());
  for (size_t i = 0; i < a.kept.size(); ++i) {
    EXPECT_TRUE(a.kept[i].result.X_OH.matrix() == b.kept[i].result.X_OH.matrix());
  }
  // A support nothing can clear (the floor 1 m above the bar's top) spends the draw budget
  // without a single simulation.
  o.supports = {{-Eigen::Vector3d::UnitZ(), -1.2, true}};
  o.max_draws = 200;
  const PartGraspResult c = sample_part_grasps(sim, voter, 0, s, o, 5);
  EXPECT_TRUE(c.kept.empty());
  EXPECT_EQ(c.stats.draws, 200);
  EXPECT_EQ(c.stats.trials, 0);
  o.supports = {{Eigen::Vector3d(0, 0, 0.5), 0.0, true}};
  EXPECT_THROW(sample_part_grasps(sim, voter, 0, s, o, 5), InvalidInputError);
}

TEST(Algorithm1, SupportMarginOfTheHand) {
  // The open hand pointing up at the origin: the lowest point is the wrist sphere's bottom,
  // WRIST_OFFSET + radius below the mounting face.
  const std::vector<SupportPlane> floor = {{-Eigen::Vector3d::UnitZ(), 0.0, true}};
  const hand::Joints q = hand::Joints::Zero();
  const double m = support_margin(Eigen::Isometry3d::Identity(), q, hand::coupled_distal(q),
                                  floor, false, true);
  EXPECT_NEAR(m, -(WRIST_OFFSET + WRIST_SPHERE_RADIUS), 1e-12);
  // Without the wrist, the palm box's bottom face (the mounting face, z = 0) is lowest.
  EXPECT_NEAR(support_margin(Eigen::Isometry3d::Identity(), q, hand::coupled_distal(q), floor,
                             false, false), 0.0, 1e-12);
  // A place-only support is not an open-hand test.
  const std::vector<SupportPlane> place = {{-Eigen::Vector3d::UnitZ(), 0.0, false}};
  EXPECT_TRUE(std::isinf(support_margin(Eigen::Isometry3d::Identity(), q, hand::coupled_distal(q),
                                        place, true, true)));
}

// vote_stop ends a closing once the intended part has lost the eq. (1)-(2) vote; it must keep
// exactly the grasps (and every other outcome) of the full closings. A bar whose lower half
// votes for another part (a leg under a table top, in miniature): many trials close on both.
TEST(Algorithm1, VoteStopKeepsTheGraspsOfTheFullClosing) {
  Vertices V, P, N;
  Faces F;
  bar(0.015, -0.1, 0.1, 32, 20, V, F);
  side_samples(0.015, -0.1, 0.1, 4000, P, N);
  hand::GraspSimulator sim(V, F);
  IndexVector L(P.rows());
  for (Eigen::Index i = 0; i < P.rows(); ++i) L[i] = P(i, 2) < 0.03 ? 1 : 0;
  const PartVoter voter(P, L);
  std::vector<Eigen::Index> mine;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (L[i] == 0) mine.push_back(i);
  }
  Vertices Pm(static_cast<Eigen::Index>(mine.size()), 3), Nm(Pm.rows(), 3);
  for (size_t k = 0; k < mine.size(); ++k) {
    Pm.row(static_cast<Eigen::Index>(k)) = P.row(mine[k]);
    Nm.row(static_cast<Eigen::Index>(k)) = N.row(mine[k]);
  }
  const PartSurface s{V, Pm, Nm};
  int stopped = 0;
  for (const Index part : {Index(0), Index(1)}) {
    SamplerOptions o;
    o.per_part = 8;
    o.max_trials = 600;
    o.surface_probability = 0.5;
    o.vote_stop = false;
    const PartGraspResult full = sample_part_grasps(sim, voter, part, s, o, 31);
    o.vote_stop = true;
    const PartGraspResult fast = sample_part_grasps(sim, voter, part, s, o, 31);
    const PartGraspStats &a = full.stats, &b = fast.stats;
    std::printf("part %ld: trials %d, off part %d, of them stopped %d\n", long(part), b.trials,
                b.closed_off_part, b.stopped_off_part);
    EXPECT_EQ(a.stopped_off_part, 0);
    stopped += b.stopped_off_part;
    EXPECT_LE(b.stopped_off_part, b.closed_off_part);
    EXPECT_EQ(a.draws, b.draws);
    EXPECT_EQ(a.trials, b.trials);
    EXPECT_EQ(a.start_in_collision, b.start_in_collision);
    EXPECT_EQ(a.no_contact, b.no_contact);
    EXPECT_EQ(a.closed_off_part, b.closed_off_part);
    EXPECT_EQ(a.rejected_rank, b.rejected_rank);
    EXPECT_EQ(a.rejected_projection, b.rejected_projection);
    EXPECT_EQ(a.rejected_hull, b.rejected_hull);
    EXPECT_EQ(a.force_closure, b.force_closure);
    ASSERT_EQ(full.kept.size(), fast.kept.size());
    for (size_t i = 0; i < full.kept.size(); ++i) {
      const hand::ClosingResult &x = full.kept[i].result, &y = fast.kept[i].result;
      EXPECT_TRUE(x.X_OH.matrix() == y.X_OH.matrix());
      EXPECT_TRUE(x.joints == y.joints);
      EXPECT_TRUE(x.distal == y.distal);
      ASSERT_EQ(x.contacts.size(), y.contacts.size());
      for (size_t k = 0; k < x.contacts.size(); ++k) {
        EXPECT_TRUE(x.contacts[k].point == y.contacts[k].point);
        EXPECT_EQ(x.contacts[k].face, y.contacts[k].face);
      }
      EXPECT_EQ(x.quality.epsilon, y.quality.epsilon);
      EXPECT_EQ(full.kept[i].share, fast.kept[i].share);
    }
  }
  EXPECT_GT(stopped, 0);
}
