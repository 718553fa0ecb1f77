# Filter plugins of helper "math": kalman_filter, extended_kalman_filter (ALGORITHM §4.1, §6).
fusegraph_add_test(test_kalman_filter_node
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_kalman_filter_node.cc
  LIBRARIES kalman_filter_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support)
if(TARGET extended_kalman_filter_objects)
  fusegraph_add_test(test_extended_kalman_filter_node
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_extended_kalman_filter_node.cc
    LIBRARIES extended_kalman_filter_objects csv_source_objects csv_sink_objects plugin_entry
      fusegraph_test_support)
endif()
# Time from the stamps in extended_kalman_filter and kalman_filter's continuous form (issue 10).
if(TARGET extended_kalman_filter_objects)
  fusegraph_add_test(filter_time_test
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/filter_time_test.cc
    LIBRARIES extended_kalman_filter_objects kalman_filter_objects csv_source_objects
      csv_sink_objects plugin_entry fusegraph_test_support)
endif()
