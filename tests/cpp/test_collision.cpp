// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>

#include "partgrasp/collision/collision_world.hpp"
#include "partgrasp/common/errors.hpp"
#include "test_utils.hpp"

using partgrasp::InvalidInputError;
using partgrasp::collision::CollisionWorld;
using partgrasp::collision::Contact;
using partgrasp::collision::Shape;

namespace {
Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}
}  // namespace

TEST(CollisionWorld, SphereLinkAgainstBoxAndMesh) {
  CollisionWorld w;
  const int link = w.add_link("ball", {Shape::sphere(0.1, Eigen::Vector3d::Zero())});
  const int box = w.add_box("box", {0.2, 0.2, 0.2}, at(1.0, 0, 0));
  auto cube = partgrasp::test::cube();  // unit cube [0, 1]^3
  const int mesh = w.add_mesh("cube", cube.v, cube.f, at(0, 2.0, 0));
  EXPECT_FALSE(w.in_collision());
  // Distance to the box's face at x = 0.9 from the sphere's surface at x = 0.1.
  const auto d = w.distance();
  EXPECT_NEAR(d.distance, 0.8, 1e-6);
  EXPECT_EQ(d.second, "object:box");
  w.set_link_pose(link, at(0.85, 0, 0));
  std::vector<Contact> contacts;
  EXPECT_TRUE(w.in_collision(&contacts));
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_EQ(contacts[0].first, "link:ball");
  EXPECT_EQ(contacts[0].second, "object:box");
  // Inside the mesh cube's corner region: the mesh's BVH must report the contact.
  w.set_link_pose(link, at(0.05, 2.05, 0.05));
  EXPECT_TRUE(w.in_collision());
  w.set_link_object_allowed(link, mesh, true);
  EXPECT_FALSE(w.in_collision());
  w.set_link_object_allowed(link, mesh, false);
  w.set_object_enabled(mesh, false);
  EXPECT_FALSE(w.in_collision());
  (void)box;
}

TEST(CollisionWorld, SelfCollisionExcludesAllowedPairs) {
  CollisionWorld w;
  const int a = w.add_link("a", {Shape::capsule(0.05, {0, 0, 0}, {0, 0, 0.5})});
  const int b = w.add_link("b", {Shape::capsule(0.05, {0, 0, 0}, {0.5, 0, 0})});
  EXPECT_TRUE(w.in_collision());  // they share the origin
  w.set_link_pair_allowed(a, b, true);
  EXPECT_FALSE(w.in_collision());
  w.set_link_pair_allowed(a, b, false);
  w.set_link_pose(b, at(0, 0, 1.0));
  EXPECT_FALSE(w.in_collision());
}

TEST(CollisionWorld, AttachedObjectMovesWithTheLinkAndIsChecked) {
  CollisionWorld w;
  const int hand = w.add_link("hand", {Shape::box({0.05, 0.05, 0.05}, Eigen::Isometry3d::Identity())});
  const int held = w.add_box("held", {0.1, 0.1, 0.1}, at(0, 0, 0.1));
  const int wall = w.add_box("wall", {0.1, 1.0, 1.0}, at(1.0, 0, 0));
  EXPECT_FALSE(w.in_collision());  // static objects never collide with each other
  w.attach(held, hand);
  EXPECT_EQ(w.attached_link(held), hand);
  w.set_link_pose(hand, at(0.9, 0, -0.1));  // the held box is now at x = 0.9: inside the wall
  EXPECT_NEAR(w.object_pose(held).translation().x(), 0.9, 1e-12);
  std::vector<Contact> contacts;
  EXPECT_TRUE(w.in_collision(&contacts));
  bool object_pair = false;
  for (const auto& c : contacts) object_pair |= (c.first == "object:held" && c.second == "object:wall");
  EXPECT_TRUE(object_pair);
  w.set_object_pair_allowed(held, wall, true);
  w.set_link_object_allowed(hand, wall, true);
  EXPECT_FALSE(w.in_collision());
  EXPECT_THROW(w.set_object_pose(held, at(0, 0, 0)), InvalidInputError);
  w.detach(held);
  w.set_object_pose(held, at(0, 0, 0.1));
}

TEST(CollisionWorld, BadInputThrowsNamedErrors) {
  CollisionWorld w;
  auto cube = partgrasp::test::cube();
  cube.f(3, 1) = 42;
  try {
    w.add_mesh("broken", cube.v, cube.f, Eigen::Isometry3d::Identity());
    FAIL() << "expected InvalidInputError";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("face 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("broken"), std::string::npos) << e.what();
  }
  EXPECT_THROW(w.add_box("b", {0.1, -1.0, 0.1}, Eigen::Isometry3d::Identity()), InvalidInputError);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.linear() *= 2.0;
  EXPECT_THROW(w.add_box("c", {0.1, 0.1, 0.1}, bad), InvalidInputError);
  EXPECT_THROW(w.object_id("nothing"), InvalidInputError);
  EXPECT_THROW(w.set_link_pose(7, Eigen::Isometry3d::Identity()), InvalidInputError);
  w.add_box("d", {0.1, 0.1, 0.1}, Eigen::Isometry3d::Identity());
  EXPECT_THROW(w.add_box("d", {0.1, 0.1, 0.1}, Eigen::Isometry3d::Identity()), InvalidInputError);
}

TEST(CollisionWorld, ProbesTestShapesAndObjectPosesWithoutMovingAnything) {
  CollisionWorld w;
  const int box = w.add_box("box", {0.2, 0.2, 0.2}, at(1.0, 0, 0));
  auto cube = partgrasp::test::cube();  // unit cube [0, 1]^3
  const int mesh = w.add_mesh("cube", cube.v, cube.f, at(0, 2.0, 0));
  const std::vector<Shape> ball{Shape::sphere(0.1, Eigen::Vector3d::Zero())};
  EXPECT_FALSE(w.shapes_collide(ball, at(0.5, 0, 0)));
  EXPECT_TRUE(w.shapes_collide(ball, at(0.85, 0, 0)));
  EXPECT_FALSE(w.shapes_collide(ball, at(0.85, 0, 0), {box}));  // ignored
  EXPECT_TRUE(w.shapes_collide(ball, at(0.05, 2.05, 0.05)));  // through the mesh cube's corner
  // The cube moved onto the box collides there; its own pose is unchanged.
  // (FCL's meshes are surfaces: the cube's face x = 1 must cut the box.)
  EXPECT_TRUE(w.object_collides_at(mesh, at(1.0, -0.5, -0.5)));
  EXPECT_FALSE(w.object_collides_at(mesh, at(1.0, -0.5, -0.5), {box}));
  EXPECT_FALSE(w.object_collides_at(mesh, at(3.0, 3.0, 0)));
  EXPECT_TRUE(w.object_pose(mesh).isApprox(at(0, 2.0, 0)));
  // Disabled objects take part in no probe; bad ids are errors, not crashes.
  w.set_object_enabled(box, false);
  EXPECT_FALSE(w.shapes_collide(ball, at(0.85, 0, 0)));
  EXPECT_THROW(w.shapes_collide(ball, at(0, 0, 0), {7}), InvalidInputError);
  EXPECT_THROW(w.object_collides_at(9, at(0, 0, 0)), InvalidInputError);
}
