# The seed's claims C2–C5, C7, C8 (ALGORITHM §8.2) on simulated data: `fusegraph simulate`'s
# scenarios, the pipelines of configs/experiments run by `fusegraph compare`, scored by the
# evaluation library. C1 is sim_claims_test (sim.cmake), C9 tests/plugins/hybrid_stability_test.
fusegraph_add_test(sim_claims_more_test
  SOURCES sim_claims_more_test.cc sim_claims_sweep_test.cc
  LIBRARIES simulate evaluate)
foreach(_t fusegraph fusegraph_csv_source fusegraph_csv_sink fusegraph_gravity_monitor
        fusegraph_adaptive_window fusegraph_hybrid_filter)
  if(TARGET ${_t})
    add_dependencies(sim_claims_more_test ${_t})
  endif()
endforeach()
