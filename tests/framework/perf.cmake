# fusegraph/math/fast_math.hpp (hot-path atan2, Euler angles, tilt, attitude step). Owner: helper "perf".
fusegraph_add_test(fast_math_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/fast_math_test.cc)
