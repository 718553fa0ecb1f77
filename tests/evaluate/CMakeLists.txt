# The evaluation library (framework/evaluate): metrics against closed forms, scoring files against
# ground truth (BROAD metric, QRI labels). `fusegraph evaluate` itself: tests/integration.
fusegraph_add_test(eval_test SOURCES eval_metrics_test.cc eval_trial_test.cc
  LIBRARIES evaluate fusegraph_test_support)
