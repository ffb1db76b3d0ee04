// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.hpp"
#include "partgrasp/common/errors.hpp"
#include "partgrasp/graspmap/algorithm1.hpp"
#include "partgrasp/hand/closing.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::graspmap;

void bind_graspmap(py::module_ m) {
  py::class_<PartVoter>(m, "PartVoter",
                        "The eq. (1)-(2) vote over a labelled surface sample (exact nearest "
                        "neighbours).")
      .def(py::init<const VertexRef&, const Eigen::Ref<const IndexVector>&>(), py::arg("points"),
           py::arg("labels"))
      .def("nearest", &PartVoter::nearest, py::arg("point"), "Index of the nearest sample.")
      .def(
          "vote",
          [](const PartVoter& v, const VertexRef& contacts) {
            std::vector<Eigen::Vector3d> pts;
            pts.reserve(static_cast<size_t>(contacts.rows()));
            for (Eigen::Index i = 0; i < contacts.rows(); ++i) {
              if (!contacts.row(i).allFinite()) {
                throw InvalidInputError(detail::cat("contact ", i, " is not finite"));
              }
              pts.push_back(contacts.row(i).transpose());
            }
            const PartVoter::Vote r = v.vote(pts);
            return py::make_tuple(r.part, r.share);
          },
          py::arg("contacts"), "(winning part, its share of the votes) of contacts (c, 3).");

  py::class_<SupportPlane>(m, "SupportPlane",
                           "A half-space the hand must stay in, object frame: normal . x <= offset "
                           "for every hand point; `approach`: the open hand at the pregrasp and "
                           "on the approach too (a pick pose), else the closed hand only.")
      .def(py::init([](const Eigen::Vector3d& normal, double offset, bool approach) {
             return SupportPlane{normal, offset, approach};
           }),
           py::arg("normal"), py::arg("offset"), py::arg("approach") = true)
      .def_readwrite("normal", &SupportPlane::normal)
      .def_readwrite("offset", &SupportPlane::offset)
      .def_readwrite("approach", &SupportPlane::approach);

  m.attr("WRIST_SPHERE_RADIUS") = WRIST_SPHERE_RADIUS;
  m.attr("WRIST_CYLINDER_RADIUS") = WRIST_CYLINDER_RADIUS;
  m.attr("WRIST_OFFSET") = WRIST_OFFSET;

  m.def(
      "support_margins",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& X,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& joints,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& distal,
         const std::vector<SupportPlane>& supports, bool approach_only, bool wrist) {
        if (X.ndim() != 3 || X.shape(1) != 4 || X.shape(2) != 4) {
          throw InvalidInputError("support_margins: X_OH must have shape (n, 4, 4)");
        }
        const py::ssize_t n = X.shape(0);
        if (joints.ndim() != 2 || joints.shape(0) != n || joints.shape(1) != 4) {
          throw InvalidInputError(detail::cat("support_margins: joints must have shape (", n, ", 4)"));
        }
        if (distal.ndim() != 2 || distal.shape(0) != n || distal.shape(1) != 3) {
          throw InvalidInputError(detail::cat("support_margins: distal must have shape (", n, ", 3)"));
        }
        for (size_t k = 0; k < supports.size(); ++k) {
          const SupportPlane& s = supports[k];
          if (!s.normal.allFinite() || !std::isfinite(s.offset) ||
              std::abs(s.normal.norm() - 1.0) > 1e-6) {
            throw InvalidInputError(
                detail::cat("support_margins: support ", k, " needs a finite unit normal and offset"));
          }
        }
        std::vector<Eigen::Isometry3d> poses(static_cast<size_t>(n));
        std::vector<hand::Joints> q(static_cast<size_t>(n));
        std::vector<hand::DistalAngles> d(static_cast<size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
          Eigen::Matrix4d M;
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) M(r, c) = X.at(i, r, c);
          poses[i] = hand::checked_pose(M, detail::cat("X_OH[", i, "]").c_str());
          for (int k = 0; k < 4; ++k) q[i][k] = joints.at(i, k);
          for (int k = 0; k < 3; ++k) d[i][k] = distal.at(i, k);
          if (!q[i].allFinite() || !d[i].allFinite()) {
            throw InvalidInputError(detail::cat("support_margins: joints or distal angles of row ", i,
                                                " are not finite"));
          }
        }
        Eigen::VectorXd out(n);
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < n; ++i) {
          out[i] = support_margin(poses[i], q[i], d[i], supports, approach_only, wrist);
        }
        return out;
      },
      py::arg("X_OH"), py::arg("joints"), py::arg("distal"), py::arg("supports"),
      py::arg("approach_only") = false, py::arg("wrist") = true,
      "Per hand pose X_OH (n, 4, 4) with joints (n, 4) and distal angles (n, 3): the smallest "
      "margin offset - normal . x over the supports (or the approach supports only), (n,); "
      "negative where the hand crosses one, +inf for none.");

  py::class_<SamplerOptions>(m, "SamplerOptions", "Sampling parameters of Algorithm 1.")
      .def(py::init<>())
      .def_readwrite("per_part", &SamplerOptions::per_part)
      .def_readwrite("max_trials", &SamplerOptions::max_trials)
      .def_readwrite("surface_probability", &SamplerOptions::surface_probability)
      .def_readwrite("local_radius", &SamplerOptions::local_radius)
      .def_readwrite("axis_fraction", &SamplerOptions::axis_fraction)
      .def_readwrite("tilt_deg", &SamplerOptions::tilt_deg)
      .def_readwrite("roll_deg", &SamplerOptions::roll_deg)
      .def_readwrite("max_spread", &SamplerOptions::max_spread)
      .def_readwrite("t_preshape_probability", &SamplerOptions::t_preshape_probability)
      .def_readwrite("end_approach_probability", &SamplerOptions::end_approach_probability)
      .def_readwrite("min_pre_proximal", &SamplerOptions::min_pre_proximal)
      .def_readwrite("max_pre_proximal", &SamplerOptions::max_pre_proximal)
      .def_readwrite("pre_jitter", &SamplerOptions::pre_jitter)
      .def_readwrite("zero_offset_probability", &SamplerOptions::zero_offset_probability)
      .def_readwrite("max_offset", &SamplerOptions::max_offset)
      .def_readwrite("clearance", &SamplerOptions::clearance)
      .def_readwrite("supports", &SamplerOptions::supports)
      .def_readwrite("support_tilt_deg", &SamplerOptions::support_tilt_deg)
      .def_readwrite("support_wrist", &SamplerOptions::support_wrist)
      .def_readwrite("support_predict", &SamplerOptions::support_predict)
      .def_readwrite("max_draws", &SamplerOptions::max_draws)
      .def_readwrite("junction_radius", &SamplerOptions::junction_radius)
      .def_readwrite("junction_reach", &SamplerOptions::junction_reach)
      .def_readwrite("vote_stop", &SamplerOptions::vote_stop);

  m.def(
      "part_frame",
      [](const VertexRef& points) {
        const PartFrame f = part_frame(points);
        return py::make_tuple(f.centroid, f.axes, f.half_length, f.radius);
      },
      py::arg("points"), "(centroid (3,), axes (3, 3) columns e1 e2 e3, half length, radius).");

  py::class_<KeptGrasp>(m, "KeptGrasp", "A force-closure grasp of Algorithm 1.")
      .def_readonly("result", &KeptGrasp::result)
      .def_readonly("roll", &KeptGrasp::roll)
      .def_readonly("offset", &KeptGrasp::offset)
      .def_readonly("share", &KeptGrasp::share)
      .def_readonly("surface_mode", &KeptGrasp::surface_mode);

  py::class_<PartGraspStats>(m, "PartGraspStats", "Where the trials of one part ended.")
      .def("to_dict", [](const PartGraspStats& s) {
        py::dict d;
        d["draws"] = s.draws;
        d["rejected_support_draw"] = s.rejected_support_draw;
        d["trials"] = s.trials;
        d["rejected_support"] = s.rejected_support;
        d["rejected_support_closed"] = s.rejected_support_closed;
        d["start_in_collision"] = s.start_in_collision;
        d["no_contact"] = s.no_contact;
        d["closed_off_part"] = s.closed_off_part;
        d["stopped_off_part"] = s.stopped_off_part;
        d["rejected_rank"] = s.rejected_rank;
        d["rejected_projection"] = s.rejected_projection;
        d["rejected_hull"] = s.rejected_hull;
        d["force_closure"] = s.force_closure;
        d["surface_trials"] = s.surface_trials;
        d["surface_force_closure"] = s.surface_force_closure;
        d["seconds_closing"] = s.seconds_closing;
        d["seconds_vote"] = s.seconds_vote;
        d["seconds_quality"] = s.seconds_quality;
        d["seconds"] = s.seconds;
        d["seconds_start_in_collision"] = s.seconds_start_in_collision;
        d["seconds_no_contact"] = s.seconds_no_contact;
        d["seconds_off_part"] = s.seconds_off_part;
        d["seconds_rejected"] = s.seconds_rejected;
        d["seconds_kept"] = s.seconds_kept;
        d["seconds_kept_quality"] = s.seconds_kept_quality;
        return d;
      });

  m.def(
      "sample_part_grasps",
      [](const hand::GraspSimulator& sim, const PartVoter& voter, Index part,
         const VertexRef& vertices, const VertexRef& sample_points, const VertexRef& sample_normals,
         const SamplerOptions& options, std::uint64_t seed) {
        PartSurface surface{vertices, sample_points, sample_normals};
        PartGraspResult r;
        {
          py::gil_scoped_release release;
          r = sample_part_grasps(sim, voter, part, surface, options, seed);
        }
        return py::make_tuple(r.kept, r.stats);
      },
      py::arg("simulator"), py::arg("voter"), py::arg("part"), py::arg("vertices"),
      py::arg("sample_points"), py::arg("sample_normals"), py::arg("options"), py::arg("seed"),
      "Algorithm 1 for one part: (kept grasps, stats). The GIL is released.");
}

}  // namespace partgrasp::bindings
