fusegraph_add_plugin(gravity_monitor SOURCES gravity_monitor.cc gravity_monitor_node.cc
  LIBRARIES fusegraph::io)
