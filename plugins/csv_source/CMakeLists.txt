fusegraph_add_plugin(csv_source SOURCES csv_source.cc LIBRARIES fusegraph::io)
