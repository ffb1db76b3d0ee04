// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// The WAM with its BarrettHand in a collision world: link geometry sized like the real arm,
/// the floor, scene objects, an object attached to the hand, and configuration validity
/// (joint limits + collisions) for IK filtering and motion planning.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "partgrasp/collision/collision_world.hpp"
#include "partgrasp/planning/wam.hpp"

namespace partgrasp::planning {

using HandJoints = Eigen::Vector4d;  ///< (spread, θ1, θ2, θ3), proximal angles, radians

/// @brief Collision shapes of the BarrettHand in H for the given joints: the hand area's link
/// boxes (partgrasp/hand/barrett_hand.hpp, X_7H = I) plus the hand body between the mounting face
/// and the palm surface (PALM_Z) as a cylinder. Joints are clamped into the hand's limits.
std::vector<collision::Shape> hand_shapes(const HandJoints& joints);

/// @brief The open hand the arm moves with when it holds nothing (the world's default, the
/// planner's start and transit state): spread 0, every proximal link upright (θ = 90° in the
/// hand area's BH8 convention, where θ = 0 is the finger extended flat in the palm plane). The
/// flat hand would sweep a 0.44 m disc of 2 cm plates around the wrist; upright fingers keep the
/// hand inside a 0.1 m cylinder ~0.17 m long, what the arm's collision model was sized with.
HandJoints open_hand();

/// @brief Collision shapes of the WAM's links 0 (base) .. 7 (wrist plate), each in its own DH
/// frame (link 0 in the base frame B). Capsules and spheres sized after the WAM's published
/// dimensions (upper arm and forearm tubes, shoulder, elbow and wrist housings).
std::vector<std::vector<collision::Shape>> wam_link_shapes();

/// @brief Arm + hand + scene. Link names: "link0" .. "link7", "hand"; the floor is object "floor".
class WamWorld {
 public:
  explicit WamWorld(const Eigen::Isometry3d& X_WB = Eigen::Isometry3d::Identity(),
                    bool with_floor = true);

  const WamArm& arm() const { return arm_; }
  collision::CollisionWorld& world() { return world_; }
  const collision::CollisionWorld& world() const { return world_; }
  int hand_link() const { return hand_link_; }

  int add_mesh(const std::string& name, const VertexRef& vertices, const FaceRef& faces,
               const Eigen::Isometry3d& X_WO);
  int add_box(const std::string& name, const Eigen::Vector3d& size, const Eigen::Isometry3d& X_WO);

  void set_hand_joints(const HandJoints& joints);
  const HandJoints& hand_joints() const { return hand_joints_; }

  /// Moves every link (and attached object) to configuration q.
  void set_configuration(const JointVector& q);
  /// Within the joint limits and free of collision. Every call counts in n_checks().
  bool is_valid(const JointVector& q);
  /// Configurations tested by is_valid() (and so by everything built on it) since construction:
  /// the planner's deterministic work budget and its profile counter.
  std::uint64_t n_checks() const { return checks_; }
  std::vector<collision::Contact> contacts(const JointVector& q);
  collision::DistanceResult clearance(const JointVector& q);

  /// Attach `object` to the hand at its current relative pose (call set_configuration first).
  void attach(int object);
  void detach(int object);
  /// Allow or forbid contact between the hand (not the arm) and `object` (a grasp's target).
  void set_hand_object_allowed(int object, bool allowed);

  /// The hand alone at X_WH with `joints`, no arm: true when it touches no enabled, unattached
  /// scene object outside `ignore` (the floor counts). A necessary condition for any arm
  /// configuration that puts the hand there, thousands of times cheaper than a collision-free IK.
  bool hand_free(const Eigen::Isometry3d& X_WH, const HandJoints& joints,
                 const std::vector<int>& ignore = {}) const;

  /// Checks the straight joint-space segments of `path` (k, 7) so that no joint moves more than
  /// `resolution` radians between checked states. Returns the index of the first invalid
  /// segment's start (or of the invalid waypoint), -1 when the whole path is valid.
  int first_invalid(const Eigen::Ref<const Eigen::MatrixXd>& path, double resolution);

  /// Checks the states strictly after `a` up to and including `b` on the straight segment a-b,
  /// n = ceil(max |b - a| / resolution) equal steps (the same states first_invalid checks, so the
  /// planner's motion validator and the dense re-check agree exactly). `a` itself is assumed
  /// valid. With `last_valid` given the states are checked in order and the fraction of the last
  /// valid one (0 = a) is stored; without it, b first and then coarse to fine, which rejects a
  /// colliding motion sooner and gives the same answer.
  bool segment_valid(const JointVector& a, const JointVector& b, double resolution,
                     double* last_valid = nullptr);

 private:
  static int segment_steps(const JointVector& a, const JointVector& b, double resolution);
  static JointVector segment_state(const JointVector& a, const JointVector& b, int s, int n);
  bool interior_valid(const JointVector& a, const JointVector& b, double resolution);

  WamArm arm_;
  collision::CollisionWorld world_;
  std::vector<int> link_ids_;  // link0 .. link7
  int hand_link_ = -1;
  HandJoints hand_joints_ = open_hand();
  std::uint64_t checks_ = 0;
};

}  // namespace partgrasp::planning
