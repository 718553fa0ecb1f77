# The simulator (framework/simulate, ALGORITHM §8.1), in process: physical consistency of the
# motion, the sensor error model, its files and the shipped scenarios.
fusegraph_add_test(sim_test SOURCES sim_physics_test.cc sim_errors_test.cc sim_files_test.cc
  LIBRARIES fusegraph_sim_test_support)
# Fault injection (faults.hpp, issue 13 item 3): what each fault does to the written samples.
fusegraph_add_test(sim_faults_test SOURCES sim_faults_test.cc LIBRARIES fusegraph_sim_test_support)
# Each fault against each shipped orientation pipeline (configs/orientation.yaml, hybrid_robust,
# hybrid, standard_kf, ekf) through a Graph: finite outputs, SPD covariance, recovery within 5 s
# (issue 13 item 3); prints the recovery table of docs/RESULTS.md.
if(TARGET extended_kalman_filter_objects)
  fusegraph_add_test(fault_recovery_test SOURCES fault_recovery_test.cc
    LIBRARIES simulate evaluate attitude_objects gravity_monitor_objects adaptive_window_objects
      imu_model_objects hybrid_filter_objects extended_kalman_filter_objects csv_source_objects
      csv_sink_objects plugin_entry fusegraph_test_support fusegraph_sim_test_support)
endif()
