# Offline IMU calibration with Ceres (ALGORITHM §3). Ceres stays out of the public headers.
find_package(Ceres REQUIRED)

add_library(calibration STATIC
  static_intervals.cc
  solver_common.cc
  accel_calibration.cc
  gyro_calibration.cc
  calibrate.cc
  model_selection.cc
  uncertainty.cc
  allan.cc
  imu_log.cc
  calibration_job.cc
  calibration_batch.cc
  batch_summary.cc
)
add_library(fusegraph::calibration ALIAS calibration)
target_include_directories(calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(calibration PUBLIC engine io math PRIVATE Ceres::ceres Threads::Threads)
target_compile_options(calibration PRIVATE ${FUSEGRAPH_WARNINGS})


if(FUSEGRAPH_BUILD_CLI)
  # `fusegraph calibrate`: registers itself with the CLI (fusegraph/cli/subcommand.hpp); an OBJECT
  # library, linked into the executable by framework/cli.
  add_library(calibrate_cli OBJECT cli_calibrate.cc)
  target_link_libraries(calibrate_cli PUBLIC calibration cli_api PRIVATE Threads::Threads)
  target_compile_options(calibrate_cli PRIVATE ${FUSEGRAPH_WARNINGS})
endif()
