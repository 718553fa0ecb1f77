// The files this process is reading through CsvReader, by identity (device and inode, so that
// every spelling of a path and every link to the file is the same file). CsvWriter refuses to
// replace one of them: `out.path` equal to `imu.path` would otherwise rename the output over the
// recording being read (issue 13 item 9; inputs are never modified).
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace fusegraph::io {

class OpenInputs {
 public:
  using Id = std::pair<std::uint64_t, std::uint64_t>;  // st_dev, st_ino

  /// The identity of an existing file, or {0, 0}.
  static Id identify(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return {0, 0};
    return {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
  }
  static OpenInputs& instance() {
    static OpenInputs inputs;
    return inputs;
  }
  void add(Id id) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++count_[id];
  }
  void remove(Id id) {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto it = count_.find(id);
    if (it != count_.end() && --it->second == 0) count_.erase(it);
  }
  bool contains(Id id) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return count_.count(id) > 0;
  }

 private:
  std::mutex mutex_;
  std::map<Id, int> count_;
};

/// Registers a file as being read for as long as it lives.
class OpenInput {
 public:
  OpenInput() = default;
  explicit OpenInput(const std::string& path) : id_(OpenInputs::identify(path)) {
    if (id_ != OpenInputs::Id{0, 0}) OpenInputs::instance().add(id_);
  }
  ~OpenInput() {
    if (id_ != OpenInputs::Id{0, 0}) OpenInputs::instance().remove(id_);
  }
  OpenInput(const OpenInput&) = delete;
  OpenInput& operator=(const OpenInput&) = delete;

 private:
  OpenInputs::Id id_{0, 0};
};

}  // namespace fusegraph::io
