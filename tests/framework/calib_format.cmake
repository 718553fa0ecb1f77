# IMU calibration and noise file formats (framework/io/include/fusegraph/io/imu_calibration.hpp).
fusegraph_add_test(calib_format_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_format_test.cc
  LIBRARIES io fusegraph_test_support)
