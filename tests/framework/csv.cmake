# CsvReader / CsvWriter (framework/io/include/fusegraph/io/csv.hpp). Owner: helper "csv".
fusegraph_add_test(test_csv SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_csv.cc
  ${CMAKE_CURRENT_LIST_DIR}/test_csv_writer.cc LIBRARIES io ZLIB::ZLIB fusegraph_test_support)
# Read-ahead / write-behind threads and the ISA-L inflater (fusegraph/io/byte_source.hpp).
# Owner: helper "io".
fusegraph_add_test(test_csv_threads SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_csv_threads.cc
  LIBRARIES io ZLIB::ZLIB fusegraph_test_support)
