// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// Joint-space motion planning for the WAM: OMPL RRTConnect (bidirectional RRT, Kuffner &
/// LaValle 2000) with the FCL checker of WamWorld, OMPL's path simplification, a time limit, and a
/// dense re-check of every returned path; straight-line hand motions (approach, lift, retreat)
/// by IK along the line. Outcomes are PlanStatus values, never exceptions.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "partgrasp/planning/wam.hpp"
#include "partgrasp/planning/wam_world.hpp"

namespace partgrasp::planning {

enum class PlanStatus { Success, NoIk, InvalidStart, InvalidGoal, NoPath, Timeout };
const char* to_string(PlanStatus status);

using JointPath = Eigen::Matrix<double, Eigen::Dynamic, kWamDof, Eigen::RowMajor>;

struct MotionRequest {
  JointVector start = JointVector::Zero();
  JointVector goal = JointVector::Zero();
  /// Alternative goal configurations (e.g. several IK solutions of one hand pose). When not
  /// empty, `goal` is ignored: RRTConnect grows its goal tree from every valid one of them and
  /// the path ends at whichever it connects first (MotionResult::goal_index).
  std::vector<JointVector> goals;
  double time_limit = 1.0;       ///< seconds (wall clock) for RRTConnect: a safety cap
  /// Work budget of RRTConnect in configuration checks (WamWorld::n_checks()); 0 = none. Unlike
  /// the wall-clock limit it does not depend on the machine's load, so a seeded query gives the
  /// same answer on a busy machine as on an idle one.
  std::uint64_t max_checks = 0;
  /// Seconds (wall clock) for OMPL's PathSimplifier (0: no simplification); a cap on top of
  /// `simplify_rounds`.
  double simplify_time = 0.2;
  int simplify_rounds = 8;       ///< at most this many shortcut rounds (fewer once none helps)
  /// Sets the dense step: every motion OMPL checks (RRTConnect's extensions, the simplifier's
  /// shortcuts) and the returned path's re-check test the same states, no joint moving more than
  /// resolution / 4 between them.
  double resolution = 0.01;
  std::uint64_t seed = 0;
};

struct MotionResult {
  PlanStatus status = PlanStatus::NoPath;
  JointPath path;                 ///< waypoints (k, 7), start and goal included; empty on failure
  std::string message;
  double seconds_plan = 0.0;
  double seconds_simplify = 0.0;
  double seconds_check = 0.0;
  int raw_waypoints = 0;          ///< before simplification
  bool dense_check_ok = false;    ///< the returned path passed WamWorld::first_invalid
  int goal_index = -1;            ///< which of MotionRequest::goals the path ends at (0: `goal`)
  std::uint64_t checks = 0;       ///< configuration checks spent (search, simplification, re-check)
  bool success() const { return status == PlanStatus::Success; }
};

/// Plans from start to goal (both configurations).
MotionResult plan_motion(WamWorld& world, const MotionRequest& request);

struct PoseRequest {
  JointVector start = JointVector::Zero();
  Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();
  IkRequest ik;                   ///< X_WH and initial are filled in from this request
  MotionRequest motion;           ///< start and goal are filled in
};

/// Plans to a hand pose: collision-free IK solutions (closest to start first), then RRTConnect to
/// each until one succeeds. NoIk when no IK solution exists, InvalidGoal when all collide.
MotionResult plan_to_pose(WamWorld& world, const PoseRequest& request);

struct CartesianRequest {
  JointVector start = JointVector::Zero();
  Eigen::Isometry3d X_WH_goal = Eigen::Isometry3d::Identity();
  double step = 0.005;            ///< metres between IK waypoints along the line
  double max_joint_step = 0.15;   ///< a larger jump between waypoints means a branch switch
  double resolution = 0.005;
};

/// Moves the hand along the straight line (and the rotation's geodesic) from FK(start) to
/// X_WH_goal, each waypoint solved by DLS IK from the previous one. NoIk when the line leaves
/// the reachable set (or needs a jump), NoPath when it collides, InvalidStart when start does.
MotionResult plan_cartesian(WamWorld& world, const CartesianRequest& request);

}  // namespace partgrasp::planning
