# The framework's layers, each its own target; framework/README.md states what may depend on what.
add_subdirectory(engine)    # libfusegraph: fusegraph::framework (alias fusegraph::engine)
add_subdirectory(math)      # header-only: fusegraph::math, fusegraph::math_autodiff
add_subdirectory(io)        # libfusegraph_io: fusegraph::io
add_subdirectory(simulate)  # tool library and `fusegraph simulate`
add_subdirectory(evaluate)  # tool library and `fusegraph evaluate`, `fusegraph compare`
if(FUSEGRAPH_BUILD_CLI)
  add_subdirectory(cli)  # the subcommand API and the one `fusegraph` executable
endif()
