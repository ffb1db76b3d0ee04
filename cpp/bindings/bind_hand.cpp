// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>

#include <cmath>
#include <optional>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/common/errors.hpp"
#include "partgrasp/hand/barrett_hand.hpp"
#include "partgrasp/hand/closing.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::hand;
using RowMatrix4d = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
using Poses = py::array_t<double, py::array::c_style | py::array::forcecast>;

namespace {

RowMatrix4d to_matrix(const Eigen::Isometry3d& X) { return X.matrix(); }

// Contact fields as arrays: one row per contact, the layout the Python side vectorises over.
struct ContactArrays {
  Vertices points, normals;
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> links, faces;
  Eigen::VectorXd distances;
};

ContactArrays arrays_of(const std::vector<ContactPoint>& cs) {
  ContactArrays a;
  const auto n = static_cast<Eigen::Index>(cs.size());
  a.points.resize(n, 3);
  a.normals.resize(n, 3);
  a.links.resize(n);
  a.faces.resize(n);
  a.distances.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.points.row(i) = cs[i].point.transpose();
    a.normals.row(i) = cs[i].normal.transpose();
    a.links[i] = static_cast<int>(cs[i].link);
    a.faces[i] = cs[i].face;
    a.distances[i] = cs[i].distance;
  }
  return a;
}

}  // namespace

