# Framework core: params, graph builder and scheduler, plugin loader.
fusegraph_add_test(test_params SOURCES test_params.cc)
fusegraph_add_test(test_graph SOURCES test_graph.cc test_nodes.cc
  LIBRARIES basic_objects plugin_entry fusegraph_test_support)

# Deliberately mismatched plugins for the loader tests.
add_library(test_plugin_wrong_abi MODULE plugins/test_plugins.cc)
target_compile_definitions(test_plugin_wrong_abi PRIVATE FUSEGRAPH_TEST_WRONG_ABI)
add_library(test_plugin_no_manifest MODULE plugins/test_plugins.cc)
target_compile_definitions(test_plugin_no_manifest PRIVATE FUSEGRAPH_TEST_NO_MANIFEST)
add_library(test_plugin_eigen_mismatch MODULE plugins/test_plugins.cc)
target_compile_definitions(test_plugin_eigen_mismatch PRIVATE EIGEN_MAX_ALIGN_BYTES=64)
target_link_libraries(test_plugin_eigen_mismatch PRIVATE plugin_entry)
foreach(_p test_plugin_wrong_abi test_plugin_no_manifest test_plugin_eigen_mismatch)
  target_link_libraries(${_p} PRIVATE engine)
  set_target_properties(${_p} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test_plugins)
endforeach()
fusegraph_add_test(test_loader SOURCES test_loader.cc)
add_dependencies(test_loader test_plugin_wrong_abi test_plugin_no_manifest
  test_plugin_eigen_mismatch fusegraph_basic)
target_compile_definitions(test_loader PRIVATE
  TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins"
  BASIC_PLUGIN="$<TARGET_FILE:fusegraph_basic>")
