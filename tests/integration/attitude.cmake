# configs/orientation{,_offline}.yaml on the dev BROAD trials through the CLI (plugins/attitude).
fusegraph_add_test(attitude_broad_test SOURCES attitude_broad_test.cc
  LIBRARIES evaluate fusegraph_test_support)
add_dependencies(attitude_broad_test fusegraph fusegraph_attitude fusegraph_gravity_monitor
  fusegraph_csv_source fusegraph_csv_sink)
