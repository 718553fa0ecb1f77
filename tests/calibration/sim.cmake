# The simulator's calibration session through the Ceres calibration (helper "sim").
if(TARGET calibration AND TARGET simulate)
  fusegraph_add_test(sim_calibration_test SOURCES sim_calibration_test.cc
    LIBRARIES simulate calibration)
endif()
