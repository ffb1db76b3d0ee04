// SPDX-License-Identifier: BSD-3-Clause
// Known answers of the wrench-space quality (Ferrari–Canny ε, force closure by the 6-D hull).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/grasp/quality.hpp"

using namespace partgrasp;
using namespace partgrasp::grasp;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Contacts on the equator of a unit sphere at the given azimuths, normals pointing inward.
void equator(const std::vector<double>& deg, Vertices& P, Vertices& N) {
  P.resize(static_cast<Eigen::Index>(deg.size()), 3);
  N.resize(P.rows(), 3);
  for (size_t i = 0; i < deg.size(); ++i) {
    const double a = deg[i] * kPi / 180.0;
    P.row(i) << std::cos(a), std::sin(a), 0.0;
    N.row(i) = -P.row(i);
  }
}

}  // namespace

TEST(GraspQuality, ThreeFingerEquatorIsForceClosure) {
  Vertices P, N;
  equator({0, 120, 240}, P, N);
  const Quality q = evaluate_contacts(P, N, {});
  EXPECT_TRUE(q.force_closure);
  EXPECT_GT(q.epsilon, 1e-3);
  EXPECT_GT(q.volume, 0.0);
  EXPECT_EQ(q.n_wrenches, 24);
  EXPECT_EQ(q.rank, 6);
}

TEST(GraspQuality, ContactsOnOneFaceAreNotForceClosure) {
  // Four contacts on the top face of a cube, all pushing down: nothing resists a downward pull.
  Vertices P(4, 3), N(4, 3);
  P << 0.2, 0.2, 0.5, -0.2, 0.2, 0.5, -0.2, -0.2, 0.5, 0.2, -0.2, 0.5;
  for (int i = 0; i < 4; ++i) N.row(i) << 0, 0, -1;
  const Quality q = evaluate_contacts(P, N, {});
  EXPECT_FALSE(q.force_closure);
  EXPECT_EQ(q.epsilon, 0.0);
}

TEST(GraspQuality, FrictionlessThreeContactPinchIsNotForceClosure) {
  Vertices P, N;
  equator({0, 120, 240}, P, N);
  QualityOptions o;
  o.friction = 0.0;
  const Quality q = evaluate_contacts(P, N, o);
  EXPECT_FALSE(q.force_closure);
  EXPECT_EQ(q.n_wrenches, 3);  // one wrench per contact without friction
  EXPECT_LT(q.rank, 6);
}

TEST(GraspQuality, FrictionlessCubeFaceCentresAreNotForceClosure) {
  // Six normal forces through the centre span forces but no torque: rank 3.
  Vertices P(6, 3), N(6, 3);
  int i = 0;
  for (int axis = 0; axis < 3; ++axis) {
    for (double s : {1.0, -1.0}) {
      P.row(i).setZero();
      P(i, axis) = 0.5 * s;
      N.row(i) = -P.row(i) * 2.0;
      ++i;
    }
  }
  QualityOptions o;
  o.friction = 0.0;
  EXPECT_FALSE(evaluate_contacts(P, N, o).force_closure);
  o.friction = 0.5;  // friction adds the torques
  EXPECT_TRUE(evaluate_contacts(P, N, o).force_closure);
}

TEST(GraspQuality, EpsilonGrowsWithBetterCentredGrasp) {
  Vertices P, N;
  double last = -1.0;
  // The third contact moves from beside the second toward the symmetric position.
  for (double a : {160.0, 200.0, 240.0}) {
    equator({0, 120, a}, P, N);
    const Quality q = evaluate_contacts(P, N, {});
    EXPECT_GT(q.epsilon, last) << "third contact at " << a;
    last = q.epsilon;
  }
  EXPECT_GT(last, 0.0);
}

