// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/collision/collision_world.hpp"
#include "pose_utils.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::collision;
using PoseIn = Eigen::Ref<const Eigen::MatrixXd>;

void bind_collision(py::module_ m) {
  py::class_<Shape> shape(m, "Shape", "A primitive shape of a robot link, posed in the link frame.");
  py::enum_<Shape::Kind>(shape, "Kind")
      .value("box", Shape::Kind::Box)
      .value("sphere", Shape::Kind::Sphere)
      .value("capsule", Shape::Kind::Capsule)
      .value("cylinder", Shape::Kind::Cylinder);
  shape.def_readonly("kind", &Shape::kind)
      .def_readonly("size", &Shape::size)
      .def_property_readonly("X_LS", [](const Shape& s) { return to_matrix(s.X_LS); })
      .def_static("box", [](const Eigen::Vector3d& size, const PoseIn& X) {
            return Shape::box(size, to_isometry(X, "Shape.box"));
          }, py::arg("size"), py::arg("X_LS"))
      .def_static("sphere", &Shape::sphere, py::arg("radius"), py::arg("center"))
      .def_static("capsule", &Shape::capsule, py::arg("radius"), py::arg("a"), py::arg("b"))
      .def_static("cylinder", &Shape::cylinder, py::arg("radius"), py::arg("a"), py::arg("b"));

  py::class_<Contact>(m, "Contact", "A colliding pair, by name ('link:hand', 'object:cup').")
      .def_readonly("first", &Contact::first)
      .def_readonly("second", &Contact::second)
      .def("__repr__", [](const Contact& c) { return "<Contact " + c.first + " / " + c.second + ">"; });

  py::class_<DistanceResult>(m, "DistanceResult", "The closest checked pair.")
      .def_readonly("distance", &DistanceResult::distance)
      .def_readonly("first", &DistanceResult::first)
      .def_readonly("second", &DistanceResult::second)
      .def_readonly("point_first", &DistanceResult::point_first)
      .def_readonly("point_second", &DistanceResult::point_second);

  py::class_<CollisionWorld>(m, "CollisionWorld",
                             "FCL collision world: scene objects, robot links, attachments.")
      .def(py::init<>())
      .def("add_mesh", [](CollisionWorld& w, const std::string& name, const VertexRef& v,
                          const FaceRef& f, const PoseIn& X) {
             return w.add_mesh(name, v, f, to_isometry(X, "add_mesh: X_WO"));
           }, py::arg("name"), py::arg("vertices"), py::arg("faces"), py::arg("X_WO"))
      .def("add_box", [](CollisionWorld& w, const std::string& name, const Eigen::Vector3d& size,
                         const PoseIn& X) { return w.add_box(name, size, to_isometry(X, "add_box: X_WO")); },
           py::arg("name"), py::arg("size"), py::arg("X_WO"))
      .def("n_objects", &CollisionWorld::n_objects)
      .def("object_id", &CollisionWorld::object_id, py::arg("name"))
      .def("object_name", &CollisionWorld::object_name, py::arg("id"))
      .def("set_object_pose", [](CollisionWorld& w, int id, const PoseIn& X) {
             w.set_object_pose(id, to_isometry(X, "set_object_pose: X_WO"));
           }, py::arg("id"), py::arg("X_WO"))
      .def("object_pose", [](const CollisionWorld& w, int id) { return to_matrix(w.object_pose(id)); },
           py::arg("id"))
      .def("set_object_enabled", &CollisionWorld::set_object_enabled, py::arg("id"), py::arg("enabled"))
      .def("add_link", &CollisionWorld::add_link, py::arg("name"), py::arg("shapes"))
      .def("n_links", &CollisionWorld::n_links)
      .def("link_id", &CollisionWorld::link_id, py::arg("name"))
      .def("link_name", &CollisionWorld::link_name, py::arg("id"))
      .def("set_link_shapes", &CollisionWorld::set_link_shapes, py::arg("link"), py::arg("shapes"))
      .def("set_link_pose", [](CollisionWorld& w, int link, const PoseIn& X) {
             w.set_link_pose(link, to_isometry(X, "set_link_pose: X_WL"));
           }, py::arg("link"), py::arg("X_WL"))
      .def("link_pose", [](const CollisionWorld& w, int link) { return to_matrix(w.link_pose(link)); },
           py::arg("link"))
      .def("set_link_pair_allowed", &CollisionWorld::set_link_pair_allowed, py::arg("a"), py::arg("b"),
           py::arg("allowed"))
      .def("set_link_object_allowed", &CollisionWorld::set_link_object_allowed, py::arg("link"),
           py::arg("object"), py::arg("allowed"))
      .def("set_object_pair_allowed", &CollisionWorld::set_object_pair_allowed, py::arg("a"),
           py::arg("b"), py::arg("allowed"))
      .def("attach", &CollisionWorld::attach, py::arg("object"), py::arg("link"))
      .def("detach", &CollisionWorld::detach, py::arg("object"))
      .def("attached_link", &CollisionWorld::attached_link, py::arg("object"))
      .def("in_collision", [](const CollisionWorld& w) { return w.in_collision(); },
           py::call_guard<py::gil_scoped_release>())
      .def("contacts", [](const CollisionWorld& w) {
             std::vector<Contact> c;
             w.in_collision(&c);
             return c;
           }, py::call_guard<py::gil_scoped_release>(), "Every colliding checked pair.")
      .def("distance", &CollisionWorld::distance, py::call_guard<py::gil_scoped_release>())
      .def("shapes_collide", [](const CollisionWorld& w, const std::vector<Shape>& shapes, const PoseIn& X,
                                const std::vector<int>& ignore) {
             return w.shapes_collide(shapes, to_isometry(X, "shapes_collide: X_WL"), ignore);
           }, py::arg("shapes"), py::arg("X_WL"), py::arg("ignore") = std::vector<int>{},
           "Would `shapes` at X_WL hit an enabled, unattached object outside `ignore`? (no links)")
      .def("object_collides_at", [](const CollisionWorld& w, int object, const PoseIn& X,
                                    const std::vector<int>& ignore) {
             return w.object_collides_at(object, to_isometry(X, "object_collides_at: X_WO"), ignore);
           }, py::arg("object"), py::arg("X_WO"), py::arg("ignore") = std::vector<int>{},
           "Would the object at X_WO hit another enabled, unattached object outside `ignore`?");
}

}  // namespace partgrasp::bindings
