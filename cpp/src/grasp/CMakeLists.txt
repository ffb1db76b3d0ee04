# SPDX-License-Identifier: BSD-3-Clause
# Grasp quality: contact wrenches, friction cones, the 6-D hull (libqhull_r), Ferrari–Canny ε.
# libqhull_r is the reentrant C API (Debian libqhull-dev, bookworm and trixie: qhull 2020.2);
# pkg-config first, then a plain library search for systems without qhull_r.pc.
if(NOT TARGET partgrasp::dep_qhull_r)
  pkg_check_modules(QHULL_R QUIET IMPORTED_TARGET GLOBAL qhull_r)
  add_library(partgrasp::dep_qhull_r INTERFACE IMPORTED GLOBAL)
  if(QHULL_R_FOUND)
    target_link_libraries(partgrasp::dep_qhull_r INTERFACE PkgConfig::QHULL_R)
  else()
    find_path(PARTGRASP_QHULL_R_INCLUDE libqhull_r/libqhull_r.h)
    find_library(PARTGRASP_QHULL_R_LIB qhull_r)
    if(NOT PARTGRASP_QHULL_R_INCLUDE OR NOT PARTGRASP_QHULL_R_LIB)
      partgrasp_missing_dep("libqhull_r" "libqhull-dev")
    endif()
    target_include_directories(partgrasp::dep_qhull_r INTERFACE ${PARTGRASP_QHULL_R_INCLUDE})
    target_link_libraries(partgrasp::dep_qhull_r INTERFACE ${PARTGRASP_QHULL_R_LIB})
  endif()
endif()

add_library(partgrasp_grasp STATIC quality.cpp hull6.cpp)
add_library(partgrasp::grasp ALIAS partgrasp_grasp)
target_include_directories(partgrasp_grasp PUBLIC ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(partgrasp_grasp PUBLIC Eigen3::Eigen PRIVATE partgrasp::dep_qhull_r)
if(PARTGRASP_STRICT)
  target_compile_options(partgrasp_grasp PRIVATE -Wall -Wextra -Werror)
else()
  target_compile_options(partgrasp_grasp PRIVATE -Wall -Wextra)
endif()
