# Fuzz harnesses (tests/fuzz/README.md). Each harness is built twice:
#   fuzz_<name>_replay  always, with any compiler: replays the harness's seed corpus and every
#                       saved crash once (ctest, label `unit`, so the sanitizer build runs it too)
#   fuzz_<name>         with -DFUSEGRAPH_FUZZ=ON (clang): the libFuzzer executable that .ci/run
#                       runs for a bounded time (scripts/fuzz)
add_library(fusegraph_fuzz_support STATIC fuzz_support.cc)
target_include_directories(fusegraph_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fusegraph_fuzz_support PUBLIC fusegraph_test_support ZLIB::ZLIB)
target_compile_options(fusegraph_fuzz_support PRIVATE ${FUSEGRAPH_WARNINGS})

# fusegraph_add_fuzzer(<name> SOURCES <src>... [LIBRARIES <lib>...] [SEEDS <dir>...])
# Seeds: tests/fuzz/corpus/<name>, tests/fuzz/crashes/<name> and the SEEDS folders.
function(fusegraph_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;SEEDS" ${ARGN})
  set(_seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name}
             ${ARG_SEEDS})
  set(_targets fuzz_${name}_replay)
  add_executable(fuzz_${name}_replay ${ARG_SOURCES} replay_main.cc)
  if(FUSEGRAPH_FUZZ)
    add_executable(fuzz_${name} ${ARG_SOURCES})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND _targets fuzz_${name})
  endif()
  foreach(t IN LISTS _targets)
    target_link_libraries(${t} PRIVATE fusegraph_fuzz_support ${ARG_LIBRARIES})
    target_compile_options(${t} PRIVATE ${FUSEGRAPH_WARNINGS})
    target_compile_definitions(${t} PRIVATE FUSEGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  add_test(NAME fuzz_${name}_replay COMMAND fuzz_${name}_replay ${_seeds})
  set_tests_properties(fuzz_${name}_replay PROPERTIES LABELS unit TIMEOUT 300)
  # The seed folders, one per line, for scripts/fuzz.
  string(REPLACE ";" "\n" _lines "${_seeds}")
  file(WRITE ${PROJECT_BINARY_DIR}/fuzz/${name}.seeds "${_lines}\n")
endfunction()

fusegraph_add_fuzzer(graph SOURCES graph_fuzzer.cc SEEDS ${PROJECT_SOURCE_DIR}/configs)
fusegraph_add_fuzzer(overrides SOURCES overrides_fuzzer.cc)
fusegraph_add_fuzzer(csv SOURCES csv_fuzzer.cc LIBRARIES io)
if(FUSEGRAPH_BUILD_CALIBRATION)
  fusegraph_add_fuzzer(calibration SOURCES calibration_fuzzer.cc
                       LIBRARIES fusegraph_calib_test_support)
endif()