TEST(GraspQuality, EpsilonIsInscribedBallRadius) {
  // Every direction's support value of the hull is at least ε (the ball fits inside), and
  // the smallest support value over many directions comes close to ε (the ball touches).
  Vertices P, N;
  equator({0, 120, 240}, P, N);
  const QualityOptions o;
  const Wrenches W = primitive_wrenches(P, N, o);
  const Quality q = wrench_hull_quality(W);
  ASSERT_TRUE(q.force_closure);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  double min_support = 1e9;
  for (int s = 0; s < 20000; ++s) {
    Eigen::Matrix<double, 6, 1> u;
    for (int k = 0; k < 6; ++k) u[k] = g(rng);
    u.normalize();
    const double h = (W * u).maxCoeff();
    EXPECT_GE(h, q.epsilon - 1e-9);
    min_support = std::min(min_support, h);
  }
  EXPECT_LT(min_support, 3.0 * q.epsilon);
}

TEST(GraspQuality, TorqueScaleMakesEpsilonScaleFree) {
  Vertices P, N;
  equator({0, 120, 240}, P, N);
  QualityOptions o;
  const double e1 = evaluate_contacts(P, N, o).epsilon;
  o.torque_scale = 10.0;
  const Vertices P10 = P * 10.0;
  EXPECT_NEAR(evaluate_contacts(P10, N, o).epsilon, e1, 1e-9);
}

TEST(GraspQuality, RejectsBadInput) {
  Vertices P, N;
  equator({0, 120, 240}, P, N);
  QualityOptions o;
  o.friction = -0.1;
  EXPECT_THROW(evaluate_contacts(P, N, o), InvalidInputError);
  o = {};
  o.cone_edges = 2;
  EXPECT_THROW(evaluate_contacts(P, N, o), InvalidInputError);
  o = {};
  o.torque_scale = 0.0;
  EXPECT_THROW(evaluate_contacts(P, N, o), InvalidInputError);
  Vertices bad = N;
  bad.row(1).setZero();
  EXPECT_THROW(evaluate_contacts(P, bad, {}), InvalidInputError);
  bad = P;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(evaluate_contacts(bad, N, {}), InvalidInputError);
  EXPECT_THROW(evaluate_contacts(P, Vertices(2, 3), {}), InvalidInputError);
}

// The separation pre-check only spares qhull the sets qhull rejects: on random contact sets of a
// sphere (2-6 contacts, some with one-sided normals, friction 0.1-0.6) every outcome, stage, ε
// and volume equals qhull's alone (separation_iterations = 0), and both closure and rejections
// at the 3-D projections and at the 6-D hull occur, so each path is exercised.
TEST(GraspQuality, SeparationPreCheckKeepsQhullsOutcome) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::uniform_int_distribution<int> K(2, 6);
  int closure = 0, stage2 = 0, stage3 = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int k = K(gen);
    Vertices P(k, 3), N(k, 3);
    const bool one_sided = trial % 3 == 0;
    for (int i = 0; i < k; ++i) {
      Eigen::Vector3d p(U(gen), U(gen), U(gen));
      if (one_sided) p.z() = -std::abs(p.z()) - 0.2;  // every contact on the lower half
      p.normalize();
      P.row(i) = p.transpose();
      // Inward normals tilted by up to ~0.3 rad: off-centre pushes like a closing finger's.
      const Eigen::Vector3d n = (-p + 0.3 * Eigen::Vector3d(U(gen), U(gen), U(gen))).normalized();
      N.row(i) = n.transpose();
    }
    QualityOptions o;
    o.friction = 0.1 + 0.5 * (U(gen) + 1.0) / 2.0;
    const Wrenches W = primitive_wrenches(P, N, o);
    const Quality a = wrench_hull_quality(W, 0);
    const Quality b = wrench_hull_quality(W);
    ASSERT_EQ(a.force_closure, b.force_closure) << "trial " << trial;
    ASSERT_EQ(a.stage, b.stage) << "trial " << trial;
    ASSERT_EQ(a.rank, b.rank);
    ASSERT_EQ(a.epsilon, b.epsilon);
    ASSERT_EQ(a.volume, b.volume);
    closure += a.force_closure;
    stage2 += a.stage == 2;
    stage3 += a.stage == 3;
  }
  EXPECT_GT(closure, 10);
  EXPECT_GT(stage2, 10);
  EXPECT_GT(stage3, 3);
  EXPECT_THROW(wrench_hull_quality(Wrenches(8, 6), -1), InvalidInputError);
}

