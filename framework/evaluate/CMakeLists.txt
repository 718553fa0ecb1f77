# Error metrics against ground truth (BROAD metric, Euler errors, QRI detection, NIS consistency),
# compare's runs and results tables (fusegraph/eval/compare.hpp), and `fusegraph evaluate`.
add_library(evaluate STATIC src/metrics.cc src/trial.cc src/compare_run.cc src/compare_report.cc
  src/compare_markdown.cc)
add_library(fusegraph::evaluate ALIAS evaluate)
target_include_directories(evaluate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evaluate PUBLIC engine io math PRIVATE Threads::Threads)
target_compile_options(evaluate PRIVATE ${FUSEGRAPH_WARNINGS})

if(FUSEGRAPH_BUILD_CLI)
  # `fusegraph evaluate`: registers itself with the CLI (fusegraph/cli/subcommand.hpp); an OBJECT
  # library, linked into the executable by framework/cli.
  add_library(evaluate_cli OBJECT cli_evaluate.cc)
  target_link_libraries(evaluate_cli PUBLIC evaluate cli_api)
  target_compile_options(evaluate_cli PRIVATE ${FUSEGRAPH_WARNINGS})

  # `fusegraph compare`: N pipelines × M recordings on a thread pool, one results table
  # (Markdown/CSV/JSON; the library's fusegraph/eval/compare.hpp), figures through
  # scripts/plot_results.py (installed beside the data).
  add_library(compare_cli OBJECT cli_compare.cc)
  target_link_libraries(compare_cli PUBLIC evaluate cli_api Threads::Threads)
  target_compile_definitions(compare_cli PRIVATE FUSEGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(compare_cli PRIVATE ${FUSEGRAPH_WARNINGS})
endif()
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_results.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/fusegraph/scripts)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_tables.py  # imported by plot_results.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/fusegraph/scripts)
