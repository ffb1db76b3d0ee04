// SPDX-License-Identifier: BSD-3-Clause
#include "partgrasp/planning/wam_world.hpp"

#include <algorithm>
#include <cmath>

#include "partgrasp/common/errors.hpp"
#include "partgrasp/hand/barrett_hand.hpp"

namespace partgrasp::planning {

using collision::Shape;

std::vector<Shape> hand_shapes(const HandJoints& joints) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(joints[i])) {
      throw InvalidInputError(detail::cat("hand joints: joint ", i, " is not finite"));
    }
  }
  // The hand area's BH8-280 boxes (palm + two links per finger, coupled distal angles), posed in
  // H = DH frame 7. Out-of-range joints are clamped rather than rejected: a grasp map may store
  // a closed angle a hair past a limit after the closing loop's last step.
  std::vector<Shape> shapes;
  for (const auto& b : hand::collision_boxes(hand::clamp_joints(joints))) {
    shapes.push_back(Shape::box(2.0 * b.half_extents, b.X_HB));
  }
  // The hand's body below the palm (mounting face to palm surface, 89 mm across): the palm box
  // of collision_boxes() is the palm plate only.
  shapes.push_back(Shape::cylinder(0.5 * hand::PALM_DIAMETER, {0, 0, 0}, {0, 0, hand::PALM_Z}));
  return shapes;
}

HandJoints open_hand() {
  constexpr double kUpright = 0.5 * 3.14159265358979323846;
  return HandJoints(0.0, kUpright, kUpright, kUpright);
}

std::vector<std::vector<Shape>> wam_link_shapes() {
  // The shapes are laid out in world coordinates at q = 0 with the base at the origin (arm
  // straight up) and carried into each DH frame: X_iS = X_Wi(0)^-1 X_WS. Radii: upper arm
  // tube 45 mm, forearm 40 mm (so that the folded home pose, where the elbow offsets a3 = -a4 =
  // 45 mm keep the two axes 90 mm apart, is free), housings as spheres.
  const WamArm arm;
  const auto X = arm.link_frames(JointVector::Zero());
  const Eigen::Vector3d S = X[0].translation();          // shoulder centre
  const Eigen::Vector3d z2 = X[2].linear().col(2);       // upper-arm axis
  const Eigen::Vector3d E = S + 0.55 * z2;               // elbow, on the upper-arm axis
  const Eigen::Vector3d o3 = X[3].translation();
  const Eigen::Vector3d o4 = X[4].translation();
  const Eigen::Vector3d z4 = X[4].linear().col(2);       // forearm axis
  const Eigen::Vector3d Wc = X[5].translation();         // wrist centre
  const Eigen::Vector3d o7 = X[7].translation();
  std::vector<std::vector<Shape>> world(8);
  // Base and shoulder yoke stay below the upper arm's sweep over joint 2's whole range: the
  // +-2.0 rad limits are the real arm's mechanical stops, and its documented home (0, -2, 0,
  // 3.13, 0, 0, 0) rests there (DESIGN.md §4), so the upper arm must not meet links 0 and 1 at
  // |q2| <= 2.0 for any q1, q3. At q2 = 2.0 the upper arm points 24.6 deg below horizontal: its
  // 45 mm capsule (from 0.12 m along the axis) passes 0.251 m above the base at 0.109 m out
  // and 0.212 m above the base box's corner (0.184 m out). Hence the yoke's top at 0.25 m
  // (0.28 m met the capsule beyond |q2| = 1.8) and the base box's top at 0.20 m (0.24 m met it
  // beyond 1.9); both tested in test_planning.cpp (UpperArmClearsBaseOverJoint2Range).
  Eigen::Isometry3d base_box = Eigen::Isometry3d::Identity();
  base_box.translation() = Eigen::Vector3d(0, 0, 0.10);
  world[0].push_back(Shape::box({0.26, 0.26, 0.20}, base_box));
  world[1].push_back(Shape::cylinder(0.09, {0, 0, 0.20}, {0, 0, 0.25}));
  world[2].push_back(Shape::sphere(0.09, S));
  world[3].push_back(Shape::capsule(0.045, S + 0.12 * z2, E - 0.06 * z2));
  world[4].push_back(Shape::sphere(0.05, 0.5 * (o3 + o4)));
  world[5].push_back(Shape::capsule(0.04, o4 + 0.06 * z4, Wc - 0.05 * z4));
  world[6].push_back(Shape::sphere(0.05, Wc));
  world[7].push_back(Shape::cylinder(0.045, Wc, o7));
  std::vector<std::vector<Shape>> local(8);
  for (int i = 0; i < 8; ++i) {
    // Link 0 is fixed to the base B; link i >= 1 moves with DH frame i.
    const Eigen::Isometry3d X_iW =
        i == 0 ? Eigen::Isometry3d::Identity() : Eigen::Isometry3d(X[i].inverse());
    for (Shape s : world[i]) {
      s.X_LS = X_iW * s.X_LS;
      local[i].push_back(s);
    }
  }
  return local;
}

