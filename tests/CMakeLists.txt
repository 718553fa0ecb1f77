include(GoogleTest)

# fusegraph_add_test(<name> SOURCES <src>... [LIBRARIES <lib>...])
# A GoogleTest executable registered with ctest; knows where the repository and ../shared/data are.
function(fusegraph_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE engine math GTest::gtest GTest::gtest_main ${ARG_LIBRARIES})
  target_compile_options(${name} PRIVATE ${FUSEGRAPH_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    FUSEGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FUSEGRAPH_BINARY_DIR="${PROJECT_BINARY_DIR}"
    FUSEGRAPH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  # Tests under tests/integration drive the CLI or the install; the others are unit tests, which
  # CI runs a second time under the sanitizers.
  get_filename_component(_dir ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  if(_dir STREQUAL "integration")
    set(_label integration)
  else()
    set(_label unit)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${_label})
endfunction()

foreach(_dir framework plugins calibration integration)
  if(_dir STREQUAL "calibration" AND NOT TARGET calibration)
    continue()  # FUSEGRAPH_BUILD_CALIBRATION=OFF
  endif()
  if(_dir STREQUAL "integration" AND NOT FUSEGRAPH_BUILD_INTEGRATION_TESTS)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
