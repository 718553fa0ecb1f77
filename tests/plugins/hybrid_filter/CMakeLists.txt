# The seed's hybrid filter: its estimator classes and plugins gravity_monitor, adaptive_window,
# imu_model and hybrid_filter (ALGORITHM §2, §4.2, §5, §7.3, §9).
fusegraph_add_test(hybrid_estimators_test
  SOURCES hybrid_estimators_test.cc hybrid_drift_angle_filter_test.cc
  LIBRARIES gravity_monitor_objects hybrid_filter_objects plugin_entry)
# T1's Monte Carlo over the (λ_d, λ_f) grid is a statistical test (label statistical).
fusegraph_add_test(hybrid_stability_test STATISTICAL_TESTS "Stability.T1*"
  SOURCES hybrid_stability_test.cc
  LIBRARIES hybrid_filter_objects plugin_entry)
fusegraph_add_test(hybrid_scenario_test SOURCES hybrid_scenario_test.cc
  LIBRARIES gravity_monitor_objects hybrid_filter_objects plugin_entry fusegraph_test_support)
fusegraph_add_test(hybrid_plugins_test SOURCES hybrid_plugins_test.cc hybrid_imu_model_test.cc
  LIBRARIES gravity_monitor_objects adaptive_window_objects imu_model_objects
    hybrid_filter_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support)
fusegraph_add_test(hybrid_reference_test SOURCES hybrid_reference_test.cc
  LIBRARIES gravity_monitor_objects hybrid_filter_objects plugin_entry fusegraph_test_support)
# Time from the stamps in gravity_monitor, adaptive_window and hybrid_filter (issue 10).
fusegraph_add_test(hybrid_time_test SOURCES hybrid_time_test.cc
  LIBRARIES gravity_monitor_objects adaptive_window_objects hybrid_filter_objects
    csv_source_objects csv_sink_objects plugin_entry fusegraph_test_support)
# configs/hybrid_robust.yaml on simulated walks sampled at other rates, with jitter, drops and a
# long gap; BROAD with 30 % of the rows dropped (issue 10).
fusegraph_add_test(hybrid_time_sim_test STATISTICAL_TESTS "BroadDropped.*"
  SOURCES hybrid_time_sim_test.cc
  LIBRARIES gravity_monitor_objects hybrid_filter_objects csv_source_objects csv_sink_objects
    plugin_entry fusegraph_test_support)
