# kalman_filter (2- and 5-state) and extended_kalman_filter (both models): ns/sample (helper "math").
if(TARGET extended_kalman_filter_objects AND TARGET kalman_filter_objects)
  fusegraph_add_bench(kalman_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/kalman_bench.cc
    LIBRARIES kalman_filter_objects extended_kalman_filter_objects plugin_entry
      fusegraph_test_support)
endif()
