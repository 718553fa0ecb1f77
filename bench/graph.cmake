fusegraph_add_bench(bench_graph SOURCES graph_bench.cc LIBRARIES basic_objects plugin_entry
  fusegraph_test_support)
