# Simulator and evaluation throughput (helper "sim").
fusegraph_add_bench(sim_bench SOURCES sim_bench.cc LIBRARIES simulate evaluate)
