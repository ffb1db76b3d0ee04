// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/hand/barrett_hand.hpp"
#include "partgrasp/planning/motion_planner.hpp"
#include "partgrasp/planning/wam.hpp"
#include "partgrasp/planning/wam_world.hpp"

using namespace partgrasp::planning;
using partgrasp::InvalidInputError;

namespace {
constexpr double kPi = 3.14159265358979323846;

JointVector joints(double a, double b, double c, double d, double e, double f, double g) {
  JointVector q;
  q << a, b, c, d, e, f, g;
  return q;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// A hand pose at p with the palm pointing straight down (+z_H = -z_W).
Eigen::Isometry3d down_at(double x, double y, double z) {
  Eigen::Isometry3d X = at(x, y, z);
  X.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return X;
}

JointVector ik_one(const WamArm& arm, const Eigen::Isometry3d& X, std::uint64_t seed, WamWorld* world = nullptr) {
  IkRequest r;
  r.X_WH = X;
  r.seed = seed;
  r.max_solutions = 1;
  auto res = world ? solve_ik(arm, r, [&](const JointVector& q) { return world->is_valid(q); })
                   : solve_ik(arm, r);
  EXPECT_TRUE(res.success());
  return res.success() ? res.solutions[0] : JointVector::Zero();
}
}  // namespace

// Hand-computed with T_i = Rz(θ) Tz(d) Tx(a) Rx(α) and the table of DESIGN.md §4: at q = 0 the
// arm stands straight up; the elbow offsets a3 = 0.045 and a4 = -0.045 cancel.
TEST(WamKinematics, ForwardKinematicsAtZeroIsStraightUp) {
  const WamArm arm;
  const auto X = arm.fk(JointVector::Zero());
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0, 0, 0.346 + 0.55 + 0.30 + 0.06), 1e-12));
  EXPECT_TRUE(X.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  const auto frames = arm.link_frames(JointVector::Zero());
  EXPECT_TRUE(frames[3].translation().isApprox(Eigen::Vector3d(0.045, 0, 0.896), 1e-12));
}

TEST(WamKinematics, ForwardKinematicsElbowAtRightAngle) {
  // q4 = π/2 turns the forearm about world y so it points along +x from the elbow at
  // (0.045, 0, 0.896) + 0.045 up: wrist centre (0.345, 0, 0.941), hand 0.06 further along +x.
  const WamArm arm;
  const auto X = arm.fk(joints(0, 0, 0, kPi / 2, 0, 0, 0));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.405, 0, 0.941), 1e-9)) << X.translation().transpose();
  EXPECT_TRUE(X.linear().col(2).isApprox(Eigen::Vector3d(1, 0, 0), 1e-9));
  // Joint 1 turns everything about the vertical: the same pose rotated by 90° about z.
  const auto Y = arm.fk(joints(kPi / 2, 0, 0, kPi / 2, 0, 0, 0));
  EXPECT_TRUE(Y.translation().isApprox(Eigen::Vector3d(0, 0.405, 0.941), 1e-9)) << Y.translation().transpose();
  // The base pose moves the whole arm.
  const WamArm moved(at(1.0, 2.0, 0.5));
  EXPECT_TRUE(moved.fk(JointVector::Zero()).translation().isApprox(Eigen::Vector3d(1.0, 2.0, 0.5 + 1.256), 1e-12));
}

TEST(WamKinematics, JacobianMatchesFiniteDifferences) {
  const WamArm arm;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    JointVector q;
    for (int j = 0; j < kWamDof; ++j) q[j] = u(rng);
    const Jacobian J = arm.jacobian(q);
    const double h = 1e-6;
    for (int j = 0; j < kWamDof; ++j) {
      JointVector qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Vector3d dp = (arm.fk(qp).translation() - arm.fk(qm).translation()) / (2 * h);
      const auto e = pose_error(arm.fk(qm), arm.fk(qp));
      EXPECT_LT((J.block<3, 1>(0, j) - dp).norm(), 1e-6) << "joint " << j;
      EXPECT_LT((J.block<3, 1>(3, j) - e.tail<3>() / (2 * h)).norm(), 1e-6) << "joint " << j;
    }
  }
}

