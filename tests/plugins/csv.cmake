# csv_source / csv_sink pipelines (plugins/csv_source, plugins/csv_sink). Owner: helper "csv".
fusegraph_add_test(test_csv_nodes SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_csv_nodes.cc
  ${CMAKE_CURRENT_LIST_DIR}/test_csv_nodes_data.cc
  LIBRARIES csv_source_objects csv_sink_objects plugin_entry ZLIB::ZLIB fusegraph_test_support)
