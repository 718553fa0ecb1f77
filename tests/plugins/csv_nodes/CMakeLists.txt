# csv_source and csv_sink (plugins/csv_source, plugins/csv_sink), which every pipeline here needs
# both of: values, invalid cells, timestamps, decimation, atomic output, gzip, a real BROAD log.
fusegraph_add_test(csv_nodes_test SOURCES csv_nodes_test.cc csv_nodes_data_test.cc
  LIBRARIES csv_source_objects csv_sink_objects plugin_entry ZLIB::ZLIB fusegraph_test_support)
