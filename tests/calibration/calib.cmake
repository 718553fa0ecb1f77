# Calibration library (calibration/): synthetic recovery, real data (../shared/data), bad input.
if(TARGET calibration)
  fusegraph_add_test(calib_synthetic_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_synthetic_test.cc
    LIBRARIES calibration)
  fusegraph_add_test(calib_imucal_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_imucal_test.cc
    LIBRARIES calibration)
  fusegraph_add_test(calib_job_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_job_test.cc
    LIBRARIES calibration fusegraph_test_support)
endif()
