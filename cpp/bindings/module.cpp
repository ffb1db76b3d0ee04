// SPDX-License-Identifier: BSD-3-Clause
#include "bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "Private compiled core of partgrasp; use the partgrasp package instead.";
  // Order matters: pybind11 resolves the Python type of a C++ argument or base class at
  // registration time, so an area is bound after every area whose types it uses. common holds
  // the exception classes every later area throws.
  partgrasp::bindings::bind_common(m);
  auto mesh = m.def_submodule("mesh", "Mesh validation, repair and decimation.");
  partgrasp::bindings::bind_mesh(mesh);
  partgrasp::bindings::bind_baselines(m.def_submodule("baselines", "Published segmentation baselines (CGAL SDF)."));
  partgrasp::bindings::bind_geodesic(m.def_submodule("geodesic", "Geodesic distances and the integral geodesic μ."));
  auto reeb = m.def_submodule("reeb", "Reeb graphs and part segmentation.");
  partgrasp::bindings::bind_reeb(reeb);
  partgrasp::bindings::bind_physics(m.def_submodule("physics", "The ODE demonstration scene (paper §IV-A)."));
  partgrasp::bindings::bind_matching(m.def_submodule("matching", "PATH graph matching and linear assignment."));
  partgrasp::bindings::bind_grasp(m.def_submodule("grasp", "Wrench-space grasp quality (force closure, ε, volume)."));
  partgrasp::bindings::bind_hand(m.def_submodule("hand", "BarrettHand kinematics and closing on Bullet."));
  partgrasp::bindings::bind_graspmap(m.def_submodule("graspmap", "Algorithm 1: the part-based grasp sampler."));
  partgrasp::bindings::bind_collision(m.def_submodule("collision", "FCL collision world: scene objects, robot links, attachments."));
  partgrasp::bindings::bind_planning(m.def_submodule("planning", "WAM kinematics, IK, RRTConnect motion planning."));
}
