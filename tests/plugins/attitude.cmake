# Attitude plugin: attitude_filter, attitude_smoother and their parts (issue 10 "Tests").
fusegraph_add_test(attitude_components_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/attitude_components_test.cc
  LIBRARIES attitude_objects plugin_entry simulate)
fusegraph_add_test(attitude_reference_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/attitude_reference_test.cc
  LIBRARIES attitude_objects plugin_entry simulate)
fusegraph_add_test(attitude_properties_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/attitude_properties_test.cc
  LIBRARIES attitude_objects plugin_entry simulate)
fusegraph_add_test(attitude_robustness_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/attitude_robustness_test.cc
  LIBRARIES attitude_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support simulate)
fusegraph_add_test(attitude_nodes_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/attitude_nodes_test.cc
  LIBRARIES attitude_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support simulate)
