// Linked into every plugin module (and into executables that link plugins statically): this
// library's own list of node types and the exported manifest function (DESIGN "Plugins").
// Plugins are built with hidden visibility, so each module has its own list.
#include <vector>

#include "fusegraph/plugin.hpp"

namespace fusegraph::detail {
namespace {
std::vector<NodeEntry>& entries() {
  static std::vector<NodeEntry> list;
  return list;
}
}  // namespace

Registrar::Registrar(const char* type, const char* description, Node* (*create)(),
                     void (*destroy)(Node*)) {
  entries().push_back({type, description, create, destroy});
}

const PluginManifest* local_manifest() {
  static PluginManifest manifest{FUSEGRAPH_MANIFEST_CHECKS, 0, nullptr};
  manifest.entry_count = static_cast<std::uint32_t>(entries().size());
  manifest.entries = entries().data();
  return &manifest;
}
}  // namespace fusegraph::detail

extern "C" __attribute__((visibility("default"))) const fusegraph::PluginManifest*
fusegraph_plugin_manifest() {
  return fusegraph::detail::local_manifest();
}
