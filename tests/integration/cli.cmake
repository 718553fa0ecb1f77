# The fusegraph CLI, run as a user runs it.
fusegraph_add_test(test_cli SOURCES test_cli.cc LIBRARIES fusegraph_test_support)
add_dependencies(test_cli fusegraph fusegraph_basic fusegraph_csv_source fusegraph_csv_sink)
target_compile_definitions(test_cli PRIVATE FUSEGRAPH_CLI="$<TARGET_FILE:fusegraph>")
