# CSV reader/writer and csv_source/csv_sink pipeline throughput (helper "csv").
fusegraph_add_bench(csv_bench SOURCES csv_bench.cc
  LIBRARIES csv_source_objects csv_sink_objects plugin_entry)