// Sets whose origin lies just outside the hull, its nearest point inside a facet (where Gilbert's
// iteration zig-zags and Wolfe's algorithm takes over): 6 points spanning a facet at distance
// 0.002-0.02 from the origin along a random direction, and 20-40 more points behind it. Every
// outcome equals qhull's alone, with a long and a one-step Gilbert run before Wolfe's.
TEST(GraspQuality, WolfeRejectionKeepsQhullsOutcomeNearAFacet) {
  std::mt19937 gen(13);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int rejected = 0, closure = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Eigen::Matrix<double, 6, 1> n;
    for (int k = 0; k < 6; ++k) n[k] = U(gen);
    n.normalize();
    const double gap = 0.002 + 0.009 * (U(gen) + 1.0);
    // Every third set has its facet on the far side: the origin inside, force closure.
    const double side = trial % 3 == 0 ? -1.0 : 1.0;
    const int extra = 20 + static_cast<int>(10 * (U(gen) + 1.0));
    Wrenches W(6 + extra, 6);
    for (int i = 0; i < 6 + extra; ++i) {
      Eigen::Matrix<double, 6, 1> p;
      for (int k = 0; k < 6; ++k) p[k] = U(gen);
      p -= p.dot(n) * n;                      // in the facet's hyperplane through the origin
      const double depth = i < 6 ? 0.0 : 0.1 + (U(gen) + 1.0);  // behind the facet
      p += (side * gap + depth) * n;
      if (side < 0 && i >= 6) p -= 2.0 * (depth + 0.5) * n * (i % 2);  // around the origin
      W.row(i) = p.transpose();
    }
    const Quality a = wrench_hull_quality(W, 0);
    for (const int iterations : {1, SEPARATION_ITERATIONS}) {
      const Quality b = wrench_hull_quality(W, iterations);
      ASSERT_EQ(a.force_closure, b.force_closure) << "trial " << trial;
      ASSERT_EQ(a.stage, b.stage) << "trial " << trial;
      ASSERT_EQ(a.epsilon, b.epsilon);
      ASSERT_EQ(a.volume, b.volume);
    }
    rejected += !a.force_closure;
    closure += a.force_closure;
  }
  EXPECT_GT(rejected, 20);
  EXPECT_GT(closure, 3);
}

// The exact acceptance of a 3-D projection (a tetrahedron of Wolfe's final corral holding the
// origin more than 1e-6 scale inside) keeps qhull's outcome: force parts whose hull has a
// triangle facet around the origin's foot at 1e-9 .. 1e-2 from it, on either side (inside:
// the origin that far in; outside: that far out), 17-46 points behind it, torque parts around
// the origin. Every projection test and every full evaluation equals qhull's alone, and sets
// pass and fail on both sides of the 1e-6 margin and of kRelTol.
TEST(GraspQuality, InsideCertificateKeepsQhullsProjectionOutcome) {
  std::mt19937 gen(29);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double gaps[] = {1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-3, 1e-2};
  int pass = 0, fail = 0, pass_below_margin = 0;
  for (int trial = 0; trial < 280; ++trial) {
    Eigen::Vector3d n(U(gen), U(gen), U(gen));
    n.normalize();
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    const double gap = gaps[trial % 7] * ((trial / 7) % 2 == 0 ? 1.0 : -1.0);
    const int m = 20 + trial % 30;
    Wrenches W(m, 6);
    for (int i = 0; i < m; ++i) {
      Eigen::Vector3d f, t(U(gen), U(gen), U(gen));
      if (i < 3) {
        // The facet n·f = gap: a triangle about the origin's foot (circumradius 1 ± 0.2).
        const double a = 2.0 * kPi * i / 3.0 + 0.2 * U(gen);
        f = (1.0 + 0.2 * U(gen)) * (std::cos(a) * e1 + std::sin(a) * e2) + gap * n;
      } else {
        f = 1.5 * U(gen) * e1 + 1.5 * U(gen) * e2 + (gap - 0.05 - (U(gen) + 1.0)) * n;
      }
      W.row(i) << f.transpose(), t.transpose();
    }
    const bool a = projections_contain_origin(W, 0);
    for (const int iterations : {1, SEPARATION_ITERATIONS}) {
      ASSERT_EQ(a, projections_contain_origin(W, iterations)) << "trial " << trial;
    }
    const Quality qa = wrench_hull_quality(W, 0), qb = wrench_hull_quality(W);
    ASSERT_EQ(qa.force_closure, qb.force_closure) << "trial " << trial;
    ASSERT_EQ(qa.stage, qb.stage) << "trial " << trial;
    ASSERT_EQ(qa.epsilon, qb.epsilon);
    ASSERT_EQ(qa.volume, qb.volume);
    pass += a;
    fail += !a;
    pass_below_margin += a && gap < 1e-6;
  }
  EXPECT_GT(pass, 80);
  EXPECT_GT(fail, 120);
  EXPECT_GT(pass_below_margin, 20);  // inside by 1e-8 .. 1e-7: qhull decides these
}

