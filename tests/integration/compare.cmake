# `fusegraph compare` through the built CLI (framework/evaluate/cli_compare.cc): tables agree in
# Markdown, CSV and JSON and with `fusegraph evaluate`; a broken pipeline is reported.
if(TARGET compare_cli)
  fusegraph_add_test(compare_cli_test SOURCES compare_cli_test.cc LIBRARIES simulate)
  foreach(_t fusegraph fusegraph_csv_source fusegraph_csv_sink fusegraph_gravity_monitor
          fusegraph_adaptive_window fusegraph_hybrid_filter)
    if(TARGET ${_t})
      add_dependencies(compare_cli_test ${_t})
    endif()
  endforeach()
endif()
