# Hybrid-filter blocks and the seed's hybrid pipeline through the graph (helper "hybrid").
fusegraph_add_bench(hybrid_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/hybrid_bench.cc
  LIBRARIES gravity_monitor_objects adaptive_window_objects imu_model_objects hybrid_filter_objects
    plugin_entry fusegraph_test_support)
