// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/common/errors.hpp"
#include "partgrasp/graspmap/algorithm1.hpp"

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
      .def_readwrite("clearance", &SamplerOptions::clearance);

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
        d["trials"] = s.trials;
        d["start_in_collision"] = s.start_in_collision;
        d["no_contact"] = s.no_contact;
        d["closed_off_part"] = s.closed_off_part;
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
