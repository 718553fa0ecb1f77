// Linked into every plugin module (and into executables that link plugins statically): this
// library's own list of node types and the exported manifest function (DESIGN "Plugins").
// Plugins are built with hidden visibility, so each module has its own list.
#include <cstring>
#include <vector>

#include "fusegraph/plugin.hpp"

namespace fusegraph::detail {
namespace {
std::vector<NodeEntry>& entries() {
  static std::vector<NodeEntry> list;
  return list;
}

bool same(const BuildInfo& a, const BuildInfo& b) {
  return a.abi_version == b.abi_version &&
         std::strcmp(a.framework_version, b.framework_version) == 0 &&
         a.sizeof_node == b.sizeof_node && a.alignof_node == b.alignof_node &&
         a.sizeof_ports == b.sizeof_ports && a.sizeof_params == b.sizeof_params &&
         a.sizeof_port_value == b.sizeof_port_value && a.sizeof_string == b.sizeof_string &&
         a.eigen_world == b.eigen_world && a.eigen_major == b.eigen_major &&
         a.eigen_minor == b.eigen_minor && a.eigen_max_align_bytes == b.eigen_max_align_bytes;
}

// Starts as this file's build; the first registering file compiled differently replaces it, so
// the loader sees (and rejects) the mismatch.
PluginManifest& manifest() {
  static PluginManifest m{FUSEGRAPH_BUILD_INFO, 0, nullptr};
  return m;
}
}  // namespace

Registrar::Registrar(const char* type, const char* description, Node* (*create)(),
                     void (*destroy)(Node*), const BuildInfo& build) {
  entries().push_back({type, description, create, destroy});
  static const BuildInfo here = FUSEGRAPH_BUILD_INFO;
  if (!same(build, here) && same(manifest().build, here)) manifest().build = build;
}

const PluginManifest* local_manifest() {
  PluginManifest& manifest = detail::manifest();
  manifest.entry_count = static_cast<std::uint32_t>(entries().size());
  manifest.entries = entries().data();
  return &manifest;
}
}  // namespace fusegraph::detail

extern "C" __attribute__((visibility("default"))) const fusegraph::PluginManifest*
fusegraph_plugin_manifest() {
  return fusegraph::detail::local_manifest();
}
