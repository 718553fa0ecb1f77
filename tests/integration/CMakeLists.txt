# Each *.cmake file here adds the tests of one part (fusegraph_add_test, tests/CMakeLists.txt).
file(GLOB _fragments ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _fragments)
foreach(_f ${_fragments})
  include(${_f})
endforeach()
