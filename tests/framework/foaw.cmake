# FOAW estimator (framework/include/fusegraph/foaw.hpp), ALGORITHM §4.2. Owner: helper "hybrid".
fusegraph_add_test(foaw_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/foaw_test.cc)
