// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// One registration function per area of the core, called from module.cpp in dependency order.

#include <pybind11/pybind11.h>

namespace partgrasp::bindings {

namespace py = pybind11;

void bind_common(py::module_& m);
void bind_mesh(py::module_& m);
void bind_reeb(py::module_& m);
void bind_geodesic(py::module_ m);  // by value: module.cpp passes def_submodule's result directly
void bind_baselines(py::module_ m);  // by value, like bind_geodesic
void bind_physics(py::module_ m);    // by value, like bind_geodesic
void bind_matching(py::module_ m);   // by value, like bind_geodesic
void bind_collision(py::module_ m);  // by value, like bind_geodesic
void bind_planning(py::module_ m);   // by value; after collision (WamWorld exposes its world)
void bind_grasp(py::module_ m);  // by value, like bind_geodesic
void bind_hand(py::module_ m);  // by value; uses grasp's Quality, so bound after it
void bind_graspmap(py::module_ m);  // by value; uses hand's GraspSimulator and ClosingResult

}  // namespace partgrasp::bindings
