// SPDX-License-Identifier: BSD-3-Clause
// BarrettHand kinematics and closing on Bullet: known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/hand/barrett_hand.hpp"
#include "partgrasp/hand/closing.hpp"

using namespace partgrasp;
using namespace partgrasp::hand;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Closed cylinder with its axis along y, centre c, radius r, length L (n segments).
void cylinder_y(const Eigen::Vector3d& c, double r, double L, int n, Vertices& V, Faces& F) {
  V.resize(2 * n + 2, 3);
  F.resize(4 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    const double x = c.x() + r * std::cos(a), z = c.z() + r * std::sin(a);
    V.row(i) << x, c.y() - 0.5 * L, z;
    V.row(n + i) << x, c.y() + 0.5 * L, z;
  }
  V.row(2 * n) << c.x(), c.y() - 0.5 * L, c.z();
  V.row(2 * n + 1) << c.x(), c.y() + 0.5 * L, c.z();
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    // Side quads (outward), then the caps at -y and +y.
    F.row(4 * i) << i, j, n + j;
    F.row(4 * i + 1) << i, n + j, n + i;
    F.row(4 * i + 2) << 2 * n, j, i;
    F.row(4 * i + 3) << 2 * n + 1, n + i, n + j;
  }
  // The rows above wind clockwise seen from outside (x = cos a, z = sin a turns from +x to +z,
  // which is clockwise about +y); flip them to outward orientation.
  F.col(1).swap(F.col(2));
}

// Axis-aligned closed box.
void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Vertices& V, Faces& F) {
  V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()),
        ((i & 4) ? hi.z() : lo.z());
  }
  F.resize(12, 3);
  F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6,
      1, 3, 5, 3, 7, 5;
}

// A 64-sided bar above a box, one mesh: vertices shared by many triangles (the box's corners by
// up to six, the bar's cap centres by 64), where equal contact depths test the candidate order.
void bar_and_box(Vertices& V, Faces& F) {
  Vertices V1, V2;
  Faces F1, F2;
  cylinder_y({0.0, 0.0, 0.12}, 0.02, 0.2, 64, V1, F1);
  box({-0.05, -0.04, 0.02}, {0.05, 0.04, 0.06}, V2, F2);
  V.resize(V1.rows() + V2.rows(), 3);
  V << V1, V2;
  F.resize(F1.rows() + F2.rows(), 3);
  F << F1, (F2.array() + V1.rows()).matrix();
}

// The bar and box in two simulators: the own tree (the default) and Bullet's candidates (the
// reference path, ClosingOptions::bullet_candidates).
struct OwnTreeAndBullet {
  Vertices V;
  Faces F;
  std::unique_ptr<GraspSimulator> fast, slow;
  OwnTreeAndBullet() {
    bar_and_box(V, F);
    ClosingOptions ref;
    ref.bullet_candidates = true;
    fast = std::make_unique<GraspSimulator>(V, F);
    slow = std::make_unique<GraspSimulator>(V, F, ref);
  }
};

// A random hand pose within `reach` of (0, 0, 0.1) and random joints.
void random_hand(std::mt19937& g, std::uniform_real_distribution<double>& u, double reach,
                 Eigen::Isometry3d& X, Joints& q) {
  X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(kPi * u(g), Eigen::Vector3d(u(g), u(g), u(g)).normalized())
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(reach * u(g), reach * u(g), 0.1 + reach * u(g));
  q = Joints(0.5 * (1 + u(g)) * kPi, 1.2 * (1 + u(g)), 1.2 * (1 + u(g)), 1.2 * (1 + u(g)));
}

// A hand 0.2-0.3 m from a point near the bar and box (0, 0, 0.08), its palm normal z_H aimed at
// it within ~15°, random roll and an open-ish preshape: an approach that mostly ends in contact.
void aimed_hand(std::mt19937& g, std::uniform_real_distribution<double>& u, Eigen::Isometry3d& X,
                Joints& q) {
  const Eigen::Vector3d target(0.03 * u(g), 0.05 * u(g), 0.08 + 0.03 * u(g));
  const Eigen::Vector3d from = Eigen::Vector3d(u(g), u(g), u(g) + 0.3).normalized();
  Eigen::Vector3d z = (-from + 0.25 * Eigen::Vector3d(u(g), u(g), u(g))).normalized();
  Eigen::Vector3d x = z.unitOrthogonal();
  const double roll = kPi * u(g);
  x = Eigen::AngleAxisd(roll, z) * x;
  X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = target + (0.25 + 0.05 * u(g)) * from;
  q = Joints(0.5 * (1 + u(g)) * kPi, 0.5 * (1 + u(g)), 0.5 * (1 + u(g)), 0.5 * (1 + u(g)));
}

}  // namespace

