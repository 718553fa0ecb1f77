# The engine (framework/engine): strict params, graph builder and scheduler, output-port wiring,
# the plugin loader. Plugins are linked statically (basic + the test nodes) except in the loader
# test, which opens real and deliberately broken modules.
fusegraph_add_test(params_test SOURCES params_test.cc)
# The YAML reader against hostile documents: self-aliases, alias bombs, deep nesting, big maps.
fusegraph_add_test(yaml_tree_test SOURCES yaml_tree_test.cc)
fusegraph_add_test(graph_test SOURCES graph_test.cc graph_test_nodes.cc
  LIBRARIES basic_objects plugin_entry fusegraph_test_support)
fusegraph_add_test(output_ports_test SOURCES output_ports_test.cc
  LIBRARIES plugin_entry fusegraph_test_support)

# Deliberately mismatched plugins for the loader test.
add_library(test_plugin_wrong_abi MODULE loader_test_plugins.cc)
target_compile_definitions(test_plugin_wrong_abi PRIVATE FUSEGRAPH_TEST_WRONG_ABI)
add_library(test_plugin_no_manifest MODULE loader_test_plugins.cc)
target_compile_definitions(test_plugin_no_manifest PRIVATE FUSEGRAPH_TEST_NO_MANIFEST)
add_library(test_plugin_eigen_mismatch MODULE loader_test_plugins.cc)
target_compile_definitions(test_plugin_eigen_mismatch PRIVATE EIGEN_MAX_ALIGN_BYTES=64)
target_link_libraries(test_plugin_eigen_mismatch PRIVATE plugin_entry)
foreach(_p test_plugin_wrong_abi test_plugin_no_manifest test_plugin_eigen_mismatch)
  target_link_libraries(${_p} PRIVATE engine)
  set_target_properties(${_p} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test_plugins)
endforeach()
fusegraph_add_test(loader_test SOURCES loader_test.cc)
add_dependencies(loader_test test_plugin_wrong_abi test_plugin_no_manifest
  test_plugin_eigen_mismatch fusegraph_basic)
target_compile_definitions(loader_test PRIVATE
  TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins"
  BASIC_PLUGIN="$<TARGET_FILE:fusegraph_basic>")

# fusegraph::Pipeline and the `input` node: small graphs (basic), and the orientation pipeline
# against the same graph driven by csv_source and csv_sink; counts allocations per step.
fusegraph_add_test(pipeline_test SOURCES pipeline_test.cc pipeline_orientation_test.cc
  counting_new.cc
  LIBRARIES basic_objects attitude_objects gravity_monitor_objects csv_source_objects
    csv_sink_objects plugin_entry fusegraph_test_support)
