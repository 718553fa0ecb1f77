fusegraph_add_plugin(csv_sink SOURCES csv_sink.cc LIBRARIES fusegraph::io)
