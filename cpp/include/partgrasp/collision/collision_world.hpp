// SPDX-License-Identifier: BSD-3-Clause
#pragma once

/// @file
/// A collision world on FCL 0.7: scene objects (triangle meshes as BVHModel<OBBRSS>, boxes), robot
/// links made of primitive shapes, objects attached to a link (a grasped object), and the pair
/// filter (self-collision exclusions, allowed link–object contacts). The world knows nothing of
/// kinematics: the planning area sets the link poses from the arm's forward kinematics.
///
/// Checked pairs: link–link unless allowed; link–object unless allowed or the object is attached
/// to that link; object–object only when one of them is attached (static scenery never moves)
/// and the pair is not allowed. FCL's own headers stay in the implementation file.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "partgrasp/common/types.hpp"

namespace partgrasp::collision {

/// @brief A primitive shape of a robot link, posed in the link's frame.
struct Shape {
  enum class Kind { Box, Sphere, Capsule, Cylinder };
  Kind kind = Kind::Box;
  /// Box: full side lengths (x, y, z). Sphere: (radius, -, -). Capsule and cylinder: (radius,
  /// length along the shape's own z, -); the shape is centred on its frame's origin.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();

  static Shape box(const Eigen::Vector3d& size, const Eigen::Isometry3d& X_LS);
  static Shape sphere(double radius, const Eigen::Vector3d& center);
  /// A capsule (cylinder) whose axis runs from point a to point b of the link frame.
  static Shape capsule(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  static Shape cylinder(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
};

/// @brief One colliding pair, by name ("link:forearm", "object:table").
struct Contact {
  std::string first;
  std::string second;
};

/// @brief The closest checked pair and its distance (negative = unknown penetration).
struct DistanceResult {
  double distance = 0.0;
  std::string first;
  std::string second;
  Eigen::Vector3d point_first = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_second = Eigen::Vector3d::Zero();
};

class CollisionWorld {
 public:
  CollisionWorld();
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  // ---- scene objects
  /// A triangle mesh (BVHModel<OBBRSS>) in its own frame O, placed at X_WO. Returns its id.
  int add_mesh(const std::string& name, const VertexRef& vertices, const FaceRef& faces,
               const Eigen::Isometry3d& X_WO);
  /// A box of full side lengths `size` centred on its frame, placed at X_WO.
  int add_box(const std::string& name, const Eigen::Vector3d& size, const Eigen::Isometry3d& X_WO);
  int n_objects() const;
  int object_id(const std::string& name) const;  ///< throws InvalidInputError when unknown
  const std::string& object_name(int id) const;
  void set_object_pose(int id, const Eigen::Isometry3d& X_WO);
  Eigen::Isometry3d object_pose(int id) const;
  /// Disabled objects take part in no check (e.g. an object not yet in the scene).
  void set_object_enabled(int id, bool enabled);

  // ---- robot links
  int add_link(const std::string& name, const std::vector<Shape>& shapes);
  int n_links() const;
  int link_id(const std::string& name) const;
  const std::string& link_name(int id) const;
  void set_link_shapes(int link, const std::vector<Shape>& shapes);
  void set_link_pose(int link, const Eigen::Isometry3d& X_WL);
  Eigen::Isometry3d link_pose(int link) const;
  void set_link_pair_allowed(int a, int b, bool allowed);
  void set_link_object_allowed(int link, int object, bool allowed);
  void set_object_pair_allowed(int a, int b, bool allowed);

  // ---- attachments
  /// Attaches `object` to `link` keeping their current relative pose; from now on the object
  /// moves with the link (set_link_pose) and is checked against the scene and the other links.
  void attach(int object, int link);
  void detach(int object);
  int attached_link(int object) const;  ///< -1 when free

  // ---- queries
  /// True when any checked pair collides; with `contacts`, collects every colliding pair.
  bool in_collision(std::vector<Contact>* contacts = nullptr) const;
  /// Minimum distance over the checked pairs (robot and attached objects vs the rest).
  DistanceResult distance() const;

  // ---- probes: where something would collide, without moving anything
  /// True when `shapes`, posed at X_WL * X_LS, intersect an enabled object that is attached to no
  /// link and is not listed in `ignore`. Links are not involved: the planner asks this of the
  /// hand at a grasp or place pose before any IK exists (a cheap screen of a grasp).
  bool shapes_collide(const std::vector<Shape>& shapes, const Eigen::Isometry3d& X_WL,
                      const std::vector<int>& ignore = {}) const;
  /// True when `object`'s geometry, placed at X_WO, intersects another enabled, unattached
  /// object not listed in `ignore` (e.g. a goal pose that overlaps a neighbour).
  bool object_collides_at(int object, const Eigen::Isometry3d& X_WO,
                          const std::vector<int>& ignore = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partgrasp::collision