TEST(BarrettKinematics, OpenHandGeometry) {
  const Joints q = Joints::Zero();
  // F3's knuckle is A1 out along +x; F1 and F2 face it from -x at y = ±Aw.
  EXPECT_TRUE(knuckle_frame(2, 0.0).translation().isApprox(
      Eigen::Vector3d(A1, 0, PALM_Z + KNUCKLE_HEIGHT)));
  EXPECT_TRUE(knuckle_frame(0, 0.0).translation().isApprox(
      Eigen::Vector3d(-A1, AW, PALM_Z + KNUCKLE_HEIGHT)));
  EXPECT_TRUE(knuckle_frame(1, 0.0).translation().isApprox(
      Eigen::Vector3d(-A1, -AW, PALM_Z + KNUCKLE_HEIGHT)));
  // Fully open finger: the proximal link extended flat and outward, the distal one raised 42°.
  const Eigen::Vector3d tip = fingertip(2, 0.0, 0.0, DISTAL_OFFSET);
  const Eigen::Vector3d expected(A1 + A2 + A3 * std::cos(DISTAL_OFFSET), 0.0,
                                 PALM_Z + KNUCKLE_HEIGHT + A3 * std::sin(DISTAL_OFFSET));
  EXPECT_TRUE(tip.isApprox(expected, 1e-12)) << tip.transpose();
  const auto boxes = collision_boxes(q);
  ASSERT_EQ(boxes.size(), 7u);
  EXPECT_EQ(boxes[0].link, Link::Palm);
  EXPECT_NEAR(boxes[0].X_HB.translation().z() + boxes[0].half_extents.z(), PALM_Z, 1e-15);
  for (const auto& b : boxes) {
    EXPECT_NEAR(b.X_HB.linear().determinant(), 1.0, 1e-12);
  }
}

