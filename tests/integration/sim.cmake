# Simulator tests (framework/simulate, ALGORITHM §8.1).
fusegraph_add_test(sim_test
  SOURCES sim_physics_test.cc sim_errors_test.cc sim_files_test.cc
  LIBRARIES simulate)
# The seed's claim C1 on simulated data, through the CLI and the estimator plugins.
fusegraph_add_test(sim_claims_test SOURCES sim_claims_test.cc LIBRARIES simulate)
foreach(_t fusegraph fusegraph_csv_source fusegraph_csv_sink fusegraph_gravity_monitor
        fusegraph_adaptive_window fusegraph_hybrid_filter)
  if(TARGET ${_t})
    add_dependencies(sim_claims_test ${_t})
  endif()
endforeach()
