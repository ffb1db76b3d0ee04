// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/planning/motion_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/goals/GoalStates.h>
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
//
// It also remembers the motions it accepted, by their exact end states and direction: the
// returned path's re-check (below) then skips a segment whose very states this query has already
// checked in this world state, and checks every other segment in full. The plan's independent
// re-check (partgrasp.planner.recheck, a fresh replay of every segment) is not affected.
class DenseMotionValidator : public ob::MotionValidator {
 public:
  DenseMotionValidator(const ob::SpaceInformationPtr& si, WamWorld& world, double step)
      : ob::MotionValidator(si), world_(world), step_(step) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const JointVector a = to_joints(s1), b = to_joints(s2);
    const bool ok = world_.segment_valid(a, b, step_);
    ok ? remember(a, b) : void(++invalid_);
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    double t = 0.0;
    const JointVector a = to_joints(s1), b = to_joints(s2);
    const bool ok = world_.segment_valid(a, b, step_, &t);
    if (!ok) {
      if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, t, last_valid.first);
      last_valid.second = t;
      ++invalid_;
    } else {
      remember(a, b);
    }
    return ok;
  }

  /// The motion a -> b (these exact states, this direction) was accepted by this validator.
  bool accepted(const JointVector& a, const JointVector& b) const {
    return std::any_of(accepted_.begin(), accepted_.end(),
                       [&](const auto& m) { return m.first == a && m.second == b; });
  }

 private:
  void remember(const JointVector& a, const JointVector& b) const {
    ++valid_;
    accepted_.emplace_back(a, b);
  }

  WamWorld& world_;
  double step_;
  mutable std::vector<std::pair<JointVector, JointVector>> accepted_;
};

