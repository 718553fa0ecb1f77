cmake_minimum_required(VERSION 3.20)
project(fusegraph VERSION 0.1.0 LANGUAGES CXX)

option(FUSEGRAPH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FUSEGRAPH_BUILD_INTEGRATION_TESTS "Build the integration and statistical tests (the CLI, the install, the claims; Monte Carlo and many-seed checks); OFF leaves the unit tests" ON)
option(FUSEGRAPH_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FUSEGRAPH_BUILD_CLI "Build the fusegraph executable and the tools' subcommands; OFF leaves the libraries, the plugins and the unit tests (CI's sanitizer build: no unit test runs the executable)" ON)
option(FUSEGRAPH_BUILD_CALIBRATION "Build the Ceres calibration library and subcommand" ON)
option(FUSEGRAPH_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FUSEGRAPH_FUZZ "Also build the libFuzzer harnesses of tests/fuzz (clang; implies FUSEGRAPH_SANITIZE)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
# The build tree mirrors the install layout, so the loader's "next to libfusegraph" rule finds
# the plugins in both (framework/engine/src/plugin_search.cc).
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(FUSEGRAPH_PLUGIN_SUBDIR ${CMAKE_INSTALL_LIBDIR}/fusegraph/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Project code: warnings are errors. (Applied per target so that third-party code is unaffected.)
set(FUSEGRAPH_WARNINGS -Wall -Wextra -Wpedantic -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports a false -Wrestrict inside libstdc++'s `"literal" + std::string` (GCC PR 105329).
  list(APPEND FUSEGRAPH_WARNINGS -Wno-restrict)
endif()
if(FUSEGRAPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FUSEGRAPH_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(FUSEGRAPH_SANITIZE ON CACHE BOOL "" FORCE)
  # Coverage counters in every library and plugin, so that libFuzzer sees the paths its inputs
  # open; only the harnesses link libFuzzer's main (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(FUSEGRAPH_SANITIZE)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # ASan's instrumentation makes GCC 12 report false -Wmaybe-uninitialized inside libstdc++
    # (std::function in <regex>); the Release build keeps the warning as an error.
    list(APPEND FUSEGRAPH_WARNINGS -Wno-maybe-uninitialized)
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(NOT FUSEGRAPH_BUILD_CLI AND FUSEGRAPH_BUILD_TESTS AND FUSEGRAPH_BUILD_INTEGRATION_TESTS)
  message(FATAL_ERROR "FUSEGRAPH_BUILD_INTEGRATION_TESTS runs the fusegraph executable: it needs "
    "FUSEGRAPH_BUILD_CLI=ON (or set FUSEGRAPH_BUILD_INTEGRATION_TESTS=OFF)")
endif()

set(FUSEGRAPH_IN_TREE ON)
include(cmake/FusegraphPlugin.cmake)
include(cmake/FusegraphPython.cmake)  # option FUSEGRAPH_BUILD_PYTHON (framework/python)
if(FUSEGRAPH_BUILD_PYTHON AND NOT FUSEGRAPH_BUILD_CLI)
  message(FATAL_ERROR "the Python package's tests run the fusegraph executable: "
    "FUSEGRAPH_BUILD_PYTHON needs FUSEGRAPH_BUILD_CLI=ON (or set FUSEGRAPH_BUILD_PYTHON=OFF)")
endif()

add_subdirectory(framework)  # engine, math, io, simulate, evaluate, cli (framework/README.md)
if(FUSEGRAPH_BUILD_CALIBRATION)
  add_subdirectory(calibration)  # a tool like simulate and evaluate, kept at the top level
endif()
add_subdirectory(plugins)
if(FUSEGRAPH_BUILD_PYTHON)
  add_subdirectory(framework/python)  # the Python package; needs evaluate and calibration
endif()

# `cmake --build build --target app`: what the main job needs (README command 1, scripts/demo):
# the CLI and every plugin module, without the tests and benchmarks.
add_custom_target(app)
get_property(_fusegraph_plugins GLOBAL PROPERTY FUSEGRAPH_PLUGIN_MODULES)
add_dependencies(app ${_fusegraph_plugins})
if(FUSEGRAPH_BUILD_CLI)
  add_dependencies(app fusegraph fusegraph_docs)
endif()

if(FUSEGRAPH_BUILD_TESTS OR FUSEGRAPH_BUILD_BENCH)
  add_subdirectory(tests/support)  # fusegraph_test_support: scaffolding of tests and bench
endif()
if(FUSEGRAPH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FUSEGRAPH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Package config: find_package(fusegraph) + target_link_libraries(x fusegraph::framework).
include(CMakePackageConfigHelpers)
install(EXPORT fusegraphTargets NAMESPACE fusegraph:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fusegraph)
configure_package_config_file(cmake/fusegraphConfig.cmake.in
  ${PROJECT_BINARY_DIR}/fusegraphConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fusegraph)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fusegraphConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fusegraphConfig.cmake
  ${PROJECT_BINARY_DIR}/fusegraphConfigVersion.cmake cmake/FusegraphPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fusegraph)