void bind_hand(py::module_ m) {
  m.attr("PALM_Z") = PALM_Z;
  m.attr("KNUCKLE_HEIGHT") = KNUCKLE_HEIGHT;
  m.attr("AW") = AW;
  m.attr("A1") = A1;
  m.attr("A2") = A2;
  m.attr("A3") = A3;
  m.attr("D3") = D3;
  m.attr("DISTAL_OFFSET") = DISTAL_OFFSET;
  m.attr("DISTAL_RATIO") = DISTAL_RATIO;
  m.attr("PROXIMAL_MAX") = PROXIMAL_MAX;
  m.attr("SPREAD_MAX") = SPREAD_MAX;
  m.attr("DISTAL_MAX") = DISTAL_MAX;
  m.attr("PALM_DIAMETER") = PALM_DIAMETER;
  m.attr("N_LINKS") = N_LINKS;

  py::enum_<Link>(m, "Link", "BarrettHand links in collision_boxes() order.")
      .value("palm", Link::Palm)
      .value("f1_proximal", Link::F1Proximal)
      .value("f1_distal", Link::F1Distal)
      .value("f2_proximal", Link::F2Proximal)
      .value("f2_distal", Link::F2Distal)
      .value("f3_proximal", Link::F3Proximal)
      .value("f3_distal", Link::F3Distal);
  m.def("link_name", [](int link) {
    if (link < 0 || link >= N_LINKS) throw InvalidInputError(detail::cat("link ", link, " is out of range [0, 7)"));
    return std::string(link_name(static_cast<Link>(link)));
  }, py::arg("link"), "Name of a link index.");

  m.def("coupled_distal", &coupled_distal, py::arg("joints"), "Distal angles θ/3 + 42° (3,).");
  m.def("check_joints", &check_joints, py::arg("joints"), "Raise unless joints are within limits.");
  m.def("clamp_joints", &clamp_joints, py::arg("joints"), "Clamp joints into their limits.");
  m.def("knuckle_frame", [](int finger, double spread) { return to_matrix(knuckle_frame(finger, spread)); },
        py::arg("finger"), py::arg("spread"), "Knuckle frame of a finger in H (4, 4).");
  m.def("fingertip", &fingertip, py::arg("finger"), py::arg("spread"), py::arg("theta"),
        py::arg("phi"), "Fingertip point in H (3,).");
  m.def(
      "collision_boxes",
      [](const Joints& q, std::optional<DistalAngles> distal) {
        const std::vector<OrientedBox> boxes =
            distal ? collision_boxes(q, *distal) : collision_boxes(q);
        py::list out;
        for (const auto& b : boxes) {
          out.append(py::make_tuple(static_cast<int>(b.link), to_matrix(b.X_HB), b.half_extents));
        }
        return out;
      },
      py::arg("joints"), py::arg("distal") = py::none(),
      "Seven (link, X_HB (4, 4), half_extents (3,)) tuples.");
  m.def("urdf", &urdf, "URDF of the hand.");

  py::class_<ClosingOptions>(m, "ClosingOptions", "Options of approach and closing.")
      .def(py::init<>())
      .def_readwrite("angle_step", &ClosingOptions::angle_step)
      .def_readwrite("angle_tolerance", &ClosingOptions::angle_tolerance)
      .def_readwrite("approach_step", &ClosingOptions::approach_step)
      .def_readwrite("approach_tolerance", &ClosingOptions::approach_tolerance)
      .def_readwrite("max_approach", &ClosingOptions::max_approach)
      .def_readwrite("contact_distance", &ClosingOptions::contact_distance)
      .def_readwrite("contact_merge", &ClosingOptions::contact_merge)
      .def_readwrite("max_contacts_per_link", &ClosingOptions::max_contacts_per_link)
      .def_readwrite("evaluate_quality", &ClosingOptions::evaluate_quality)
      .def_readwrite("bullet_candidates", &ClosingOptions::bullet_candidates);

  py::enum_<ClosingStatus>(m, "ClosingStatus", "How an approach-and-close trial ended.")
      .value("closed", ClosingStatus::Closed)
      .value("no_contact", ClosingStatus::NoContact)
      .value("start_in_collision", ClosingStatus::StartInCollision)
      .value("stopped", ClosingStatus::Stopped);

  py::class_<ClosingResult>(m, "ClosingResult", "Outcome of one approach-and-close trial.")
      .def_readonly("status", &ClosingResult::status)
      .def_property_readonly("X_OH", [](const ClosingResult& r) { return to_matrix(r.X_OH); })
      .def_readonly("standoff", &ClosingResult::standoff)
      .def_readonly("joints_pre", &ClosingResult::joints_pre)
      .def_readonly("joints", &ClosingResult::joints)
      .def_readonly("distal", &ClosingResult::distal)
      .def_readonly("breakaway", &ClosingResult::breakaway)
      .def_readonly("finger_contact", &ClosingResult::finger_contact)
      .def_readonly("quality", &ClosingResult::quality)
      .def_readonly("n_queries", &ClosingResult::n_queries)
      .def_property_readonly("n_contacts", [](const ClosingResult& r) { return r.contacts.size(); })
      .def_property_readonly("contact_points", [](const ClosingResult& r) { return arrays_of(r.contacts).points; })
      .def_property_readonly("contact_normals", [](const ClosingResult& r) { return arrays_of(r.contacts).normals; })
      .def_property_readonly("contact_links", [](const ClosingResult& r) { return arrays_of(r.contacts).links; })
      .def_property_readonly("contact_faces", [](const ClosingResult& r) { return arrays_of(r.contacts).faces; })
      .def_property_readonly("contact_distances", [](const ClosingResult& r) { return arrays_of(r.contacts).distances; });

  py::class_<GraspSimulator>(m, "GraspSimulator",
                             "An object in a Bullet collision world, for approach and closing.")
      .def(py::init([](const VertexRef& v, const FaceRef& f, const ClosingOptions& o,
                       double friction, int cone_edges, double torque_scale,
                       std::optional<Eigen::Vector3d> center) {
             grasp::QualityOptions q;
             q.friction = friction;
             q.cone_edges = cone_edges;
             q.torque_scale = torque_scale;
             if (center) q.center = *center;
             return std::make_unique<GraspSimulator>(v, f, o, q);
           }),
           py::arg("vertices"), py::arg("faces"),
           py::arg_v("options", ClosingOptions(), "ClosingOptions()"), py::arg("friction") = 0.4,
           py::arg("cone_edges") = 8, py::arg("torque_scale") = 0.0,
           py::arg("center") = py::none(), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("friction", [](const GraspSimulator& s) { return s.quality_options().friction; })
      .def_property_readonly("cone_edges", [](const GraspSimulator& s) { return s.quality_options().cone_edges; })
      .def_property_readonly("torque_scale", [](const GraspSimulator& s) { return s.quality_options().torque_scale; })
      .def_property_readonly("center", [](const GraspSimulator& s) { return s.quality_options().center; })
      .def(
          "simulate",
          [](const GraspSimulator& s, const Eigen::Matrix4d& X, const Joints& q, double offset) {
            const Eigen::Isometry3d X_OH = checked_pose(X, "X_OH_start");
            py::gil_scoped_release release;
            return s.simulate(X_OH, q, offset);
          },
          py::arg("X_OH_start"), py::arg("joints_pre"), py::arg("offset") = 0.0,
          "Approach along +z_H, back off offset, close, evaluate.")
      .def(
          "simulate_batch",
          [](const GraspSimulator& s, const Poses& X, const Poses& q, const Poses& offsets) {
            if (X.ndim() != 3 || X.shape(1) != 4 || X.shape(2) != 4) {
              throw InvalidInputError("X_OH_start must have shape (n, 4, 4)");
            }
            const auto n = X.shape(0);
            if (q.ndim() != 2 || q.shape(0) != n || q.shape(1) != 4) {
              throw InvalidInputError(detail::cat("joints_pre must have shape (", n, ", 4)"));
            }
            if (offsets.ndim() != 1 || offsets.shape(0) != n) {
              throw InvalidInputError(detail::cat("offsets must have shape (", n, ",)"));
            }
            std::vector<Eigen::Isometry3d> poses(static_cast<size_t>(n));
            std::vector<Joints> joints(static_cast<size_t>(n));
            for (py::ssize_t i = 0; i < n; ++i) {
              Eigen::Matrix4d M;
              for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c) M(r, c) = X.at(i, r, c);
              poses[i] = checked_pose(M, detail::cat("X_OH_start[", i, "]").c_str());
              for (int k = 0; k < 4; ++k) joints[i][k] = q.at(i, k);
            }
            std::vector<double> off(offsets.data(), offsets.data() + n);
            std::vector<ClosingResult> out;
            out.reserve(static_cast<size_t>(n));
            py::gil_scoped_release release;
            for (py::ssize_t i = 0; i < n; ++i) out.push_back(s.simulate(poses[i], joints[i], off[i]));
            return out;
          },
          py::arg("X_OH_start"), py::arg("joints_pre"), py::arg("offsets"),
          "simulate() for n trials: (n, 4, 4), (n, 4), (n,).")
      .def(
          "raycast",
          [](const GraspSimulator& s, const VertexRef& origins, const VertexRef& directions,
             double max_length) {
            if (origins.rows() != directions.rows()) {
              throw InvalidInputError("origins and directions must have the same number of rows");
            }
            const auto n = origins.rows();
            Eigen::Matrix<bool, Eigen::Dynamic, 1> hit(n);
            Vertices points = Vertices::Zero(n, 3), normals = Vertices::Zero(n, 3);
            Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> faces =
                Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>::Constant(n, -1);
            {
              py::gil_scoped_release release;
              for (Eigen::Index i = 0; i < n; ++i) {
                Eigen::Vector3d p, nn;
                Index f = -1;
                hit[i] = s.raycast(origins.row(i).transpose(), directions.row(i).transpose(),
                                   max_length, p, nn, f);
                if (hit[i]) {
                  points.row(i) = p.transpose();
                  normals.row(i) = nn.transpose();
                  faces[i] = f;
                }
              }
            }
            return py::make_tuple(hit, points, normals, faces);
          },
          py::arg("origins"), py::arg("directions"), py::arg("max_length"),
          "First hits of n rays: (hit (n,), points (n, 3), outward normals (n, 3), faces (n,)).")
      .def(
          "close",
          [](const GraspSimulator& s, const Eigen::Matrix4d& X, const Joints& q) {
            const Eigen::Isometry3d X_OH = checked_pose(X, "X_OH");
            py::gil_scoped_release release;
            return s.close(X_OH, q);
          },
          py::arg("X_OH"), py::arg("joints_pre"), "Close at a fixed pose and evaluate.")
      .def(
          "in_collision",
          [](const GraspSimulator& s, const Eigen::Matrix4d& X, const Joints& q,
             std::optional<DistalAngles> distal) {
            return s.in_collision(checked_pose(X, "X_OH"), q, distal ? *distal : coupled_distal(q));
          },
          py::arg("X_OH"), py::arg("joints"), py::arg("distal") = py::none(),
          "Whether the hand touches the object.")
      .def(
          "contacts",
          [](const GraspSimulator& s, const Eigen::Matrix4d& X, const Joints& q,
             std::optional<DistalAngles> distal, std::optional<double> max_distance) {
            const double d = max_distance ? *max_distance : s.options().contact_distance;
            if (!(d >= 0.0) || !std::isfinite(d)) {
              throw InvalidInputError(detail::cat("max_distance must be finite and >= 0, got ", d));
            }
            const ContactArrays a = arrays_of(
                s.contacts(checked_pose(X, "X_OH"), q, distal ? *distal : coupled_distal(q), d));
            return py::make_tuple(a.points, a.normals, a.links);
          },
          py::arg("X_OH"), py::arg("joints"), py::arg("distal") = py::none(),
          py::arg("max_distance") = py::none(),
          "Contacts of the hand at a fixed configuration: (points (c, 3), inward normals (c, 3), "
          "links (c,)); links within max_distance (default: the closing's contact_distance).");
}

}  // namespace partgrasp::bindings
