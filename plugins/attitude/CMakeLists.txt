fusegraph_add_plugin(attitude SOURCES attitude_filter.cc attitude_smoother.cc attitude_params.cc
  attitude_filter_node.cc attitude_smoother_node.cc)
