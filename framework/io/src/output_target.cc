#include "output_target.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <string_view>

#include "fusegraph/io/csv.hpp"
#include "open_inputs.hpp"

namespace fusegraph::io {
namespace {

constexpr int kMaxLinks = 40;  // as the kernel's path walk (ELOOP)

/// The descriptor a name stands for ("-" and /dev/stdout: 1), or -1 if it names none.
int descriptor_named(std::string_view path) {
  if (path == "-" || path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (std::string_view prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (!path.starts_with(prefix)) continue;
    const std::string_view rest = path.substr(prefix.size());
    int fd = -1;
    const auto [end, err] = std::from_chars(rest.data(), rest.data() + rest.size(), fd);
    if (err == std::errc() && end == rest.data() + rest.size() && !rest.empty()) return fd;
  }
  return -1;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw CsvError(path, 0, "", what);
}

OutputTarget stream(const std::string& path, int fd) {
  if (fd < 0) fail(path, std::string("cannot open for writing: ") + std::strerror(errno));
  OutputTarget t;
  t.kind = OutputTarget::Kind::kStream;
  t.path = path;
  t.fd = fd;
  return t;
}

// "<path>.tmp.<pid>[.<k>]" files whose process no longer exists were left by a killed run: they
// are deleted (issue 13 item 9). A live process's temporary is never touched.
void remove_stale_temporaries(const std::string& path) {
  const std::filesystem::path target(path);
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : ".";
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(prefix)) continue;
    const std::string rest = name.substr(prefix.size());
    long pid = 0;
    const auto [end, err] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (err != std::errc() || pid <= 0 || (end != rest.data() + rest.size() && *end != '.')) {
      continue;
    }
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
}

}  // namespace

OutputTarget resolve_output_target(const std::string& path) {
  std::filesystem::path p(path);
  for (int links = 0;; ++links) {
    if (const int n = descriptor_named(p.native()); n >= 0) {
      return stream(path, ::fcntl(n, F_DUPFD_CLOEXEC, 0));
    }
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) break;  // not there yet: created (errors surface there)
    if (S_ISREG(st.st_mode)) break;
    if (S_ISDIR(st.st_mode)) fail(path, "cannot write: is a folder");
    if (!S_ISLNK(st.st_mode)) {  // FIFO, character or block device, socket
      return stream(path, ::open(p.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY));
    }
    if (links == kMaxLinks) fail(path, "cannot write: too many symbolic links (a loop?)");
    std::error_code ec;
    const std::filesystem::path target = std::filesystem::read_symlink(p, ec);
    if (ec) fail(path, "cannot read the symbolic link " + p.string() + ": " + ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  OutputTarget t;
  t.path = p.string();
  return t;
}

Temporary create_temporary_beside(const std::string& file, const std::string& name) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw CsvError(name, 0, "", "cannot write: is a folder");
  }
  if (OpenInputs::instance().contains(OpenInputs::identify(file))) {
    throw CsvError(name, 0, "",
                   "cannot write: this file is being read as an input (the output would replace "
                   "it); choose another output path");
  }
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  if (!parent.empty()) {
    std::filesystem::create_directories(parent, ec);
    if (ec) {
      throw CsvError(name, 0, "", "cannot create folder " + parent.string() + ": " + ec.message());
    }
  }
  remove_stale_temporaries(file);
  const std::string base = file + ".tmp." + std::to_string(::getpid());
  Temporary t;
  for (int k = 0; t.fd < 0; ++k) {
    t.path = k == 0 ? base : base + "." + std::to_string(k);
    t.fd = ::open(t.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (t.fd < 0 && (errno != EEXIST || k > 1000)) {
      const int err = errno;
      throw CsvError(name, 0, "",
                     std::string("cannot create the temporary file: ") + std::strerror(err));
    }
  }
  return t;
}

}  // namespace fusegraph::io
