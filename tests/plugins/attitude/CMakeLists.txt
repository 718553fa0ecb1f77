# The attitude plugin (plugins/attitude): attitude_filter, attitude_smoother and their parts
# (issue 10 "Tests"). attitude_reference.hpp is a second, plain implementation of the filter;
# attitude_sim.hpp simulated walks with truth; attitude_graph.hpp the nodes through a graph.
fusegraph_add_test(attitude_components_test
  SOURCES attitude_error_covariance_test.cc attitude_lowpass_test.cc attitude_acquisition_test.cc
  LIBRARIES attitude_objects plugin_entry simulate)
fusegraph_add_test(attitude_reference_test
  SOURCES attitude_filter_reference_test.cc attitude_smoother_reference_test.cc
  LIBRARIES attitude_objects plugin_entry simulate)
fusegraph_add_test(attitude_properties_test
  SOURCES attitude_rotation_bias_test.cc attitude_bias_at_rest_test.cc attitude_walk_test.cc
  LIBRARIES attitude_objects plugin_entry simulate)
fusegraph_add_test(attitude_robustness_test
  SOURCES attitude_bad_samples_test.cc attitude_bad_stamps_test.cc
  LIBRARIES attitude_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support simulate)
fusegraph_add_test(attitude_nodes_test
  SOURCES attitude_node_params_test.cc attitude_nodes_graph_test.cc
  LIBRARIES attitude_objects csv_source_objects csv_sink_objects plugin_entry
    fusegraph_test_support simulate)