TEST(BarrettKinematics, SpreadIsSymmetricAndProximalClosesInward) {
  for (double s : {0.0, 30.0, 90.0, 180.0}) {
    const Eigen::Vector3d k1 = knuckle_frame(0, s * kDeg).translation();
    const Eigen::Vector3d k2 = knuckle_frame(1, s * kDeg).translation();
    EXPECT_NEAR(k1.x(), k2.x(), 1e-12);
    EXPECT_NEAR(k1.y(), -k2.y(), 1e-12);
  }
  // At 90° spread F1 and F2 face each other across y.
  EXPECT_NEAR(knuckle_frame(0, kPi / 2).translation().y(), AW + A1, 1e-12);
  // Open, F3's proximal link points outward (+x) with its inner face up; at 90° it stands
  // along +z with its inner face toward the palm centre (-x).
  const Eigen::Isometry3d P0 = proximal_frame(2, 0.0, 0.0);
  EXPECT_TRUE(P0.linear().col(0).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(P0.linear().col(2).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  const Eigen::Isometry3d P = proximal_frame(2, 0.0, kPi / 2);
  EXPECT_TRUE(P.linear().col(0).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(P.linear().col(2).isApprox(-Eigen::Vector3d::UnitX(), 1e-12));
  // Distal coupling θ/3 + 42°.
  const DistalAngles d = coupled_distal(Joints(0, 0.3, 0.6, 1.2));
  EXPECT_NEAR(d[0], 0.1 + DISTAL_OFFSET, 1e-15);
  EXPECT_NEAR(d[2], 0.4 + DISTAL_OFFSET, 1e-15);
}

TEST(BarrettKinematics, RejectsJointsOutsideLimits) {
  EXPECT_NO_THROW(check_joints(Joints(SPREAD_MAX, PROXIMAL_MAX, 0, 0)));
  EXPECT_THROW(check_joints(Joints(-0.1, 0, 0, 0)), InvalidInputError);
  EXPECT_THROW(check_joints(Joints(0, 2.5, 0, 0)), InvalidInputError);
  EXPECT_THROW(check_joints(Joints(0, 0, std::nan(""), 0)), InvalidInputError);
  EXPECT_TRUE(clamp_joints(Joints(-1, 3, 0.2, 9)).isApprox(Joints(0, PROXIMAL_MAX, 0.2,
                                                                     PROXIMAL_MAX)));
}

TEST(BarrettKinematics, UrdfNamesEveryLinkAndJoint) {
  const std::string u = urdf();
  for (int i = 1; i < N_LINKS; ++i) {
    EXPECT_NE(u.find(std::string("<link name=\"") + link_name(static_cast<Link>(i)) + "\""),
              std::string::npos);
  }
  EXPECT_NE(u.find("<mimic joint=\"f1_spread\""), std::string::npos);
  EXPECT_NE(u.find("<mimic joint=\"f3_proximal_joint\""), std::string::npos);
}

TEST(BarrettClosing, PowerGraspOnCylinderTouchesAllFingersAndIsForceClosure) {
  Vertices V;
  Faces F;
  // A 30 mm radius bar across the palm (axis along y), resting 2 mm above the palm surface.
  cylinder_y({0.0, 0.0, PALM_Z + 0.032}, 0.03, 0.2, 48, V, F);
  GraspSimulator sim(V, F);
  const ClosingResult r = sim.close(Eigen::Isometry3d::Identity(), Joints::Zero());
  ASSERT_EQ(r.status, ClosingStatus::Closed);
  bool finger_touch[3] = {false, false, false};
  for (const auto& c : r.contacts) {
    const int k = link_finger(c.link);
    if (k >= 0) finger_touch[k] = true;
    EXPECT_LT(c.distance, 0.001);
    // Inward normals of a cylinder point at its axis.
    const Eigen::Vector3d radial(c.point.x(), 0.0, c.point.z() - (PALM_Z + 0.032));
    if (std::abs(std::abs(c.point.y()) - 0.1) > 1e-6) {
      EXPECT_LT(c.normal.dot(radial.normalized()), -0.95);
    }
  }
  EXPECT_TRUE(finger_touch[0] && finger_touch[1] && finger_touch[2]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(r.finger_contact[k]);
    EXPECT_LT(r.joints[1 + k], PROXIMAL_MAX);
  }
  EXPECT_TRUE(r.quality.force_closure);
  EXPECT_GT(r.quality.epsilon, 0.0);
  // No link ends deeper than the bisection tolerance allows.
  EXPECT_FALSE(sim.in_collision(Eigen::Isometry3d::Identity(), Joints::Zero(),
                                coupled_distal(Joints::Zero())));
}

TEST(BarrettClosing, ClosingOnNothingReachesEveryLimit) {
  Vertices V;
  Faces F;
  box({5.0, 5.0, 5.0}, {5.1, 5.1, 5.1}, V, F);
  GraspSimulator sim(V, F);
  const ClosingResult r = sim.close(Eigen::Isometry3d::Identity(), Joints(0.3, 0, 0.5, 1.0));
  EXPECT_EQ(r.status, ClosingStatus::NoContact);
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_NEAR(r.joints[0], 0.3, 1e-15);  // closing never moves the spread
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.joints[1 + k], PROXIMAL_MAX, 1e-12);
    EXPECT_NEAR(r.distal[k], DISTAL_MAX, 1e-12);
    EXPECT_FALSE(r.breakaway[k]);
    EXPECT_FALSE(r.finger_contact[k]);
  }
  EXPECT_FALSE(r.quality.force_closure);
}

TEST(BarrettClosing, BlockedProximalBreaksAwayAndDistalClosesOn) {
  Vertices V;
  Faces F;
  // A low block between the palm centre and F3's knuckle stops F3's proximal link early.
  box({0.0, -0.01, PALM_Z + 0.001}, {0.02, 0.01, PALM_Z + 0.044}, V, F);
  GraspSimulator sim(V, F);
  const ClosingResult r = sim.close(Eigen::Isometry3d::Identity(), Joints::Zero());
  ASSERT_EQ(r.status, ClosingStatus::Closed);
  EXPECT_TRUE(r.breakaway[2]);
  EXPECT_LT(r.joints[3], PROXIMAL_MAX - 10.0 * kDeg);
  EXPECT_GT(r.distal[2], r.joints[3] * DISTAL_RATIO + DISTAL_OFFSET + 5.0 * kDeg);
  bool proximal_contact = false;
  for (const auto& c : r.contacts) proximal_contact |= c.link == Link::F3Proximal;
  EXPECT_TRUE(proximal_contact);
  // F1 and F2 pass beside the block and close fully.
  EXPECT_NEAR(r.joints[1], PROXIMAL_MAX, 1e-12);
  EXPECT_NEAR(r.joints[2], PROXIMAL_MAX, 1e-12);
}

TEST(BarrettClosing, ApproachStopsAtFirstContactAndBacksOffByOffset) {
  Vertices V;
  Faces F;
  box({-0.2, -0.2, 0.3}, {0.2, 0.2, 0.34}, V, F);  // a slab above the hand
  GraspSimulator sim(V, F);
  const ClosingResult r0 = sim.simulate(Eigen::Isometry3d::Identity(), Joints::Zero(), 0.0);
  // Closing turns the fingertips away from the slab they stopped under: nothing is held.
  EXPECT_EQ(r0.status, ClosingStatus::NoContact);
  // The open hand's highest point (a raised fingertip corner) stops just below the slab.
  double top = 0.0;
  for (const auto& b : collision_boxes(Joints::Zero())) {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d s((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
      top = std::max(top, (b.X_HB * s.cwiseProduct(b.half_extents)).z());
    }
  }
  EXPECT_NEAR(r0.standoff, 0.3 - top, 0.0005);
  const ClosingResult r1 = sim.simulate(Eigen::Isometry3d::Identity(), Joints::Zero(), 0.02);
  EXPECT_NEAR(r0.standoff - r1.standoff, 0.02, 1e-9);
  EXPECT_NEAR(r1.X_OH.translation().z(), r1.standoff, 1e-12);
  // A hand that starts inside the object is reported, not simulated.
  Eigen::Isometry3d inside = Eigen::Isometry3d::Identity();
  inside.translation().z() = 0.25;
  EXPECT_EQ(sim.simulate(inside, Joints::Zero(), 0.0).status, ClosingStatus::StartInCollision);
}

TEST(BarrettClosing, RejectsOpenMeshAndBadArguments) {
  Vertices V;
  Faces F;
  box({0, 0, 0}, {1, 1, 1}, V, F);
  Faces open = F.topRows(11);
  EXPECT_THROW(GraspSimulator(V, open), GeometryError);
  Faces flipped = F;
  for (Eigen::Index i = 0; i < F.rows(); ++i) std::swap(flipped(i, 1), flipped(i, 2));
  EXPECT_THROW(GraspSimulator(V, flipped), GeometryError);
  GraspSimulator sim(V, F);
  EXPECT_THROW(sim.simulate(Eigen::Isometry3d::Identity(), Joints(0, 0, 0, 3.0), 0.0),
               InvalidInputError);
  EXPECT_THROW(sim.simulate(Eigen::Isometry3d::Identity(), Joints::Zero(), -1.0),
               InvalidInputError);
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  X(0, 0) = 2.0;
  EXPECT_THROW(checked_pose(X, "X_OH"), InvalidInputError);
}

TEST(BarrettClosing, OwnTreeAnswersLikeBulletCandidates) {
  // A bar and a box: random hand poses and joints, both candidate paths, the same answers.
  const OwnTreeAndBullet sims;
  GraspSimulator &fast = *sims.fast, &slow = *sims.slow;
  std::mt19937 g(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    Eigen::Isometry3d X;
    Joints q;
    random_hand(g, u, 0.15, X, q);
    const bool a = fast.in_collision(X, q, coupled_distal(q));
    ASSERT_EQ(a, slow.in_collision(X, q, coupled_distal(q))) << "pose " << i;
    hits += a;
    if (i % 10 == 0) {
      const ClosingResult rf = fast.simulate(X, q, 0.0), rs = slow.simulate(X, q, 0.0);
      EXPECT_EQ(rf.status, rs.status);
      EXPECT_TRUE(rf.joints == rs.joints);
      EXPECT_EQ(rf.contacts.size(), rs.contacts.size());
    }
  }
  EXPECT_GT(hits, 30);
  EXPECT_LT(hits, 270);
}

TEST(BarrettClosing, ContactsFromTheOwnTreeEqualBulletsContacts) {
  // contacts() gathers its triangles from the simulator's tree in Bullet's report order; the
  // reference path asks Bullet's BVH. Every contact (link, face, point, depth) must be the same,
  // also where the nearest point is a vertex several triangles share (equal depths: the sort
  // is not stable, so only the same candidate order gives the same face): a box (its corners
  // shared by up to six triangles) and a bar (its caps' centres by 64), hand poses near them,
  // the closing's contact distance and a wide one.
  const OwnTreeAndBullet sims;
  GraspSimulator &fast = *sims.fast, &slow = *sims.slow;
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int with_contacts = 0;
  for (int i = 0; i < 400; ++i) {
    Eigen::Isometry3d X;
    Joints q;
    random_hand(g, u, 0.12, X, q);
    const double reach = i % 2 == 0 ? 0.0005 : 0.01;
    const auto a = fast.contacts(X, q, coupled_distal(q), reach);
    const auto b = slow.contacts(X, q, coupled_distal(q), reach);
    ASSERT_EQ(a.size(), b.size()) << "pose " << i;
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].link, b[k].link);
      EXPECT_EQ(a[k].face, b[k].face) << "pose " << i << " contact " << k;
      EXPECT_TRUE(a[k].point == b[k].point);
      EXPECT_EQ(a[k].distance, b[k].distance);
    }
    with_contacts += !a.empty();
  }
  EXPECT_GT(with_contacts, 40);
  EXPECT_LT(with_contacts, 360);
}

