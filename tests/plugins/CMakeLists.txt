# One folder per plugin (plugins/<name>), the plugins linked statically through <name>_objects.
# filter_test_util.hpp, shared by the filter plugins' tests, is in this folder.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(csv_nodes)
add_subdirectory(hybrid_filter)
add_subdirectory(kalman_filter)
add_subdirectory(extended_kalman_filter)
add_subdirectory(attitude)

# Time from the stamps in extended_kalman_filter and kalman_filter's continuous form (issue 10):
# both filter plugins together, so it lives beside their folders.
if(TARGET extended_kalman_filter_objects)
  fusegraph_add_test(filter_time_test SOURCES filter_time_test.cc
    LIBRARIES extended_kalman_filter_objects kalman_filter_objects csv_source_objects
      csv_sink_objects plugin_entry fusegraph_test_support)
endif()
