// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/planning/motion_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include "partgrasp/common/errors.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace partgrasp::planning {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Success: return "success";
    case PlanStatus::NoIk: return "no_ik";
    case PlanStatus::InvalidStart: return "invalid_start";
    case PlanStatus::InvalidGoal: return "invalid_goal";
    case PlanStatus::NoPath: return "no_path";
    case PlanStatus::Timeout: return "timeout";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// OMPL's random generators are seeded process-wide unless an instance is given a local seed;
// the sampler, the planner and the simplifier each keep an `rng_` member (protected in OMPL 1.5
// and 1.6), so thin subclasses seed them from the request for reproducible plans.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};
class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

JointVector to_joints(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  JointVector q;
  for (int j = 0; j < kWamDof; ++j) q[j] = v->values[j];
  return q;
}

// OMPL's DiscreteMotionValidator samples a motion every `resolution` of L2 distance, from its
// ends inward; the dense re-check steps by the largest joint change. The two sets of states
// differ, so a path grazing an obstacle could pass OMPL's check and fail the re-check (a
// NoPath after a successful search). This validator checks exactly the states the re-check
// checks (WamWorld::segment_valid, the same n = ceil(max|b - a| / step) interpolation), so every
// motion RRTConnect and the simplifier accept is one the re-check accepts. Chosen over
// re-planning on a failed re-check: it costs a constant factor of state checks instead of whole
// extra searches, and it cannot fail the same way again. (MotionValidator and its two pure
// virtual checkMotion overloads are the same in OMPL 1.5 and 1.6.)
class DenseMotionValidator : public ob::MotionValidator {
 public:
  DenseMotionValidator(const ob::SpaceInformationPtr& si, WamWorld& world, double step)
      : ob::MotionValidator(si), world_(world), step_(step) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = world_.segment_valid(to_joints(s1), to_joints(s2), step_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    double t = 0.0;
    const bool ok = world_.segment_valid(to_joints(s1), to_joints(s2), step_, &t);
    if (!ok) {
      if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
      last_valid.second = t;
      ++invalid_;
    } else {
      ++valid_;
    }
    return ok;
  }

 private:
  WamWorld& world_;
  double step_;
};

void silence_ompl() {
  static const bool done = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    return true;
  }();
  (void)done;
}

void check_request(const MotionRequest& r) {
  WamArm::check_finite(r.start, "plan_motion: start");
  WamArm::check_finite(r.goal, "plan_motion: goal");
  if (!(r.time_limit > 0) || !std::isfinite(r.time_limit)) {
    throw InvalidInputError(detail::cat("plan_motion: time_limit must be positive, got ", r.time_limit));
  }
  if (!(r.simplify_time >= 0) || !std::isfinite(r.simplify_time)) {
    throw InvalidInputError("plan_motion: simplify_time must be >= 0");
  }
  if (!(r.resolution > 0) || r.resolution > 0.5) {
    throw InvalidInputError(detail::cat("plan_motion: resolution must be in (0, 0.5] rad, got ", r.resolution));
  }
}

JointPath to_matrix(const og::PathGeometric& path) {
  JointPath out(path.getStateCount(), kWamDof);
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    const auto* s = path.getState(k)->as<ob::RealVectorStateSpace::StateType>();
    for (int j = 0; j < kWamDof; ++j) out(static_cast<Eigen::Index>(k), j) = s->values[j];
  }
  return out;
}

}  // namespace

