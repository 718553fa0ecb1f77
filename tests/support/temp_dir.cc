// TempDir: a fresh folder per test, removed with its contents afterwards.
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "fusegraph_test_support.hpp"

namespace fusegraph::test_support {

TempDir::TempDir(const std::string& prefix) {
  static std::atomic<unsigned> counter{0};
  dir_ = std::filesystem::temp_directory_path() /
         (prefix + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

TempDir::~TempDir() {
  std::error_code ignored;  // a destructor must not throw
  std::filesystem::remove_all(dir_, ignored);
}

std::string TempDir::path(const std::string& name) const { return (dir_ / name).string(); }

std::string TempDir::write(const std::string& name, const std::string& content) const {
  std::string p = path(name);
  std::ofstream out(p, std::ios::binary);
  out << content;
  if (!out.flush()) throw std::runtime_error("cannot write " + p);
  return p;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace fusegraph::test_support
