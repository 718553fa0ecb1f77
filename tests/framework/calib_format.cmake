# IMU calibration and noise file formats (framework/include/fusegraph/imu_calibration.hpp).
fusegraph_add_test(calib_format_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_format_test.cc
  LIBRARIES fusegraph_test_support)
