# Google Benchmark programs: speed is measured here, never asserted by tests.
# fusegraph_add_bench(<name> SOURCES <src>... [LIBRARIES <lib>...])
function(fusegraph_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE engine math benchmark::benchmark ${ARG_LIBRARIES})
  target_compile_options(${name} PRIVATE ${FUSEGRAPH_WARNINGS})
  target_compile_definitions(${name} PRIVATE FUSEGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FUSEGRAPH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endfunction()

file(GLOB _fragments ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _fragments)
foreach(_f ${_fragments})
  include(${_f})
endforeach()
