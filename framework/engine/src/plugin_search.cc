// The plugin search path (see registry.hpp for the order and why).
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

#include "fusegraph/registry.hpp"

namespace fusegraph {
namespace {
// The folder holding this libfusegraph, found from the address of a function inside it.
std::string framework_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&framework_library_dir), &info) == 0 || !info.dli_fname) {
    return {};
  }
  return std::filesystem::path(info.dli_fname).parent_path().string();
}
}  // namespace

std::vector<std::string> Registry::search_path(const std::vector<std::string>& config_dirs) {
  std::vector<std::string> dirs = config_dirs;
  if (const char* env = std::getenv("FUSEGRAPH_PLUGIN_PATH")) {
    std::string s = env;
    size_t start = 0;
    while (start <= s.size()) {
      const size_t end = s.find(':', start);
      const std::string part = s.substr(start, end == std::string::npos ? end : end - start);
      if (!part.empty()) dirs.push_back(part);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  // libfusegraph lives in <prefix>/lib, its plugins in <prefix>/lib/fusegraph/plugins; the build
  // tree uses the same layout.
  if (auto lib = framework_library_dir(); !lib.empty()) {
    dirs.push_back((std::filesystem::path(lib) / "fusegraph" / "plugins").string());
  }
  dirs.push_back(FUSEGRAPH_INSTALL_PLUGIN_DIR);
  return dirs;
}

}  // namespace fusegraph
