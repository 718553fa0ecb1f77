# End to end: the built `fusegraph` CLI run as a user runs it, the installed package, the
# pykalman oracle and the seed's claims on simulated data. All labelled `integration`.

# The CLI loads the plugin modules of the build tree (cmake/FusegraphPlugin.cmake lists them).
get_property(_cli_plugins GLOBAL PROPERTY FUSEGRAPH_PLUGIN_MODULES)

# Exit codes, one-line errors naming file and line, --set, plugins listing, graph --dot, atomic
# output after a failed run.
fusegraph_add_test(cli_test INTEGRATION SOURCES cli_test.cc LIBRARIES fusegraph_test_support)
target_compile_definitions(cli_test PRIVATE FUSEGRAPH_CLI="$<TARGET_FILE:fusegraph>")

# The global -q / -v, an example per command, the generated man page and bash completion.
fusegraph_add_test(cli_conventions_test INTEGRATION SOURCES cli_conventions_test.cc
  LIBRARIES fusegraph_test_support)
target_compile_definitions(cli_conventions_test PRIVATE FUSEGRAPH_CLI="$<TARGET_FILE:fusegraph>"
  FUSEGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FUSEGRAPH_MAN_PAGE="${PROJECT_BINARY_DIR}/share/man/man1/fusegraph.1"
  FUSEGRAPH_COMPLETION="${PROJECT_BINARY_DIR}/share/bash-completion/completions/fusegraph")
add_dependencies(cli_conventions_test fusegraph_docs)

# `fusegraph evaluate`: a pipeline per recording, the table, the report file.
fusegraph_add_test(evaluate_cli_test INTEGRATION SOURCES evaluate_cli_test.cc
  LIBRARIES io fusegraph_test_support)

# `fusegraph compare`: tables agree in Markdown, CSV and JSON and with `fusegraph evaluate`; a
# broken pipeline is reported (framework/evaluate/cli_compare.cc).
fusegraph_add_test(compare_cli_test INTEGRATION SOURCES compare_cli_test.cc
  LIBRARIES fusegraph_sim_test_support)
# The compare report (issue 14 item 3): ranking, group means, 6D columns, --set PIPELINE:, plots.
fusegraph_add_test(compare_report_test INTEGRATION SOURCES compare_report_test.cc
  LIBRARIES fusegraph_sim_test_support)

# The pykalman_robot oracle through `fusegraph run` (plugins/kalman_filter).
fusegraph_add_test(kalman_oracle_test INTEGRATION SOURCES kalman_oracle_test.cc)
target_compile_definitions(kalman_oracle_test PRIVATE FUSEGRAPH_CLI="$<TARGET_FILE:fusegraph>"
  FUSEGRAPH_TEST_PLUGIN_DIR="$<TARGET_FILE_DIR:fusegraph_kalman_filter>")

# The seed's claims (ALGORITHM §8.2) on simulated data: C1 through `fusegraph simulate` and
# `fusegraph evaluate`; C2–C5, C7, C8 through `fusegraph compare` on the scenarios of
# configs/scenarios with the pipelines of configs/experiments. (C9: tests/plugins/hybrid_filter/
# hybrid_stability_test.cc.)
fusegraph_add_test(sim_claims_test INTEGRATION SOURCES sim_claims_test.cc
  LIBRARIES fusegraph_sim_test_support)
fusegraph_add_test(sim_claims_more_test INTEGRATION
  SOURCES sim_claims_more_test.cc sim_claims_sweep_test.cc
  LIBRARIES evaluate fusegraph_sim_test_support)

# configs/orientation{,_offline}.yaml on the dev BROAD trials through the CLI (plugins/attitude).
fusegraph_add_test(attitude_broad_test INTEGRATION SOURCES attitude_broad_test.cc
  LIBRARIES evaluate fusegraph_test_support)

foreach(_t attitude_broad_test cli_test cli_conventions_test evaluate_cli_test compare_cli_test
        compare_report_test kalman_oracle_test sim_claims_test
        sim_claims_more_test)
  add_dependencies(${_t} fusegraph ${_cli_plugins})
endforeach()

# An out-of-tree plugin against the installed package (examples/custom_plugin).
add_test(NAME install_and_custom_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_custom_plugin.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(install_and_custom_plugin PROPERTIES TIMEOUT 600 LABELS integration)
# A program that embeds the orientation pipeline (examples/embed), against the installed package:
# it writes what `fusegraph run configs/orientation.yaml` writes on the same CSV.
add_test(NAME embed_example
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/embed_example.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR})
set_tests_properties(embed_example PROPERTIES TIMEOUT 600 LABELS integration)

# Every config under configs/ runs as shipped, from another working directory (issue 14 item 2).
add_test(NAME shipped_configs
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shipped_configs.sh $<TARGET_FILE:fusegraph>
          ${PROJECT_SOURCE_DIR})
set_tests_properties(shipped_configs PROPERTIES TIMEOUT 300 LABELS integration)
