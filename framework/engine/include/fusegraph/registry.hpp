// Node types and the plugin loader.
//
// The registry knows every node type it has loaded, from plugin modules found on the search path
// or from plugins linked statically into the executable. Search order (DESIGN "Plugins"):
//   1. the config's `plugin_path` (relative to the config file),
//   2. the folders in $FUSEGRAPH_PLUGIN_PATH (':'-separated),
//   3. `<folder of libfusegraph>/fusegraph/plugins` — the build tree (which mirrors the install
//      layout) or the installed prefix, whichever this libfusegraph is in,
//   4. the configured install prefix's plugin folder.
// A type found in an earlier folder wins. Every module is checked before any of its code runs:
// ABI version, framework version, sizes of the types that cross the boundary, Eigen version and
// EIGEN_MAX_ALIGN_BYTES (a mismatch there silently corrupts fixed-size Eigen members).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fusegraph/export.hpp"
#include "fusegraph/plugin.hpp"

namespace fusegraph {

/// A plugin could not be loaded: missing file, missing symbol, or a version mismatch.
class FUSEGRAPH_API PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~PluginError() override;
};

/// An open shared library (dlopen handle); closed when the last node made by it is gone.
class Library;

/// Destroys a node through the library that created it, and keeps that library open until then.
struct NodeDeleter {
  void (*destroy)(Node*) = nullptr;
  std::shared_ptr<Library> library;
  void operator()(Node* n) const {
    if (n) destroy(n);
  }
};
using NodePtr = std::unique_ptr<Node, NodeDeleter>;

struct NodeTypeInfo {
  std::string type;
  std::string description;
  std::string origin;  // library path, or "<static>"
  NodeEntry entry;
  std::shared_ptr<Library> library;
};

class FUSEGRAPH_API Registry {
 public:
  Registry();
  ~Registry();
  Registry(Registry&&) noexcept;
  Registry& operator=(Registry&&) noexcept;

  /// The full search path for a config whose `plugin_path` is `config_dirs` (already resolved).
  static std::vector<std::string> search_path(const std::vector<std::string>& config_dirs);

  /// Loads one plugin module. Throws PluginError naming the file and what is wrong.
  void load_library(const std::string& path);
  /// Registers the node types of plugins linked into this executable.
  void add_static(const PluginManifest* manifest, const std::string& origin = "<static>");
  /// Loads every plugin module (`fusegraph_*.so`) in `dirs`, in order. A module that fails its
  /// checks is skipped and remembered (see failures()); a missing folder is ignored.
  void scan(const std::vector<std::string>& dirs);

  const NodeTypeInfo* find(std::string_view type) const;
  std::vector<const NodeTypeInfo*> types() const;
  /// A new node of `type`, or throws PluginError ("unknown node type ...", listing failures).
  NodePtr create(std::string_view type) const;
  /// Modules that scan() could not load, with the reason.
  const std::vector<std::string>& failures() const { return failures_; }

  /// Checks a manifest against this framework; empty if compatible, else the reason.
  static std::string incompatibility(const PluginManifest& m);

 private:
  void add(const PluginManifest* m, const std::string& origin, const std::shared_ptr<Library>& lib);
  std::vector<std::unique_ptr<NodeTypeInfo>> types_;
  std::vector<std::string> failures_;
  std::vector<std::string> loaded_paths_;
};

}  // namespace fusegraph