namespace {

// Contacts with inward normals on a cylinder (radius 0.5, height 2: around its side) or a box
// (0.5 × 0.3 × 0.8 half-sizes: on its faces), k of them.
void cylinder_or_box(std::mt19937& gen, int k, bool cylinder, Vertices& P, Vertices& N) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  P.resize(k, 3);
  N.resize(k, 3);
  for (int i = 0; i < k; ++i) {
    if (cylinder) {
      const double a = kPi * U(gen);
      P.row(i) << 0.5 * std::cos(a), 0.5 * std::sin(a), U(gen);
      N.row(i) << -std::cos(a), -std::sin(a), 0.0;
    } else {
      const Eigen::Vector3d half(0.5, 0.3, 0.8);
      const int face = static_cast<int>((U(gen) + 1.0) * 3.0) % 6;
      const int ax = face / 2;
      const double sgn = face % 2 == 0 ? 1.0 : -1.0;
      Eigen::Vector3d p(U(gen) * half.x(), U(gen) * half.y(), U(gen) * half.z());
      p[ax] = sgn * half[ax];
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[ax] = -sgn;
      P.row(i) = p.transpose();
      N.row(i) = n.transpose();
    }
  }
}

// The beneath-beyond hull (the default) against qhull (HullMethod::Qhull) on one set: the same
// force-closure decision and, for closure sets, ε and the volume equal up to the two joggles
// (each ~1e-11 scale: ε within 1e-7 relative or 1e-10 scale absolute, the volume within 1e-6
// relative). Returns the default's outcome.
Quality agrees_with_qhull(const Wrenches& W, int trial) {
  const Quality a = wrench_hull_quality(W, SEPARATION_ITERATIONS, HullMethod::Qhull);
  const Quality b = wrench_hull_quality(W);
  EXPECT_EQ(a.force_closure, b.force_closure) << "trial " << trial;
  EXPECT_EQ(a.stage, b.stage) << "trial " << trial;
  if (a.force_closure && b.force_closure) {
    const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
    EXPECT_NEAR(a.epsilon, b.epsilon, std::max(1e-7 * a.epsilon, 1e-10 * scale))
        << "trial " << trial;
    EXPECT_NEAR(a.volume, b.volume, 1e-6 * a.volume) << "trial " << trial;
    EXPECT_EQ(a.hull, 3);
    EXPECT_NE(b.hull, 0);
  }
  return b;
}

}  // namespace