JointVector to_joints_row(const JointPath& path, Eigen::Index k) { return path.row(k).transpose(); }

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
  for (std::size_t i = 0; i < r.goals.size(); ++i) {
    WamArm::check_finite(r.goals[i], detail::cat("plan_motion: goals[", i, "]").c_str());
  }
  if (r.simplify_rounds < 0) throw InvalidInputError("plan_motion: simplify_rounds must be >= 0");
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
  const std::uint64_t checks0 = world.n_checks();
  MotionResult result;
  auto done = [&](MotionResult& r) -> MotionResult& {
    r.checks = world.n_checks() - checks0;
    return r;
  };
  if (!world.is_valid(req.start)) {
    result.status = PlanStatus::InvalidStart;
    result.message = world.arm().within_limits(req.start) ? "start configuration is in collision"
                                                          : "start configuration violates the joint limits";
    return done(result);
  }
  // The candidate goals (their index in the request) that are valid.
  const std::vector<JointVector> asked = req.goals.empty() ? std::vector<JointVector>{req.goal} : req.goals;
  std::vector<int> valid_goals;
  int out_of_limits = 0;
  for (int i = 0; i < static_cast<int>(asked.size()); ++i) {
    if (world.is_valid(asked[i])) valid_goals.push_back(i);
    else if (!world.arm().within_limits(asked[i])) ++out_of_limits;
  }
  if (valid_goals.empty()) {
    result.status = PlanStatus::InvalidGoal;
    result.message = asked.size() == 1
                         ? (out_of_limits ? "goal configuration violates the joint limits"
                                          : "goal configuration is in collision")
                         : detail::cat("all ", asked.size(), " goal configurations are invalid (",
                                       out_of_limits, " outside the joint limits)");
    return done(result);
  }
  const double dense_step = req.resolution / 4;
  const auto t0 = Clock::now();
  // The direct segment first: transfers between nearby poses often need no search at all.
  for (int i : valid_goals) {
    if (world.segment_valid(req.start, asked[i], dense_step)) {
      result.status = PlanStatus::Success;
      result.path.resize(2, kWamDof);
      result.path.row(0) = req.start.transpose();
      result.path.row(1) = asked[i].transpose();
      result.raw_waypoints = 2;
      result.goal_index = i;
      result.dense_check_ok = true;
      result.seconds_check = since(t0);
      result.message = "direct segment";
      return done(result);
    }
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
  si->setStateValidityCheckingResolution(req.resolution / space->getMaximumExtent());
  auto validator = std::make_shared<DenseMotionValidator>(si, world, dense_step);
  si->setMotionValidator(validator);
  si->setup();

  ob::ScopedState<> start(space);
  for (int j = 0; j < kWamDof; ++j) start[j] = req.start[j];
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->addStartState(start);
  // GoalStates: RRTConnect roots its goal tree at each of them in turn as the search goes on
  // (PlannerInputStates::nextGoal), so a goal in a pocket of the free space, one the start cannot
  // reach, no longer costs a whole query of its own (OMPL 1.5 and 1.6 alike).
  auto goal_states = std::make_shared<ob::GoalStates>(si);
  for (int i : valid_goals) {
    ob::ScopedState<> g(space);
    for (int j = 0; j < kWamDof; ++j) g[j] = asked[i][j];
    goal_states->addState(g);
  }
  pdef->setGoal(goal_states);
  auto planner = std::make_shared<SeededRRTConnect>(si, seed + 1);
  planner->setProblemDefinition(pdef);
  planner->setup();
  // The check budget is tested between RRTConnect's iterations (each at most one extension and
  // one connection attempt), so it can be overrun by one iteration's checks.
  const std::uint64_t budget = req.max_checks;
  const ob::PlannerTerminationCondition out_of_checks([&world, checks0, budget] {
    return budget > 0 && world.n_checks() - checks0 >= budget;
  });
  const ob::PlannerStatus status = planner->solve(
      ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(req.time_limit), out_of_checks));
  result.seconds_plan = since(t0);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    const bool spent = out_of_checks();
    if (status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
      // RRTConnect reports an approximate solution (the trees' closest pair) when it stops
      // without connecting them: for a bidirectional search that is a stop on its limit.
      result.status = PlanStatus::Timeout;
      result.message = spent ? detail::cat("RRTConnect found no path within ", budget, " configuration checks")
                             : detail::cat("RRTConnect found no path within ", req.time_limit, " s");
    } else {
      result.status = PlanStatus::NoPath;
      result.message = detail::cat("RRTConnect ended with status ", status.asString());
    }
    return done(result);
  }
  auto& path = static_cast<og::PathGeometric&>(*pdef->getSolutionPath());
  result.raw_waypoints = static_cast<int>(path.getStateCount());
  const auto t1 = Clock::now();
  if (req.simplify_time > 0 && req.simplify_rounds > 0) {
    // Only the vertex-removing steps of OMPL's simplify() (reduceVertices, collapseCloseVertices:
    // the same in OMPL 1.5 and 1.6), repeated while they change the path, at most
    // simplify_rounds times (the same rounds on any machine) and while time remains.
    // simplify(path, t) runs at least one full round whatever t, B-spline smoothing included,
    // whose subdivided motions are each checked densely: 0.8-1.8 s per path in experiment 1,
    // for paths RRTConnect had already made of 3-5 waypoints.
    SeededSimplifier simplifier(si, seed + 2);
    for (int round = 0; round < req.simplify_rounds && path.getStateCount() > 2 &&
                        since(t1) < req.simplify_time;
         ++round) {
      const bool reduced = simplifier.reduceVertices(path);
      const bool collapsed = simplifier.collapseCloseVertices(path);
      if (!reduced && !collapsed) break;
    }
  }
  result.seconds_simplify = since(t1);
  result.path = to_matrix(path);
  const JointVector last = to_joints_row(result.path, result.path.rows() - 1);
  for (int i : valid_goals) {
    if (asked[i] == last) result.goal_index = i;
  }
  const auto t2 = Clock::now();
  // The re-check of the path as returned (a guard, e.g. against a simplifier step that does not
  // check a motion) at a quarter of the planner's resolution (1 rad of a proximal joint moves
  // the hand by about 1 m), the step the motion validator used: every waypoint, and every
  // segment the validator has not itself accepted with these exact end states.
  int bad = -1;
  for (Eigen::Index k = 0; k < result.path.rows() && bad < 0; ++k) {
    const JointVector a = to_joints_row(result.path, k);
    if (!world.is_valid(a)) bad = static_cast<int>(k);
    if (bad >= 0 || k + 1 == result.path.rows()) break;
    const JointVector b = to_joints_row(result.path, k + 1);
    if (!validator->accepted(a, b) && !world.segment_valid(a, b, dense_step)) bad = static_cast<int>(k);
  }
  result.seconds_check = since(t2);
  if (bad >= 0 || result.goal_index < 0) {
    result.status = PlanStatus::NoPath;
    result.message = bad >= 0 ? detail::cat("dense re-check found a collision on segment ", bad)
                              : std::string("the path does not end at a goal configuration");
    result.path.resize(0, kWamDof);
    return done(result);
  }
  result.dense_check_ok = true;
  result.status = PlanStatus::Success;
  return done(result);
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
