# The models are differentiated with ceres::Jet (fusegraph::math_autodiff: the header-only
# ceres/jet.h, no libceres link).
if(NOT TARGET fusegraph::math_autodiff)
  message(STATUS "extended_kalman_filter: ceres/jet.h not found, plugin not built")
  return()
endif()
fusegraph_add_plugin(extended_kalman_filter
  SOURCES ekf_node.cc orientation_ekf.cc six_state_ekf.cc LIBRARIES fusegraph::math_autodiff)