MotionResult plan_motion(WamWorld& world, const MotionRequest& req) {
  check_request(req);
  silence_ompl();
  MotionResult result;
  if (!world.is_valid(req.start)) {
    result.status = PlanStatus::InvalidStart;
    result.message = world.arm().within_limits(req.start) ? "start configuration is in collision"
                                                          : "start configuration violates the joint limits";
    return result;
  }
  if (!world.is_valid(req.goal)) {
    result.status = PlanStatus::InvalidGoal;
    result.message = world.arm().within_limits(req.goal) ? "goal configuration is in collision"
                                                         : "goal configuration violates the joint limits";
    return result;
  }
  JointPath straight(2, kWamDof);
  straight.row(0) = req.start.transpose();
  straight.row(1) = req.goal.transpose();
  const auto t0 = Clock::now();
  // The direct segment first: transfers between nearby poses often need no search at all.
  if (world.first_invalid(straight, req.resolution / 4) < 0) {
    result.status = PlanStatus::Success;
    result.path = straight;
    result.raw_waypoints = 2;
    result.dense_check_ok = true;
    result.seconds_check = since(t0);
    result.message = "direct segment";
    return result;
  }

  auto space = std::make_shared<ob::RealVectorStateSpace>(kWamDof);
  ob::RealVectorBounds bounds(kWamDof);
  const JointVector lo = WamArm::lower_limits(), hi = WamArm::upper_limits();
  for (int j = 0; j < kWamDof; ++j) {
    bounds.setLow(j, lo[j]);
    bounds.setHigh(j, hi[j]);
  }
  space->setBounds(bounds);
  const auto seed = static_cast<std::uint32_t>(req.seed & 0xffffffffu) ^ 0x9e3779b9u;
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&world](const ob::State* s) { return world.is_valid(to_joints(s)); });
  // Motions are checked at the dense re-check's step (see DenseMotionValidator). The validity
  // checking resolution is still set: OMPL uses it for its own state-count estimates.
  const double dense_step = req.resolution / 4;
  si->setStateValidityCheckingResolution(req.resolution / space->getMaximumExtent());
  si->setMotionValidator(std::make_shared<DenseMotionValidator>(si, world, dense_step));
  si->setup();

  ob::ScopedState<> start(space), goal(space);
  for (int j = 0; j < kWamDof; ++j) {
    start[j] = req.start[j];
    goal[j] = req.goal[j];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<SeededRRTConnect>(si, seed + 1);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(req.time_limit));
  result.seconds_plan = since(t0);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    if (status == ob::PlannerStatus::TIMEOUT) {
      result.status = PlanStatus::Timeout;
      result.message = detail::cat("RRTConnect found no path within ", req.time_limit, " s");
    } else {
      result.status = PlanStatus::NoPath;
      result.message = detail::cat("RRTConnect ended with status ", status.asString());
    }
    return result;
  }
  auto& path = static_cast<og::PathGeometric&>(*pdef->getSolutionPath());
  result.raw_waypoints = static_cast<int>(path.getStateCount());
  const auto t1 = Clock::now();
  if (req.simplify_time > 0) {
    // Only the vertex-removing steps of OMPL's simplify() (reduceVertices, collapseCloseVertices:
    // the same in OMPL 1.5 and 1.6), repeated while they change the path and time remains.
    // simplify(path, t) runs at least one full round whatever t, B-spline smoothing included,
    // whose subdivided motions are each checked densely: 0.8-1.8 s per path in experiment 1,
    // for paths RRTConnect had already made of 3-5 waypoints.
    SeededSimplifier simplifier(si, seed + 2);
    while (path.getStateCount() > 2 && since(t1) < req.simplify_time) {
      const bool reduced = simplifier.reduceVertices(path);
      const bool collapsed = simplifier.collapseCloseVertices(path);
      if (!reduced && !collapsed) break;
    }
  }
  result.seconds_simplify = since(t1);
  result.path = to_matrix(path);
  const auto t2 = Clock::now();
  // The dense re-check runs at a quarter of the planner's resolution (1 rad of a proximal joint
  // moves the hand by about 1 m), the step the motion validator used: it re-verifies the
  // simplified path as returned (a guard, e.g. against a simplifier that does not check a
  // motion), and now can only fail on a bug.
  const int bad = world.first_invalid(result.path, dense_step);
  result.seconds_check = since(t2);
  if (bad >= 0) {
    result.status = PlanStatus::NoPath;
    result.message = detail::cat("dense re-check found a collision on segment ", bad);
    result.path.resize(0, kWamDof);
    return result;
  }
  result.dense_check_ok = true;
  result.status = PlanStatus::Success;
  return result;
}

