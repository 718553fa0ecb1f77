# extended_kalman_filter (plugins/extended_kalman_filter): both models' Jacobians, convergence,
# the graph node end to end (ALGORITHM §6).
if(TARGET extended_kalman_filter_objects)
  fusegraph_add_test(extended_kalman_filter_node_test SOURCES extended_kalman_filter_node_test.cc
    LIBRARIES extended_kalman_filter_objects csv_source_objects csv_sink_objects plugin_entry
      fusegraph_test_support)
endif()
