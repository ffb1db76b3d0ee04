# SPDX-License-Identifier: BSD-3-Clause
# Part-based grasp maps (Algorithm 1): the trial loop over the hand area's simulator and the
# grasp area's quality; Eigen only beyond them.
add_library(partgrasp_graspmap STATIC algorithm1.cpp)
add_library(partgrasp::graspmap ALIAS partgrasp_graspmap)
target_include_directories(partgrasp_graspmap PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(partgrasp_graspmap PUBLIC Eigen3::Eigen partgrasp::hand partgrasp::grasp)
if(PARTGRASP_STRICT)
  target_compile_options(partgrasp_graspmap PRIVATE -Wall -Wextra -Werror)
else()
  target_compile_options(partgrasp_graspmap PRIVATE -Wall -Wextra)
endif()
