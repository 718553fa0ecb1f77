# Shared math headers (rotation.hpp, kalman.hpp, linear_system.hpp): ALGORITHM §1, §2.3, §4.1.
fusegraph_add_test(test_rotation SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_rotation.cc)
fusegraph_add_test(test_kalman SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_kalman.cc)
fusegraph_add_test(test_linear_system SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_linear_system.cc)
# ExtendedKalmanFilter<Model> (ceres::Jet autodiff; only the header-only ceres/jet.h is used).
if(TARGET fusegraph::math_autodiff)
  fusegraph_add_test(test_extended_kalman_filter
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_extended_kalman_filter.cc
    LIBRARIES fusegraph::math_autodiff)
endif()
