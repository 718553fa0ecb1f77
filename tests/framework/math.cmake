# Shared math headers (rotation.hpp, kalman.hpp, linear_system.hpp): ALGORITHM §1, §2.3, §4.1.
fusegraph_add_test(test_rotation SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_rotation.cc)
fusegraph_add_test(test_kalman SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_kalman.cc)
fusegraph_add_test(test_linear_system SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_linear_system.cc)
# ExtendedKalmanFilter<Model> (ceres::Jet autodiff; only the header-only ceres/jet.h is used).
find_path(FUSEGRAPH_CERES_JET_INCLUDE ceres/jet.h)
if(FUSEGRAPH_CERES_JET_INCLUDE)
  fusegraph_add_test(test_extended_kalman_filter
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_extended_kalman_filter.cc)
  target_include_directories(test_extended_kalman_filter SYSTEM PRIVATE ${FUSEGRAPH_CERES_JET_INCLUDE})
endif()
# SampleClock (framework/include/fusegraph/math/sample_clock.hpp): dt, median dt, gaps (DESIGN
# "Time and scheduling").
fusegraph_add_test(sample_clock_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/sample_clock_test.cc)
