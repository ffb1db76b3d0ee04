# SPDX-License-Identifier: BSD-3-Clause
# The static core library. It never sees pybind11; the bindings link it.
add_library(partgrasp_core STATIC
  src/common/version.cpp
  src/mesh/validation.cpp
  src/mesh/repair.cpp
  src/mesh/simplify.cpp
  src/reeb/reeb_graph.cpp src/reeb/boundaries.cpp
  src/geodesic/heat.cpp src/geodesic/dijkstra.cpp src/geodesic/integral_geodesic.cpp
  src/baselines/sdf_segmentation.cpp
)
add_library(partgrasp::core ALIAS partgrasp_core)
target_include_directories(partgrasp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(partgrasp_core PRIVATE PARTGRASP_VERSION="${PARTGRASP_VERSION}")
target_link_libraries(partgrasp_core PUBLIC Eigen3::Eigen Threads::Threads)
# CGAL is private: only the translation units that use it see its headers.
target_link_libraries(partgrasp_core PRIVATE CGAL::CGAL)
# The boundary refinement reproduces numpy's arithmetic bit for bit (the Python implementation is
# its reference): no fused multiply-adds, which round once where numpy rounds twice.
set_source_files_properties(src/reeb/boundaries.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# Eigen support for CGAL (Garland–Heckbert quadrics solve 4x4 systems with Eigen).
target_compile_definitions(partgrasp_core PRIVATE CGAL_EIGEN3_ENABLED)

if(PARTGRASP_STRICT)
  target_compile_options(partgrasp_core PRIVATE -Wall -Wextra -Werror)
else()
  target_compile_options(partgrasp_core PRIVATE -Wall -Wextra)
endif()

# GCC 12's -Wmaybe-uninitialized fires inside Eigen's fixed-size 4x4 matrices as CGAL's
# Garland–Heckbert quadrics use them: a known false positive of that warning with inlined Eigen.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/mesh/simplify.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
  # GCC 12 cannot prove that a vector sized from another vector's size() is not SIZE_MAX after
  # inlining and reports -Walloc-size-larger-than on it: a false positive.
  set_source_files_properties(src/reeb/reeb_graph.cpp PROPERTIES COMPILE_OPTIONS "-Wno-alloc-size-larger-than")
endif()

# Areas with their own library and dependency.
add_subdirectory(src/physics)
# Hand (BarrettHand kinematics and closing on Bullet) and grasp quality (wrench space, qhull):
# each its own static library so a change there rebuilds only that area.
add_subdirectory(src/grasp)
add_subdirectory(src/hand)
# Algorithm 1's trial loop (grasp maps), over hand and grasp.
add_subdirectory(src/graspmap)

# PATH graph matching and the linear assignment solver: Eigen only, its own small library so that
# iterating on it rebuilds neither CGAL unit (cmake --build build/venv --target partgrasp_matching).
add_library(partgrasp_matching STATIC src/matching/path.cpp)
add_library(partgrasp::matching ALIAS partgrasp_matching)
target_include_directories(partgrasp_matching PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(partgrasp_matching PUBLIC Eigen3::Eigen)
if(PARTGRASP_STRICT)
  target_compile_options(partgrasp_matching PRIVATE -Wall -Wextra -Werror)
else()
  target_compile_options(partgrasp_matching PRIVATE -Wall -Wextra)
endif()

# ---- collision (FCL 0.7) and planning (WAM kinematics, OMPL RRTConnect): their own static
# libraries so that they rebuild alone and link only the dependency they need.
partgrasp_find_fcl()
partgrasp_find_ompl()
add_library(partgrasp_collision STATIC src/collision/collision_world.cpp)
add_library(partgrasp::collision ALIAS partgrasp_collision)
target_include_directories(partgrasp_collision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(partgrasp_collision PUBLIC Eigen3::Eigen PRIVATE partgrasp::dep_fcl)

add_library(partgrasp_planning STATIC
  src/planning/wam.cpp
  src/planning/wam_world.cpp
  src/planning/motion_planner.cpp
)
add_library(partgrasp::planning ALIAS partgrasp_planning)
target_include_directories(partgrasp_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The hand library is linked for the BarrettHand's kinematics and collision boxes only (Eigen);
# its Bullet closing comes along as a link dependency.
target_link_libraries(partgrasp_planning PUBLIC partgrasp::collision partgrasp::hand Eigen3::Eigen
                                         PRIVATE partgrasp::dep_ompl)
foreach(_pg_target partgrasp_collision partgrasp_planning)
  if(PARTGRASP_STRICT)
    target_compile_options(${_pg_target} PRIVATE -Wall -Wextra -Werror)
  else()
    target_compile_options(${_pg_target} PRIVATE -Wall -Wextra)
  endif()
endforeach()
