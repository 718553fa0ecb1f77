# pykalman_robot oracle through the `fusegraph run` CLI (helper "math"; plugins/kalman_filter).
if(TARGET fusegraph AND TARGET fusegraph_kalman_filter)
  fusegraph_add_test(test_kalman_oracle SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_kalman_oracle.cc)
  target_compile_definitions(test_kalman_oracle PRIVATE FUSEGRAPH_CLI="$<TARGET_FILE:fusegraph>"
    FUSEGRAPH_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:fusegraph_kalman_filter>")
  add_dependencies(test_kalman_oracle fusegraph fusegraph_kalman_filter fusegraph_csv_source
    fusegraph_csv_sink)
endif()
