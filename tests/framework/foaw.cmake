# FOAW estimator (framework/include/fusegraph/foaw.hpp), ALGORITHM §4.2. Owner: helper "hybrid".
fusegraph_add_test(foaw_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/foaw_test.cc)
# FOAW over stamped samples (framework/include/fusegraph/math/foaw_stamped.hpp), issue 10.
fusegraph_add_test(foaw_stamped_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/foaw_stamped_test.cc)
