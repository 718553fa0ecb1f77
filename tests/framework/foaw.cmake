# FOAW estimator (framework/math/include/fusegraph/math/foaw.hpp), ALGORITHM §4.2. Owner: helper "hybrid".
fusegraph_add_test(foaw_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/foaw_test.cc)
