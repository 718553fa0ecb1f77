# CsvReader / CsvWriter (framework/include/fusegraph/csv.hpp). Owner: helper "csv".
fusegraph_add_test(test_csv SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_csv.cc
  ${CMAKE_CURRENT_LIST_DIR}/test_csv_writer.cc LIBRARIES ZLIB::ZLIB)
