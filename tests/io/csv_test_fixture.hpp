// Shared fixture of the CsvReader / CsvWriter tests: a fresh temporary folder per test.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fusegraph/io/csv.hpp"
#include "fusegraph_test_support.hpp"

namespace fusegraph::csv_test {

namespace fs = std::filesystem;

class CsvTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name, const std::string& content) const {
    return tmp_.write(name, content);
  }
  static std::string slurp(const std::string& p) { return test_support::read_file(p); }
  /// The message of the CsvError thrown by f, or "" if none.
  template <typename F>
  static std::string error_of(F&& f) {
    try {
      f();
    } catch (const CsvError& e) {
      return e.what();
    }
    return "";
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    return names;
  }

  test_support::TempDir tmp_{"fusegraph_csv"};  // a fresh folder per test
  fs::path dir_ = tmp_.root();
};

inline std::vector<std::vector<double>> read_all(CsvReader& r) {
  std::vector<std::vector<double>> rows;
  while (r.next()) rows.emplace_back(r.values().begin(), r.values().end());
  return rows;
}

inline long resident_kib() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

}  // namespace fusegraph::csv_test
