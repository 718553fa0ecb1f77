# The biped IMU simulator (ALGORITHM §8.1) and `fusegraph simulate`.
add_library(simulate STATIC
  src/signals.cc
  src/trajectory.cc
  src/walking.cc
  src/calibration_session.cc
  src/imu_synthesizer.cc
  src/faults.cc
  src/scenario.cc
  src/simulate_files.cc
)
add_library(fusegraph::simulate ALIAS simulate)
target_include_directories(simulate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(simulate PUBLIC engine io math)
target_compile_options(simulate PRIVATE ${FUSEGRAPH_WARNINGS})

if(FUSEGRAPH_BUILD_CLI)
  # `fusegraph simulate`: registers itself with the CLI (fusegraph/cli/subcommand.hpp); an OBJECT
  # library, linked into the executable by framework/cli.
  add_library(simulate_cli OBJECT cli_simulate.cc)
  target_link_libraries(simulate_cli PUBLIC simulate cli_api)
  target_compile_options(simulate_cli PRIVATE ${FUSEGRAPH_WARNINGS})
endif()