TEST(WamKinematics, IkRoundTripsAndDistinctSolutions) {
  const WamArm arm;
  std::mt19937 rng(11);
  int multi = 0;
  for (int trial = 0; trial < 20; ++trial) {
    JointVector q;
    for (int j = 0; j < kWamDof; ++j) {
      std::uniform_real_distribution<double> u(WamArm::lower_limits()[j] * 0.9, WamArm::upper_limits()[j] * 0.9);
      q[j] = u(rng);
    }
    IkRequest r;
    r.X_WH = arm.fk(q);
    r.seed = trial;
    r.max_solutions = 3;
    const IkResult res = solve_ik(arm, r);
    ASSERT_TRUE(res.success()) << "trial " << trial;
    for (const auto& s : res.solutions) {
      const auto e = pose_error(arm.fk(s), r.X_WH);
      EXPECT_LT(e.head<3>().norm(), 1e-4);
      EXPECT_LT(e.tail<3>().norm(), 1e-3);
      EXPECT_TRUE(arm.within_limits(s));
    }
    for (std::size_t a = 0; a < res.solutions.size(); ++a)
      for (std::size_t b = a + 1; b < res.solutions.size(); ++b)
        EXPECT_GT((res.solutions[a] - res.solutions[b]).cwiseAbs().maxCoeff(), r.distinct);
    multi += res.solutions.size() > 1 ? 1 : 0;
  }
  EXPECT_GE(multi, 10);  // a redundant 7-DoF arm has many solutions for most poses
}

TEST(WamKinematics, IkUnreachableAndBadInput) {
  const WamArm arm;
  IkRequest r;
  r.X_WH = at(2.0, 0, 0.5);  // 2 m away: the arm reaches about 1 m
  r.restarts = 10;
  EXPECT_FALSE(solve_ik(arm, r).success());
  r.X_WH.linear() *= 2.0;
  EXPECT_THROW(solve_ik(arm, r), InvalidInputError);
  r.X_WH = at(0.5, 0, 0.5);
  r.initial = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(solve_ik(arm, r), InvalidInputError);
}

TEST(WamWorld, HomeIsValidAndFloorCollides) {
  WamWorld w;
  EXPECT_TRUE(w.is_valid(WamArm::ready()));
  EXPECT_TRUE(w.is_valid(JointVector::Zero()));
  EXPECT_TRUE(w.arm().within_limits(WamArm::home()));
  // Shoulder at 0.346 m; joint 2 at its limit with the elbow straight puts the hand at about
  // 0.346 - 0.91 cos(...) ... below the floor when pointing down: (0, 2.0, 0, 0, ...) leans forward.
  const JointVector down = joints(0, 2.0, 0, 0.9, 0, 0, 0);
  EXPECT_LT(w.arm().fk(down).translation().z(), 0.0);
  EXPECT_FALSE(w.is_valid(down));
  bool floor = false;
  for (const auto& c : w.contacts(down)) floor |= c.second == "object:floor";
  EXPECT_TRUE(floor);
  // Outside the limits is invalid whatever the geometry.
  EXPECT_FALSE(w.is_valid(joints(0, 0, 0, 3.2, 0, 0, 0)));
  EXPECT_GT(w.clearance(WamArm::ready()).distance, 0.0);
  // Self-collision: the fully folded elbow with the wrist bent back puts the hand on the shoulder.
  bool self = false;
  for (const auto& c : w.contacts(joints(0, -1.6, 0, 3.0, 0, 0.9, 0))) self |= c.second == "link:hand";
  EXPECT_TRUE(self);
}

