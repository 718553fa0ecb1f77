# One folder per plugin (plugins/<name>), the plugins linked statically through <name>_objects.
# filter_test_util.hpp, shared by the filter plugins' tests, is in this folder.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})
add_subdirectory(csv_nodes)
add_subdirectory(hybrid_filter)
add_subdirectory(kalman_filter)
add_subdirectory(extended_kalman_filter)
