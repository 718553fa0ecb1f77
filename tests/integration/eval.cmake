# Evaluation metrics and `fusegraph evaluate` (framework/evaluate).
fusegraph_add_test(eval_test
  SOURCES eval_metrics_test.cc eval_trial_test.cc
  LIBRARIES evaluate fusegraph_test_support)
# The CLI test runs the built binary with the csv_source and csv_sink plugins.
foreach(_t fusegraph fusegraph_csv_source fusegraph_csv_sink)
  if(TARGET ${_t})
    add_dependencies(eval_test ${_t})
  endif()
endforeach()
