fusegraph_add_plugin(imu_model SOURCES imu_model_node.cc LIBRARIES fusegraph::io)