// Cone-edge sets like the grasp sampler's (4-6 contacts on a cylinder or a box, friction 0.4,
// 8 edges: every cone's 8 wrenches on one 2-flat, the degeneracy the joggle breaks), random
// point clouds, and the sets of GraspQuality.SeparationPreCheckKeepsQhullsOutcome (contacts on
// a sphere, some one-sided): the beneath-beyond hull decides, measures ε and the volume as qhull
// does, and answers (passes its own verification) on nearly all closure sets.
TEST(GraspQuality, BeneathBeyondHullAgreesWithQhull) {
  std::mt19937 gen(41);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int closure = 0, own = 0;
  for (int trial = 0; trial < 1200; ++trial) {
    Wrenches W;
    if (trial % 4 == 3) {
      W.resize(30 + trial % 30, 6);
      std::normal_distribution<double> G(0.0, 1.0);
      for (Eigen::Index i = 0; i < W.rows(); ++i)
        for (int k = 0; k < 6; ++k) W(i, k) = G(gen) + (k == trial % 6 ? 0.3 : 0.0);
    } else {
      Vertices P, N;
      cylinder_or_box(gen, 4 + trial % 3, trial % 2 == 0, P, N);
      QualityOptions o;
      o.friction = 0.4;
      W = primitive_wrenches(P, N, o);
    }
    const Quality q = agrees_with_qhull(W, trial);
    if (q.force_closure) {
      ++closure;
      own += q.hull == 1;
    }
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_GT(closure, 400);
  EXPECT_GE(own, closure - closure / 50);  // the qhull fallback on at most 2 % of closure sets
}

// Near the boundary: a facet at 0, ±1e-8 .. ±1e-3 from the origin (a 5-simplex in a random
// hyperplane, centred on the origin's foot) and 20-40 points behind it; the exact rejection off
// (separation_iterations = 0) so that every set reaches the 6-D hull. The origin is inside by the
// gap (closure, ε = gap) or outside by it, or on the facet (not closure for either hull: the
// joggles, ~1e-11, are far below the closure margin kRelTol = 1e-9). Same decision as qhull on
// every set, ε and the volume as qhull's.
TEST(GraspQuality, BeneathBeyondHullAgreesWithQhullNearTheBoundary) {
  std::mt19937 gen(43);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double gaps[] = {0.0, 1e-8, 1e-7, 1e-5, 1e-3};
  int closure = 0, open = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::Matrix<double, 6, 1> n;
    for (int k = 0; k < 6; ++k) n[k] = U(gen);
    n.normalize();
    const double gap = gaps[trial % 5] * ((trial / 5) % 2 == 0 ? 1.0 : -1.0);
    const int extra = 20 + trial % 21;
    Wrenches W(6 + extra, 6);
    auto across = [&]() {
      Eigen::Matrix<double, 6, 1> p;
      for (int k = 0; k < 6; ++k) p[k] = U(gen);
      return Eigen::Matrix<double, 6, 1>(p - p.dot(n) * n);
    };
    Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i = 0; i < 6; ++i) {
      const Eigen::Matrix<double, 6, 1> p = across();
      W.row(i) = p.transpose();
      mean += p / 6.0;
    }
    for (int i = 0; i < 6; ++i) W.row(i) += (gap * n - mean).transpose();
    for (int i = 6; i < 6 + extra; ++i) {
      const Eigen::Matrix<double, 6, 1> p = across() + (gap - 0.05 - (U(gen) + 1.0)) * n;
      W.row(i) = p.transpose();
    }
    const Quality a = wrench_hull_quality(W, 0, HullMethod::Qhull);
    const Quality b = wrench_hull_quality(W, 0);
    ASSERT_EQ(a.force_closure, b.force_closure) << "trial " << trial << " gap " << gap;
    if (a.force_closure) {
      const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
      EXPECT_NEAR(a.epsilon, b.epsilon, std::max(1e-7 * a.epsilon, 1e-10 * scale));
      EXPECT_NEAR(a.volume, b.volume, 1e-6 * a.volume);
      EXPECT_EQ(b.hull, 1) << "trial " << trial;
    }
    closure += a.force_closure;
    open += !a.force_closure;
  }
  EXPECT_GT(closure, 100);
  EXPECT_GT(open, 100);
}

// The default and the forced qhull both say which hull answered; sets decided before the 6-D
// hull say none.
TEST(GraspQuality, QualityReportsWhichHullAnswered) {
  Vertices P, N;
  equator({0, 120, 240}, P, N);
  const Wrenches W = primitive_wrenches(P, N, {});
  EXPECT_EQ(wrench_hull_quality(W).hull, 1);
  EXPECT_EQ(wrench_hull_quality(W, SEPARATION_ITERATIONS, HullMethod::Qhull).hull, 3);
  Vertices Pf(4, 3), Nf(4, 3);
  Pf << 0.2, 0.2, 0.5, -0.2, 0.2, 0.5, -0.2, -0.2, 0.5, 0.2, -0.2, 0.5;
  for (int i = 0; i < 4; ++i) Nf.row(i) << 0, 0, -1;
  EXPECT_EQ(evaluate_contacts(Pf, Nf, {}).hull, 0);
}
