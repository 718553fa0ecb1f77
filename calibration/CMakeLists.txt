# Offline IMU calibration with Ceres (ALGORITHM §3). Ceres stays out of the public headers.
find_package(Ceres REQUIRED)

add_library(calibration STATIC
  static_intervals.cc
  solver_common.cc
  accel_calibration.cc
  gyro_calibration.cc
  calibrate.cc
  allan.cc
  imu_log.cc
  calibration_job.cc
  calibration_batch.cc
)
add_library(fusegraph::calibration ALIAS calibration)
target_include_directories(calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(calibration PUBLIC engine io math PRIVATE Ceres::ceres Threads::Threads)
target_compile_options(calibration PRIVATE ${FUSEGRAPH_WARNINGS})


# The `fusegraph calibrate` subcommand; framework/cli links `calibrate_cli` into the executable
# when the target exists (alias calibration_cli).
add_library(calibrate_cli STATIC cli_calibrate.cc)
add_library(calibration_cli ALIAS calibrate_cli)
target_link_libraries(calibrate_cli PUBLIC calibration CLI11::CLI11 PRIVATE Threads::Threads)
target_include_directories(calibrate_cli PUBLIC ${PROJECT_SOURCE_DIR}/framework/cli)
target_compile_options(calibrate_cli PRIVATE ${FUSEGRAPH_WARNINGS})
