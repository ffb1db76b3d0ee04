# SPDX-License-Identifier: BSD-3-Clause
# pybind11: under pip, build isolation (or the venv) provides PyPI's copy; a plain CMake build finds
# Debian's pybind11-dev. The bindings compile with both (2.10 on bookworm, 2.13/3.x elsewhere).
find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  partgrasp_missing_dep("pybind11" "pybind11-dev (or: pip install pybind11)")
endif()

pybind11_add_module(_core MODULE
  module.cpp
  bind_common.cpp
  bind_mesh.cpp
  bind_reeb.cpp
  bind_geodesic.cpp
  bind_baselines.cpp
  bind_physics.cpp
  bind_matching.cpp
  bind_grasp.cpp
  bind_hand.cpp
  bind_graspmap.cpp
  bind_collision.cpp
  bind_planning.cpp
)
target_link_libraries(_core PRIVATE partgrasp::core partgrasp::physics partgrasp::matching partgrasp::grasp
                                    partgrasp::hand partgrasp::graspmap partgrasp::planning)
install(TARGETS _core LIBRARY DESTINATION partgrasp COMPONENT python)
