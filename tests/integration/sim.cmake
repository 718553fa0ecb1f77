# Simulator tests (framework/simulate, ALGORITHM §8.1).
fusegraph_add_test(sim_test
  SOURCES sim_physics_test.cc sim_errors_test.cc sim_files_test.cc
  LIBRARIES simulate)