TEST(BarrettClosing, FingersStopAtAWallWithoutContact) {
  Vertices V;
  Faces F;
  box({5.0, 5.0, 5.0}, {5.1, 5.1, 5.1}, V, F);  // far away: only the wall is in reach
  GraspSimulator sim(V, F);
  auto top_of = [](const Joints& q, const DistalAngles& d) {
    double top = -1.0;
    for (const auto& b : collision_boxes(q, d)) {
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d s((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
        top = std::max(top, (b.X_HB * s.cwiseProduct(b.half_extents)).z());
      }
    }
    return top;
  };
  // A ceiling 1 cm above the open hand's highest point: n = +z, the hand must keep z <= offset.
  const double ceiling = top_of(Joints::Zero(), coupled_distal(Joints::Zero())) + 0.01;
  const std::vector<HalfSpace> walls = {{Eigen::Vector3d::UnitZ(), ceiling}};
  const ClosingResult r = sim.close(Eigen::Isometry3d::Identity(), Joints::Zero(), walls);
  EXPECT_EQ(r.status, ClosingStatus::NoContact);
  EXPECT_TRUE(r.contacts.empty());
  // Each finger rose until a link met the ceiling, far short of its limit.
  for (int k = 0; k < 3; ++k) EXPECT_LT(r.joints[1 + k], 60.0 * kDeg);
  // The closed hand ends at the ceiling, past it by no more than the bisection tolerance.
  const double top = top_of(r.joints, r.distal);
  EXPECT_LT(top, ceiling + 0.0005);
  EXPECT_GT(top, ceiling - 0.002);
  // Without the wall the same closing reaches every limit; walls do not outlive their call.
  const ClosingResult free = sim.close(Eigen::Isometry3d::Identity(), Joints::Zero());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(free.joints[1 + k], PROXIMAL_MAX, 1e-12);
  // The approach stops at a wall in front of the hand like at an object.
  const std::vector<HalfSpace> front = {{Eigen::Vector3d::UnitZ(), 0.3}};
  const ClosingResult a = sim.simulate(Eigen::Isometry3d::Identity(), Joints::Zero(), 0.0, 0.4, front);
  EXPECT_NEAR(a.standoff, 0.3 - top_of(Joints::Zero(), coupled_distal(Joints::Zero())), 0.0005);
  EXPECT_EQ(a.status, ClosingStatus::NoContact);
  const std::vector<HalfSpace> bad = {{Eigen::Vector3d(0, 0, 2), 0.3}};
  EXPECT_THROW(sim.close(Eigen::Isometry3d::Identity(), Joints::Zero(), bad), InvalidInputError);
}

TEST(BarrettClosing, ChunkedApproachEndsWhereEveryStepDoes) {
  // The approach passes a chunk of steps whose swept boxes are free without testing each step;
  // the reference path (Bullet's candidates) tests every box at every step. Random starts
  // around the bar and box, with and without a wall: the same status, travel, pose, joints and
  // contacts, to the bit.
  const OwnTreeAndBullet sims;
  GraspSimulator &fast = *sims.fast, &slow = *sims.slow;
  std::mt19937 g(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<HalfSpace> wall = {{-Eigen::Vector3d::UnitZ(), -0.015}};
  int closed = 0;
  for (int i = 0; i < 200; ++i) {
    Eigen::Isometry3d X;
    Joints q;
    aimed_hand(g, u, X, q);
    const double offset = i % 3 == 0 ? 0.01 : 0.0;
    const bool walled = i % 4 == 0;
    const ClosingResult a = walled ? fast.simulate(X, q, offset, 0.4, wall)
                                   : fast.simulate(X, q, offset, 0.4);
    const ClosingResult b = walled ? slow.simulate(X, q, offset, 0.4, wall)
                                   : slow.simulate(X, q, offset, 0.4);
    ASSERT_EQ(a.status, b.status) << "start " << i;
    EXPECT_EQ(a.standoff, b.standoff) << "start " << i;
    EXPECT_TRUE(a.X_OH.matrix() == b.X_OH.matrix()) << "start " << i;
    EXPECT_TRUE(a.joints == b.joints && a.distal == b.distal) << "start " << i;
    ASSERT_EQ(a.contacts.size(), b.contacts.size()) << "start " << i;
    for (size_t k = 0; k < a.contacts.size(); ++k) {
      EXPECT_TRUE(a.contacts[k].point == b.contacts[k].point);
      EXPECT_EQ(a.contacts[k].face, b.contacts[k].face);
    }
    closed += a.status == ClosingStatus::Closed;
  }
  EXPECT_GT(closed, 60);
}

TEST(BarrettClosing, ContactStopSeesTheFinalContactsLinkByLink) {
  // A stop rule is called with the palm's contacts, then after each of the first two fingers,
  // each time with a prefix of the contacts the full closing ends with (links still to close:
  // 6, 4, 2); one that never stops changes nothing, one that stops after the first finger
  // returns that prefix with status Stopped.
  const OwnTreeAndBullet sims;
  GraspSimulator& sim = *sims.fast;
  std::mt19937 g(29);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<HalfSpace> none;
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    Eigen::Isometry3d X;
    Joints q;
    aimed_hand(g, u, X, q);
    const ClosingResult plain = sim.simulate(X, q, 0.0, 0.4);
    std::vector<std::pair<std::vector<ContactPoint>, int>> calls;
    const ContactStop watch = [&](const std::vector<ContactPoint>& cs, int left) {
      calls.emplace_back(cs, left);
      return false;
    };
    const ClosingResult seen = sim.simulate(X, q, 0.0, 0.4, none, watch);
    ASSERT_EQ(seen.status, plain.status);
    EXPECT_TRUE(seen.joints == plain.joints && seen.distal == plain.distal);
    ASSERT_EQ(seen.contacts.size(), plain.contacts.size());
    for (size_t k = 0; k < plain.contacts.size(); ++k) {
      EXPECT_TRUE(seen.contacts[k].point == plain.contacts[k].point);
      EXPECT_EQ(seen.contacts[k].face, plain.contacts[k].face);
      EXPECT_EQ(seen.contacts[k].link, plain.contacts[k].link);
    }
    if (plain.status != ClosingStatus::Closed && plain.status != ClosingStatus::NoContact) continue;
    if (plain.status == ClosingStatus::NoContact && calls.empty()) continue;  // no touch at all
    ASSERT_EQ(calls.size(), 3u) << "start " << i;
    const int lefts[3] = {6, 4, 2};
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(calls[c].second, lefts[c]);
      const auto& cs = calls[c].first;
      ASSERT_LE(cs.size(), plain.contacts.size());
      for (size_t k = 0; k < cs.size(); ++k) {
        EXPECT_TRUE(cs[k].point == plain.contacts[k].point);
        EXPECT_LE(static_cast<int>(cs[k].link), 2 * c);  // palm, then finger c's links
      }
      // Exactly the contacts of the links already final.
      size_t n_final = 0;
      for (const auto& ct : plain.contacts) n_final += static_cast<int>(ct.link) <= 2 * c;
      EXPECT_EQ(cs.size(), n_final);
    }
    const ContactStop after_f1 = [](const std::vector<ContactPoint>&, int left) { return left == 4; };
    const ClosingResult cut = sim.simulate(X, q, 0.0, 0.4, none, after_f1);
    EXPECT_EQ(cut.status, ClosingStatus::Stopped);
    EXPECT_EQ(cut.contacts.size(), calls[1].first.size());
    ++checked;
  }
  EXPECT_GT(checked, 60);
}