TEST(WamWorld, UpperArmClearsBaseOverJoint2Range) {
  // Joint 2's +-2.0 rad limits are the real arm's mechanical stops and its documented home
  // rests at q2 = -2 (DESIGN.md section 4): the upper arm (link 3) must not meet the base (0) or
  // the shoulder yoke (1) anywhere in that range, whatever q1, q3 and the elbow. The shapes of
  // session 4 met them beyond |q2| = 1.8 (yoke) and 1.9 (base).
  WamWorld w(Eigen::Isometry3d::Identity(), false);
  int checked = 0;
  for (double q1 = -2.6; q1 <= 2.6 + 1e-9; q1 += 0.26) {
    for (double q2 = -2.0; q2 <= 2.0 + 1e-9; q2 += 0.1) {
      for (double q3 = -2.8; q3 <= 2.8 + 1e-9; q3 += 1.4) {
        for (double q4 : {-0.9, 0.0, 1.5, 3.1}) {
          for (const auto& c : w.contacts(joints(q1, q2, q3, q4, 0, 0, 0))) {
            const bool arm = c.first == "link:link3" || c.second == "link:link3";
            const bool base = c.first == "link:link0" || c.first == "link:link1" ||
                              c.second == "link:link0" || c.second == "link:link1";
            EXPECT_FALSE(arm && base) << c.first << "/" << c.second << " at q1 " << q1 << " q2 "
                                      << q2 << " q3 " << q3 << " q4 " << q4;
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 4000);
  // The home posture: the upper arm at the stop, the forearm folded back along it.
  for (const auto& c : w.contacts(WamArm::home())) {
    EXPECT_NE(c.second == "link:link3" || c.first == "link:link3", true) << c.first << "/" << c.second;
  }
}

namespace {
// A wall across y = 0 in front of the arm, from the floor to 1 m.
void add_wall(WamWorld& w) { w.add_box("wall", {0.6, 0.04, 1.0}, at(0.7, 0, 0.5)); }
}  // namespace

TEST(MotionPlanner, PathAroundAWallIsDenselyCollisionFree) {
  WamWorld w;
  add_wall(w);
  const JointVector start = ik_one(w.arm(), down_at(0.6, 0.3, 0.35), 1, &w);
  const JointVector goal = ik_one(w.arm(), down_at(0.6, -0.3, 0.35), 2, &w);
  JointPath straight(2, kWamDof);
  straight.row(0) = start.transpose();
  straight.row(1) = goal.transpose();
  ASSERT_GE(w.first_invalid(straight, 0.02), 0) << "the direct motion must cross the wall";
  MotionRequest r;
  r.start = start;
  r.goal = goal;
  r.time_limit = 5.0;
  r.seed = 7;
  const MotionResult res = plan_motion(w, r);
  ASSERT_EQ(res.status, PlanStatus::Success) << res.message;
  EXPECT_TRUE(res.dense_check_ok);
  ASSERT_GE(res.path.rows(), 3);
  EXPECT_TRUE(res.path.row(0).transpose().isApprox(start));
  EXPECT_TRUE(res.path.row(res.path.rows() - 1).transpose().isApprox(goal));
  // Independent re-check at a finer resolution than the planner's.
  EXPECT_EQ(w.first_invalid(res.path, 0.001), -1);
  // Same seed, same path.
  const MotionResult again = plan_motion(w, r);
  ASSERT_EQ(again.status, PlanStatus::Success);
  EXPECT_EQ(again.path.rows(), res.path.rows());
  if (again.path.rows() == res.path.rows()) EXPECT_TRUE(again.path.isApprox(res.path));
}

TEST(MotionPlanner, SeveralGoalsEndAtAValidOneAndChecksAreCounted) {
  WamWorld w;
  add_wall(w);
  const JointVector start = ik_one(w.arm(), down_at(0.6, 0.3, 0.35), 1, &w);
  const JointVector goal = ik_one(w.arm(), down_at(0.6, -0.3, 0.35), 2, &w);
  // The hand inside the wall: an invalid goal among the candidates is skipped, not fatal.
  const JointVector in_wall = ik_one(w.arm(), down_at(0.7, 0.0, 0.35), 3);
  ASSERT_FALSE(w.is_valid(in_wall));
  MotionRequest r;
  r.start = start;
  r.goals = {in_wall, goal};
  r.time_limit = 5.0;
  r.seed = 7;
  const std::uint64_t before = w.n_checks();
  const MotionResult res = plan_motion(w, r);
  ASSERT_EQ(res.status, PlanStatus::Success) << res.message;
  EXPECT_EQ(res.goal_index, 1);
  EXPECT_GT(res.checks, 0u);
  EXPECT_EQ(w.n_checks() - before, res.checks);
  EXPECT_TRUE(res.path.row(res.path.rows() - 1).transpose().isApprox(goal));
  EXPECT_EQ(w.first_invalid(res.path, 0.001), -1);
  // Every goal invalid: InvalidGoal naming how many.
  r.goals = {in_wall, in_wall};
  const MotionResult none = plan_motion(w, r);
  EXPECT_EQ(none.status, PlanStatus::InvalidGoal);
  EXPECT_NE(none.message.find("all 2 goal"), std::string::npos) << none.message;
}

TEST(MotionPlanner, CheckBudgetIsATimeoutIndependentOfTheClock) {
  WamWorld w;
  add_wall(w);
  MotionRequest r;
  r.start = ik_one(w.arm(), down_at(0.6, 0.3, 0.35), 1, &w);
  r.goal = ik_one(w.arm(), down_at(0.6, -0.3, 0.35), 2, &w);
  r.time_limit = 60.0;
  r.max_checks = 300;  // far too few to get around the wall
  r.seed = 3;
  const MotionResult a = plan_motion(w, r);
  EXPECT_EQ(a.status, PlanStatus::Timeout) << a.message;
  EXPECT_NE(a.message.find("300 configuration checks"), std::string::npos) << a.message;
  EXPECT_GE(a.checks, 300u);
  EXPECT_LT(a.seconds_plan, 30.0);
  // The same seed and budget do the same work, whatever the machine's load.
  const MotionResult b = plan_motion(w, r);
  EXPECT_EQ(b.checks, a.checks);
  r.simplify_rounds = -1;
  EXPECT_THROW(plan_motion(w, r), InvalidInputError);
}

TEST(MotionPlanner, GoalInsideObstacleIsInvalidGoal) {
  WamWorld w;
  const JointVector start = WamArm::ready();
  const Eigen::Isometry3d X_goal = down_at(0.5, 0.0, 0.4);
  const JointVector goal = ik_one(w.arm(), X_goal, 3, &w);
  w.add_box("block", {0.3, 0.3, 0.3}, at(0.5, 0.0, 0.45));
  MotionRequest r;
  r.start = start;
  r.goal = goal;
  EXPECT_EQ(plan_motion(w, r).status, PlanStatus::InvalidGoal);
  PoseRequest p;
  p.start = start;
  p.X_WH = X_goal;
  p.ik.restarts = 20;
  const auto res = plan_to_pose(w, p);
  EXPECT_EQ(res.status, PlanStatus::InvalidGoal) << res.message;
  // A start inside the block is an invalid start.
  r.start = goal;
  r.goal = start;
  EXPECT_EQ(plan_motion(w, r).status, PlanStatus::InvalidStart);
}

TEST(MotionPlanner, UnreachablePoseIsNoIk) {
  WamWorld w;
  PoseRequest p;
  p.start = WamArm::ready();
  p.X_WH = down_at(1.8, 0.0, 0.3);
  p.ik.restarts = 10;
  const auto res = plan_to_pose(w, p);
  EXPECT_EQ(res.status, PlanStatus::NoIk) << res.message;
}

TEST(MotionPlanner, TinyTimeLimitIsTimeout) {
  WamWorld w;
  add_wall(w);
  const JointVector start = ik_one(w.arm(), down_at(0.6, 0.3, 0.35), 1, &w);
  const JointVector goal = ik_one(w.arm(), down_at(0.6, -0.3, 0.35), 2, &w);
  MotionRequest r;
  r.start = start;
  r.goal = goal;
  r.time_limit = 1e-6;
  const auto res = plan_motion(w, r);
  EXPECT_EQ(res.status, PlanStatus::Timeout) << res.message;
  EXPECT_EQ(res.path.rows(), 0);
  r.time_limit = -1.0;
  EXPECT_THROW(plan_motion(w, r), InvalidInputError);
}

TEST(MotionPlanner, CartesianApproachAndAttachedObject) {
  WamWorld w;
  IkRequest r;
  r.X_WH = down_at(0.5, 0.0, 0.45);
  r.initial = WamArm::ready();
  const auto sol = solve_ik(w.arm(), r, [&](const JointVector& q) { return w.is_valid(q); });
  ASSERT_TRUE(sol.success());
  const JointVector start = sol.solutions[0];
  CartesianRequest c;
  c.start = start;
  c.X_WH_goal = down_at(0.5, 0.0, 0.30);
  const auto res = plan_cartesian(w, c);
  ASSERT_EQ(res.status, PlanStatus::Success) << res.message;
  const JointVector end = res.path.row(res.path.rows() - 1).transpose();
  EXPECT_LT((w.arm().fk(end).translation() - Eigen::Vector3d(0.5, 0, 0.30)).norm(), 1e-3);
  // An object held under the palm collides with the floor when the hand goes down to it.
  w.set_configuration(end);
  const int held = w.add_box("held", {0.05, 0.05, 0.2}, at(0.5, 0.0, 0.30 - partgrasp::hand::PALM_Z - 0.105));
  w.set_hand_object_allowed(held, true);
  EXPECT_TRUE(w.is_valid(end));
  w.set_configuration(end);
  w.attach(held);
  CartesianRequest down = c;
  down.start = end;
  down.X_WH_goal = down_at(0.5, 0.0, 0.22);
  const auto blocked = plan_cartesian(w, down);
  EXPECT_EQ(blocked.status, PlanStatus::NoPath) << blocked.message;
  // Lifting it is fine.
  down.X_WH_goal = down_at(0.5, 0.0, 0.40);
  EXPECT_EQ(plan_cartesian(w, down).status, PlanStatus::Success);
}