WamWorld::WamWorld(const Eigen::Isometry3d& X_WB, bool with_floor) : arm_(X_WB) {
  const auto shapes = wam_link_shapes();
  for (int i = 0; i < 8; ++i) {
    link_ids_.push_back(world_.add_link("link" + std::to_string(i), shapes[i]));
  }
  hand_link_ = world_.add_link("hand", hand_shapes(hand_joints_));
  // Self-collision: adjacent links touch at their joints by construction; link 7 (the wrist
  // plate) and the hand are one rigid body, and the wrist housing (6) holds the plate.
  for (int i = 0; i + 1 < 8; ++i) world_.set_link_pair_allowed(link_ids_[i], link_ids_[i + 1], true);
  world_.set_link_pair_allowed(link_ids_[7], hand_link_, true);
  world_.set_link_pair_allowed(link_ids_[6], hand_link_, true);
  // The shoulder housing (1) sits on the base, and the shoulder sphere (2) turns inside (1).
  world_.set_link_pair_allowed(link_ids_[0], link_ids_[2], true);
  // Joints 5, 6 and 7 intersect at the wrist centre (a spherical wrist): the forearm's end (5)
  // and the wrist plate (7) meet there by construction, whatever q6.
  world_.set_link_pair_allowed(link_ids_[5], link_ids_[7], true);
  if (with_floor) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = X_WB.translation() + Eigen::Vector3d(0, 0, -0.05);
    // A 0.1 m thick slab whose top face is the floor plane z = base height: FCL's halfspace has
    // no distance query against meshes, a slab does.
    const int floor = world_.add_box("floor", {6.0, 6.0, 0.1}, X);
    world_.set_link_object_allowed(link_ids_[0], floor, true);
  }
  set_configuration(WamArm::ready());
}

int WamWorld::add_mesh(const std::string& name, const VertexRef& V, const FaceRef& F,
                       const Eigen::Isometry3d& X_WO) {
  const int id = world_.add_mesh(name, V, F, X_WO);
  return id;
}

int WamWorld::add_box(const std::string& name, const Eigen::Vector3d& size,
                      const Eigen::Isometry3d& X_WO) {
  return world_.add_box(name, size, X_WO);
}

void WamWorld::set_hand_joints(const HandJoints& joints) {
  world_.set_link_shapes(hand_link_, hand_shapes(joints));
  hand_joints_ = joints;
}

void WamWorld::set_configuration(const JointVector& q) {
  WamArm::check_finite(q, "configuration");
  const auto X = arm_.link_frames(q);
  world_.set_link_pose(link_ids_[0], arm_.base_pose());
  for (int i = 1; i < 8; ++i) world_.set_link_pose(link_ids_[i], X[i]);
  world_.set_link_pose(hand_link_, X[7]);  // X_7H = I (the lead's convention)
}

bool WamWorld::is_valid(const JointVector& q) {
  ++checks_;
  if (!arm_.within_limits(q)) return false;
  set_configuration(q);
  return !world_.in_collision();
}

std::vector<collision::Contact> WamWorld::contacts(const JointVector& q) {
  set_configuration(q);
  std::vector<collision::Contact> out;
  world_.in_collision(&out);
  return out;
}

collision::DistanceResult WamWorld::clearance(const JointVector& q) {
  set_configuration(q);
  return world_.distance();
}

void WamWorld::attach(int object) { world_.attach(object, hand_link_); }
void WamWorld::detach(int object) { world_.detach(object); }
void WamWorld::set_hand_object_allowed(int object, bool allowed) {
  world_.set_link_object_allowed(hand_link_, object, allowed);
}

bool WamWorld::hand_free(const Eigen::Isometry3d& X_WH, const HandJoints& joints,
                         const std::vector<int>& ignore) const {
  return !world_.shapes_collide(hand_shapes(joints), X_WH, ignore);
}

int WamWorld::first_invalid(const Eigen::Ref<const Eigen::MatrixXd>& path, double resolution) {
  if (path.cols() != kWamDof) {
    throw InvalidInputError(detail::cat("path must have ", kWamDof, " columns, got ", path.cols()));
  }
  if (!(resolution > 0)) throw InvalidInputError("resolution must be positive");
  for (Eigen::Index k = 0; k < path.rows(); ++k) {
    const JointVector a = path.row(k).transpose();
    if (!is_valid(a)) return static_cast<int>(k);
    if (k + 1 == path.rows()) break;
    const JointVector b = path.row(k + 1).transpose();
    if (!interior_valid(a, b, resolution)) return static_cast<int>(k);
  }
  return -1;
}

int WamWorld::segment_steps(const JointVector& a, const JointVector& b, double resolution) {
  return std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / resolution)));
}

JointVector WamWorld::segment_state(const JointVector& a, const JointVector& b, int s, int n) {
  // s = n is b itself (exactly; a + (b - a) * 1 may round off it).
  return s == n ? b : JointVector(a + (b - a) * (static_cast<double>(s) / n));
}

bool WamWorld::interior_valid(const JointVector& a, const JointVector& b, double resolution) {
  const int n = segment_steps(a, b, resolution);
  // Coarse to fine (every 4th state, then the rest): the same states, a colliding motion is
  // rejected after fewer checks.
  constexpr int kStride = 4;
  for (int s = kStride; s < n; s += kStride) {
    if (!is_valid(segment_state(a, b, s, n))) return false;
  }
  for (int s = 1; s < n; ++s) {
    if (s % kStride != 0 && !is_valid(segment_state(a, b, s, n))) return false;
  }
  return true;
}

bool WamWorld::segment_valid(const JointVector& a, const JointVector& b, double resolution,
                             double* last_valid) {
  if (!(resolution > 0)) throw InvalidInputError("resolution must be positive");
  if (last_valid == nullptr) return is_valid(b) && interior_valid(a, b, resolution);
  const int n = segment_steps(a, b, resolution);
  for (int s = 1; s <= n; ++s) {
    if (!is_valid(segment_state(a, b, s, n))) {
      *last_valid = static_cast<double>(s - 1) / n;
      return false;
    }
  }
  *last_valid = 1.0;
  return true;
}

}  // namespace partgrasp::planning
