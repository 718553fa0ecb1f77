# CsvReader / CsvWriter (framework/include/fusegraph/csv.hpp). Owner: helper "csv".
fusegraph_add_test(test_csv SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_csv.cc
  ${CMAKE_CURRENT_LIST_DIR}/test_csv_writer.cc LIBRARIES ZLIB::ZLIB fusegraph_test_support)
# Read-ahead / write-behind threads and the ISA-L inflater (private header csv_input.hpp).
# Owner: helper "io".
fusegraph_add_test(test_csv_threads SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_csv_threads.cc
  LIBRARIES ZLIB::ZLIB fusegraph_test_support)
target_include_directories(test_csv_threads PRIVATE ${PROJECT_SOURCE_DIR}/framework/src)
