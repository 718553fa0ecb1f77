# kalman_filter (plugins/kalman_filter) against a textbook KF and closed forms (ALGORITHM §4.1).
fusegraph_add_test(kalman_filter_node_test SOURCES kalman_filter_node_test.cc
  LIBRARIES kalman_filter_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support)
