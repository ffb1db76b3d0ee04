# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest QUIET)
if(NOT GTest_FOUND)
  partgrasp_missing_dep("GoogleTest" "libgtest-dev")
endif()
include(GoogleTest)

add_executable(partgrasp_tests
  test_mesh.cpp
  test_reeb.cpp
  test_boundaries.cpp
  test_geodesic.cpp
  test_baselines.cpp
)
target_link_libraries(partgrasp_tests PRIVATE partgrasp::core GTest::gtest_main)
target_compile_definitions(partgrasp_tests PRIVATE
  PARTGRASP_SHREC_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../shared/data/shrec07-dev")
# DISCOVERY_MODE PRE_TEST: list the cases when ctest runs, not at build time, so a build does not
# execute test binaries (and cross-builds stay possible).
gtest_discover_tests(partgrasp_tests DISCOVERY_MODE PRE_TEST)

# Collision and planning: their own executable, so it links FCL and OMPL and nothing else.
add_executable(partgrasp_planning_tests test_collision.cpp test_planning.cpp)
target_link_libraries(partgrasp_planning_tests PRIVATE partgrasp::planning GTest::gtest_main)
gtest_discover_tests(partgrasp_planning_tests DISCOVERY_MODE PRE_TEST)

# The ODE scene has its own executable so that iterating on it rebuilds nothing else.
add_executable(test_physics test_physics.cpp)
target_link_libraries(test_physics PRIVATE partgrasp::physics GTest::gtest_main)
gtest_discover_tests(test_physics DISCOVERY_MODE PRE_TEST)
# Hand and grasp areas: their own executables, so iterating on them never relinks the others.
add_executable(partgrasp_grasp_tests test_grasp.cpp)
target_link_libraries(partgrasp_grasp_tests PRIVATE partgrasp::grasp GTest::gtest_main)
gtest_discover_tests(partgrasp_grasp_tests DISCOVERY_MODE PRE_TEST)
add_executable(partgrasp_hand_tests test_hand.cpp)
target_link_libraries(partgrasp_hand_tests PRIVATE partgrasp::hand GTest::gtest_main)
gtest_discover_tests(partgrasp_hand_tests DISCOVERY_MODE PRE_TEST)
add_executable(partgrasp_graspmap_tests test_graspmap.cpp)
target_link_libraries(partgrasp_graspmap_tests PRIVATE partgrasp::graspmap GTest::gtest_main)
gtest_discover_tests(partgrasp_graspmap_tests DISCOVERY_MODE PRE_TEST)

# The matching area has its own executable: it links only partgrasp::matching (Eigen), so it
# builds in seconds without the CGAL units.
add_executable(partgrasp_matching_tests test_matching.cpp)
target_link_libraries(partgrasp_matching_tests PRIVATE partgrasp::matching GTest::gtest_main)
gtest_discover_tests(partgrasp_matching_tests DISCOVERY_MODE PRE_TEST)
