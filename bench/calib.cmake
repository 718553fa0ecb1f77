# Calibration: one hour of 200 Hz data, and batch throughput (logs/s) on 1 and 2 workers.
if(TARGET calibration)
  fusegraph_add_bench(calib_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/calib_bench.cc
    LIBRARIES calibration)
endif()
