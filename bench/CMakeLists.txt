# Google Benchmark programs, one per component: speed is measured here, never asserted by tests.
# Figures: docs/PERFORMANCE.md and the plugins' READMEs.
# fusegraph_add_bench(<name> SOURCES <src>... [LIBRARIES <lib>...])
function(fusegraph_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE engine math benchmark::benchmark ${ARG_LIBRARIES})
  target_compile_options(${name} PRIVATE ${FUSEGRAPH_WARNINGS})
  target_compile_definitions(${name} PRIVATE FUSEGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FUSEGRAPH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endfunction()

# Engine: graph overhead per node (a chain of `gain` nodes).
fusegraph_add_bench(graph_bench SOURCES graph_bench.cc
  LIBRARIES basic_objects plugin_entry fusegraph_test_support)
# I/O and the csv_source / csv_sink pipeline: reader and writer throughput.
fusegraph_add_bench(csv_bench SOURCES csv_bench.cc
  LIBRARIES io csv_source_objects csv_sink_objects plugin_entry)
# The hybrid filter's blocks and the seed's hybrid pipeline through the graph.
fusegraph_add_bench(hybrid_bench SOURCES hybrid_bench.cc
  LIBRARIES gravity_monitor_objects adaptive_window_objects imu_model_objects hybrid_filter_objects
    plugin_entry fusegraph_test_support)
# kalman_filter (2- and 5-state) and extended_kalman_filter (both models): ns/sample.
if(TARGET extended_kalman_filter_objects)
  fusegraph_add_bench(kalman_bench SOURCES kalman_bench.cc
    LIBRARIES kalman_filter_objects extended_kalman_filter_objects plugin_entry
      fusegraph_test_support)
endif()
# Simulator and evaluation throughput.
fusegraph_add_bench(sim_bench SOURCES sim_bench.cc LIBRARIES simulate evaluate)
# Calibration: one hour of 200 Hz data, and batch throughput (logs/s) on 1 and 2 workers.
if(FUSEGRAPH_BUILD_CALIBRATION)
  fusegraph_add_bench(calib_bench SOURCES calib_bench.cc LIBRARIES fusegraph_calib_test_support)
endif()
# The attitude plugin: AttitudeFilter and AttitudeSmoother alone, and configs/orientation.yaml's
# pipeline (gravity_monitor + attitude_filter) through the graph.
fusegraph_add_bench(attitude_bench SOURCES attitude_bench.cc
  LIBRARIES attitude_objects gravity_monitor_objects plugin_entry fusegraph_test_support)
# fusegraph::Pipeline: ns per embedded step of configs/orientation.yaml (host inputs and outputs).
fusegraph_add_bench(embed_bench SOURCES embed_bench.cc
  LIBRARIES io attitude_objects gravity_monitor_objects plugin_entry fusegraph_test_support)

# Soak (issue 13 item 4): 10⁸ samples of configs/orientation.yaml's pipeline with random faults;
# by hand only (minutes; --soak_samples=N or FUSEGRAPH_SOAK_SAMPLES for a shorter run).
fusegraph_add_bench(soak_bench SOURCES soak_bench.cc
  LIBRARIES attitude_objects gravity_monitor_objects plugin_entry fusegraph_test_support simulate
    evaluate)
