# fusegraph::math — header-only numerics shared by the plugins and the tools (Kalman update,
# rotations, hot-path trigonometry, FOAW, rest statistics, linear-system discretisation).
# Depends on Eigen and the standard library only; knows nothing of nodes, ports or files.
add_library(math INTERFACE)
add_library(fusegraph::math ALIAS math)
target_include_directories(math INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(math INTERFACE Eigen3::Eigen)
target_compile_features(math INTERFACE cxx_std_20)

# fusegraph::math_autodiff — fusegraph/math/extended_kalman_filter.hpp, which differentiates the
# models with ceres::Jet. Only the header-only <ceres/jet.h> is used: libceres is not linked. The
# installed package defines the same target when it finds that header (fusegraphConfig.cmake).
find_path(FUSEGRAPH_CERES_JET_INCLUDE ceres/jet.h)
if(FUSEGRAPH_CERES_JET_INCLUDE)
  add_library(math_autodiff INTERFACE)
  add_library(fusegraph::math_autodiff ALIAS math_autodiff)
  target_include_directories(math_autodiff SYSTEM INTERFACE ${FUSEGRAPH_CERES_JET_INCLUDE})
  target_link_libraries(math_autodiff INTERFACE math)
else()
  message(STATUS "fusegraph: ceres/jet.h not found; the extended Kalman filter is not built")
endif()

install(TARGETS math EXPORT fusegraphTargets)
install(DIRECTORY include/fusegraph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
