# ceres/jet.h is header-only: include it, do not link Ceres.
find_path(FUSEGRAPH_CERES_JET_INCLUDE ceres/jet.h)
if(NOT FUSEGRAPH_CERES_JET_INCLUDE)
  message(STATUS "extended_kalman_filter: ceres/jet.h not found, plugin not built")
  return()
endif()
fusegraph_add_plugin(extended_kalman_filter
  SOURCES ekf_node.cc orientation_ekf.cc six_state_ekf.cc)
target_include_directories(extended_kalman_filter_objects SYSTEM PUBLIC ${FUSEGRAPH_CERES_JET_INCLUDE})
target_include_directories(extended_kalman_filter_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
