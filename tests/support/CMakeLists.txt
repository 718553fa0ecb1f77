# Scaffolding shared by the tests and the benchmarks, no GoogleTest or Benchmark dependency (so
# bench/ can use it without the tests). All headers are in this folder:
#   fusegraph_test_support         fusegraph_test_support.hpp: the static registry and graph
#                                  options, temporary folders, run-report lookup, the seed's hybrid
#                                  pipeline YAML; hybrid_sim.hpp: a synthetic biped-torso IMU
#   fusegraph_sim_test_support     sim_test_util.hpp: simulator scenarios and the built CLI
#   fusegraph_calib_test_support   calib_synthetic.hpp: calibration logs with known truth
add_library(fusegraph_test_support STATIC graph_support.cc temp_dir.cc)
target_include_directories(fusegraph_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusegraph_test_support PUBLIC engine math plugin_entry)
target_compile_options(fusegraph_test_support PRIVATE ${FUSEGRAPH_WARNINGS})

add_library(fusegraph_sim_test_support INTERFACE)
target_include_directories(fusegraph_sim_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusegraph_sim_test_support INTERFACE simulate)

if(FUSEGRAPH_BUILD_CALIBRATION)
  add_library(fusegraph_calib_test_support INTERFACE)
  target_include_directories(fusegraph_calib_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fusegraph_calib_test_support INTERFACE calibration)
endif()
