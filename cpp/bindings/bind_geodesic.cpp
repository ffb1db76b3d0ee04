// SPDX-License-Identifier: BSD-3-Clause
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "partgrasp/geodesic/geodesic.hpp"

namespace partgrasp::bindings {

using namespace partgrasp::geodesic;

void bind_geodesic(py::module_ m) {
  py::enum_<GeodesicMethod>(m, "GeodesicMethod", "Geodesic distance algorithm.")
      .value("heat", GeodesicMethod::Heat)
      .value("dijkstra", GeodesicMethod::Dijkstra)
      .value("fast_marching", GeodesicMethod::FastMarching)
      .value("fast_marching_idt", GeodesicMethod::FastMarchingIntrinsic);

  py::enum_<BaseSampling>(m, "BaseSampling", "How the base vertices of μ are chosen.")
      .value("farthest_point", BaseSampling::FarthestPoint)
      .value("area_uniform", BaseSampling::AreaUniform);

  m.def("vertex_areas", &vertex_areas, py::arg("vertices"), py::arg("faces"),
        "One third of the incident face areas per vertex.");

  // Construction and queries release the GIL: factorisation and solves run for milliseconds to
  // seconds, and the arguments are converted before the guard takes effect.
  py::class_<GeodesicSolver>(m, "GeodesicSolver", "Geodesic distances from source vertices.")
      .def("distance", py::overload_cast<Index>(&GeodesicSolver::distance), py::arg("source"),
           py::call_guard<py::gil_scoped_release>(), "Distances from one source vertex.")
      .def("distance", py::overload_cast<const std::vector<Index>&>(&GeodesicSolver::distance),
           py::arg("sources"), py::call_guard<py::gil_scoped_release>(),
           "Distances to the nearest of several source vertices.")
      .def("n_vertices", &GeodesicSolver::n_vertices)
      .def("method", &GeodesicSolver::method);

  py::class_<HeatGeodesicSolver, GeodesicSolver>(m, "HeatGeodesicSolver",
                                                 "Heat-method geodesics (CGAL).")
      .def(py::init<const VertexRef&, const FaceRef&, bool, double>(), py::arg("vertices"),
           py::arg("faces"), py::arg("intrinsic_delaunay") = true,
           py::arg("max_edge_ratio") = 0.0, py::call_guard<py::gil_scoped_release>())
      .def("intrinsic_delaunay", &HeatGeodesicSolver::intrinsic_delaunay)
      .def("max_edge_ratio", &HeatGeodesicSolver::max_edge_ratio);

  py::class_<DijkstraGeodesicSolver, GeodesicSolver>(m, "DijkstraGeodesicSolver",
                                                     "Dijkstra / fast-marching geodesics.")
      .def(py::init<const VertexRef&, const FaceRef&, bool, bool, bool>(), py::arg("vertices"),
           py::arg("faces"), py::arg("triangle_updates") = false,
           py::arg("unfold_obtuse") = true, py::arg("intrinsic_delaunay") = false,
           py::call_guard<py::gil_scoped_release>())
      .def("triangle_updates", &DijkstraGeodesicSolver::triangle_updates)
      .def("unfold_obtuse", &DijkstraGeodesicSolver::unfold_obtuse)
      .def("intrinsic_delaunay", &DijkstraGeodesicSolver::intrinsic_delaunay)
      .def("intrinsic_flips", &DijkstraGeodesicSolver::intrinsic_flips)
      .def("refused_flips", &DijkstraGeodesicSolver::refused_flips);

  // arg_v gives the defaults a Python spelling, so the generated stubs show a valid expression.
  m.def("geodesic_distance", &geodesic_distance, py::arg("vertices"), py::arg("faces"),
        py::arg("sources"), py::arg_v("method", GeodesicMethod::Heat, "GeodesicMethod.heat"),
        py::call_guard<py::gil_scoped_release>(), "One-off distances to the nearest source.");

  py::class_<IntegralGeodesicOptions>(m, "IntegralGeodesicOptions", "Options of integral_geodesic.")
      .def(py::init<>())
      .def_readwrite("n_bases", &IntegralGeodesicOptions::n_bases)
      .def_readwrite("sampling", &IntegralGeodesicOptions::sampling)
      .def_readwrite("method", &IntegralGeodesicOptions::method)
      .def_readwrite("seed", &IntegralGeodesicOptions::seed)
      .def_readwrite("heat_max_edge_ratio", &IntegralGeodesicOptions::heat_max_edge_ratio)
      .def_readwrite("unfold_obtuse", &IntegralGeodesicOptions::unfold_obtuse);

  py::class_<IntegralGeodesicResult>(m, "IntegralGeodesicResult", "μ and how it was obtained.")
      .def_readonly("mu", &IntegralGeodesicResult::mu)
      .def_readonly("mu_raw", &IntegralGeodesicResult::mu_raw)
      .def_readonly("bases", &IntegralGeodesicResult::bases)
      .def_readonly("base_areas", &IntegralGeodesicResult::base_areas)
      .def_readonly("seconds_factorize", &IntegralGeodesicResult::seconds_factorize)
      .def_readonly("seconds_distances", &IntegralGeodesicResult::seconds_distances)
      .def_readonly("seconds_total", &IntegralGeodesicResult::seconds_total);

  m.def("integral_geodesic", &integral_geodesic, py::arg("vertices"), py::arg("faces"),
        py::arg_v("options", IntegralGeodesicOptions{}, "IntegralGeodesicOptions()"),
        py::call_guard<py::gil_scoped_release>(),
        "The integral geodesic function of Hilaga et al., normalised to [0, 1].");
}

}  // namespace partgrasp::bindings
