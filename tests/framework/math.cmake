# Shared math headers (rotation.hpp, kalman.hpp, linear_system.hpp): ALGORITHM §1, §2.3, §4.1.
fusegraph_add_test(test_rotation SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_rotation.cc)
fusegraph_add_test(test_kalman SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_kalman.cc)
fusegraph_add_test(test_linear_system SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_linear_system.cc)
