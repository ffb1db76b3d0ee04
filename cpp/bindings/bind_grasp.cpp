// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/grasp/quality.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::grasp;

namespace {
QualityOptions make_options(double friction, int cone_edges, const Eigen::Vector3d& center,
                            double torque_scale) {
  QualityOptions o;
  o.friction = friction;
  o.cone_edges = cone_edges;
  o.center = center;
  o.torque_scale = torque_scale;
  return o;
}
}  // namespace

void bind_grasp(py::module_ m) {
  py::class_<Quality>(m, "Quality", "Force closure, Ferrari–Canny ε (L1) and hull volume.")
      .def_readonly("force_closure", &Quality::force_closure)
      .def_readonly("epsilon", &Quality::epsilon)
      .def_readonly("volume", &Quality::volume)
      .def_readonly("n_wrenches", &Quality::n_wrenches)
      .def_readonly("rank", &Quality::rank)
      .def_readonly("stage", &Quality::stage)
      .def_readonly("hull", &Quality::hull)
      .def("__bool__", [](const Quality& q) { return q.force_closure; })
      .def("__repr__", [](const Quality& q) {
        return "Quality(force_closure=" + std::string(q.force_closure ? "True" : "False") +
               ", epsilon=" + std::to_string(q.epsilon) + ", volume=" + std::to_string(q.volume) +
               ")";
      });

  m.def(
      "primitive_wrenches",
      [](const VertexRef& points, const VertexRef& normals, double friction, int cone_edges,
         const Eigen::Vector3d& center, double torque_scale) {
        return primitive_wrenches(points, normals,
                                  make_options(friction, cone_edges, center, torque_scale));
      },
      py::arg("points"), py::arg("normals"), py::arg("friction") = 0.4, py::arg("cone_edges") = 8,
      py::arg_v("center", Eigen::Vector3d::Zero(), "numpy.zeros(3)"),
      py::arg("torque_scale") = 1.0, "Primitive wrenches (k, 6) of friction-cone edges.");
  m.def(
      "wrench_hull_quality",
      [](const Eigen::Ref<const Wrenches>& wrenches, int separation_iterations, bool qhull) {
        return wrench_hull_quality(wrenches, separation_iterations,
                                   qhull ? HullMethod::Qhull : HullMethod::Fast);
      },
      py::arg("wrenches"), py::arg("separation_iterations") = SEPARATION_ITERATIONS,
      py::arg("qhull") = false, py::call_guard<py::gil_scoped_release>(),
      "Quality of the convex hull of (k, 6) wrenches (separation_iterations of the exact "
      "rejection before the 6-D hull; 0: the hull alone, the same outcome; qhull: qhull's hull, "
      "not partgrasp's verified one).");
  m.def(
      "evaluate_contacts",
      [](const VertexRef& points, const VertexRef& normals, double friction, int cone_edges,
         const Eigen::Vector3d& center, double torque_scale) {
        py::gil_scoped_release release;
        return evaluate_contacts(points, normals,
                                 make_options(friction, cone_edges, center, torque_scale));
      },
      py::arg("points"), py::arg("normals"), py::arg("friction") = 0.4, py::arg("cone_edges") = 8,
      py::arg_v("center", Eigen::Vector3d::Zero(), "numpy.zeros(3)"),
      py::arg("torque_scale") = 1.0, "Quality of a contact set (inward normals).");
}

}  // namespace partgrasp::bindings
