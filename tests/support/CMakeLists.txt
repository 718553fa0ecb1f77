# Shared scaffolding of the tests and the benchmarks (fusegraph_test_support.hpp): the static
# registry and graph options, temporary folders, run-report lookup, the seed's hybrid pipeline
# YAML. No GoogleTest or Benchmark dependency, so bench/ can use it without the tests.
add_library(fusegraph_test_support STATIC graph_support.cc temp_dir.cc)
target_include_directories(fusegraph_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusegraph_test_support PUBLIC engine plugin_entry)
target_compile_options(fusegraph_test_support PRIVATE ${FUSEGRAPH_WARNINGS})