MotionResult plan_to_pose(WamWorld& world, const PoseRequest& req) {
  WamArm::check_finite(req.start, "plan_to_pose: start");
  IkRequest ik = req.ik;
  ik.X_WH = req.X_WH;
  ik.initial = req.start;
  int colliding = 0;
  const IkResult any = solve_ik(world.arm(), ik, [&](const JointVector& q) {
    const bool ok = world.is_valid(q);
    colliding += ok ? 0 : 1;
    return ok;
  });
  MotionResult result;
  if (!any.success()) {
    result.status = colliding > 0 ? PlanStatus::InvalidGoal : PlanStatus::NoIk;
    result.message = colliding > 0
                         ? detail::cat("all ", colliding, " IK solutions of the goal pose collide")
                         : detail::cat("no IK solution in ", any.attempts, " attempts");
    return result;
  }
  MotionRequest m = req.motion;
  m.start = req.start;
  for (const auto& q : any.solutions) {
    m.goal = q;
    result = plan_motion(world, m);
    if (result.success() || result.status == PlanStatus::InvalidStart) return result;
  }
  return result;
}

MotionResult plan_cartesian(WamWorld& world, const CartesianRequest& req) {
  WamArm::check_finite(req.start, "plan_cartesian: start");
  if (!(req.step > 0) || !(req.max_joint_step > 0) || !(req.resolution > 0)) {
    throw InvalidInputError("plan_cartesian: step, max_joint_step and resolution must be positive");
  }
  const auto t0 = Clock::now();
  MotionResult result;
  if (!world.is_valid(req.start)) {
    result.status = PlanStatus::InvalidStart;
    result.message = "start configuration is invalid";
    return result;
  }
  const Eigen::Isometry3d X0 = world.arm().fk(req.start);
  const Eigen::Vector3d p0 = X0.translation(), p1 = req.X_WH_goal.translation();
  const Eigen::Quaterniond r0(X0.linear()), r1(req.X_WH_goal.linear());
  const double angle = r0.angularDistance(r1);
  // Rotation steps of 0.05 rad and translation steps of `step` metres, whichever needs more.
  const int n = std::max(1, static_cast<int>(std::ceil(std::max((p1 - p0).norm() / req.step, angle / 0.05))));
  std::vector<JointVector> waypoints{req.start};
  IkRequest ik;
  ik.max_solutions = 1;
  ik.restarts = 1;
  ik.max_iterations = 100;
  for (int k = 1; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = (1 - s) * p0 + s * p1;
    X.linear() = r0.slerp(s, r1).toRotationMatrix();
    ik.X_WH = X;
    ik.initial = waypoints.back();
    IkResult r = solve_ik(world.arm(), ik);
    // A stalled step (a joint at its limit) gets a few retries from small perturbations of the
    // previous waypoint; a random restart anywhere would switch branches.
    std::mt19937 rng(static_cast<std::uint32_t>(k));
    std::uniform_real_distribution<double> jitter(-0.05, 0.05);
    for (int retry = 0; retry < 4 && (!r.success() || (r.solutions[0] - waypoints.back()).cwiseAbs().maxCoeff() > req.max_joint_step); ++retry) {
      JointVector q0 = waypoints.back();
      for (int j = 0; j < kWamDof; ++j) q0[j] += jitter(rng);
      ik.initial = q0;
      r = solve_ik(world.arm(), ik);
    }
    if (!r.success() || (r.solutions[0] - waypoints.back()).cwiseAbs().maxCoeff() > req.max_joint_step) {
      result.status = PlanStatus::NoIk;
      result.message = detail::cat("the straight hand motion leaves the arm's reach at ", s * 100, "%");
      result.seconds_plan = since(t0);
      return result;
    }
    waypoints.push_back(r.solutions[0]);
  }
  result.seconds_plan = since(t0);
  JointPath path(static_cast<Eigen::Index>(waypoints.size()), kWamDof);
  for (std::size_t k = 0; k < waypoints.size(); ++k) path.row(static_cast<Eigen::Index>(k)) = waypoints[k].transpose();
  result.raw_waypoints = static_cast<int>(waypoints.size());
  const auto t2 = Clock::now();
  const int bad = world.first_invalid(path, req.resolution);
  result.seconds_check = since(t2);
  if (bad >= 0) {
    result.status = PlanStatus::NoPath;
    result.message = detail::cat("the straight hand motion collides near waypoint ", bad, " of ", waypoints.size());
    return result;
  }
  result.path = path;
  result.dense_check_ok = true;
  result.status = PlanStatus::Success;
  return result;
}

}  // namespace partgrasp::planning
