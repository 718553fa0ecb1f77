fusegraph_add_plugin(basic SOURCES basic_nodes.cc)
