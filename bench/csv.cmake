# CSV reader/writer throughput (helper "csv").
fusegraph_add_bench(csv_bench SOURCES csv_bench.cc)
