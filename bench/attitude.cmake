# The attitude plugin: AttitudeFilter and AttitudeSmoother alone, and configs/orientation.yaml's
# pipeline (gravity_monitor + attitude_filter) through the graph.
fusegraph_add_bench(attitude_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/attitude_bench.cc
  LIBRARIES attitude_objects gravity_monitor_objects plugin_entry fusegraph_test_support)
