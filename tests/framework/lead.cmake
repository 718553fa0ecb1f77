# OutputPort::connected() (the graph marks the outputs that some input reads).
fusegraph_add_test(test_output_ports SOURCES test_output_ports.cc LIBRARIES plugin_entry fusegraph_test_support)
