# The simulator (framework/simulate, ALGORITHM §8.1), in process: physical consistency of the
# motion, the sensor error model, its files and the shipped scenarios.
fusegraph_add_test(sim_test SOURCES sim_physics_test.cc sim_errors_test.cc sim_files_test.cc
  LIBRARIES fusegraph_sim_test_support)
# Fault injection (faults.hpp, issue 13 item 3): what each fault does to the written samples.
fusegraph_add_test(sim_faults_test SOURCES sim_faults_test.cc LIBRARIES fusegraph_sim_test_support)
