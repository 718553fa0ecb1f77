// `fusegraph plugins [TYPE]`: every node type, or one type's ports and parameters.
#include <cstdio>

#include "commands.hpp"
#include "fusegraph/pipeline.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph::cli {
namespace {

void print_type(const Registry& registry, const NodeTypeInfo& info) {
  NodePtr node = registry.create(info.type);
  Params params = Params::describe();
  Ports ports;
  node->configure(params, ports);
  std::printf("%s — %s\n  from %s\n", info.type.c_str(), info.description.c_str(),
              info.origin.c_str());
  auto list = [](const char* title, const std::vector<Ports::Declared>& ps) {
    std::printf("%s\n", title);
    if (ps.empty()) std::printf("    (none)\n");
    for (const auto& p : ps) {
      std::printf("    %-14s %-16s %s%s\n", p.name.c_str(), p.type.name.c_str(),
                  p.description.c_str(), p.optional ? " (optional)" : "");
    }
  };
  list("  inputs (with default parameters):", ports.inputs());
  list("  outputs:", ports.outputs());
  std::printf("  parameters:\n");
  if (params.docs().empty()) std::printf("    (none)\n");
  for (const auto& d : params.docs()) {
    std::string def = d.required ? "required" : "default " + d.default_value;
    if (!d.unit.empty()) def += " " + d.unit;
    std::printf("    %-18s %-10s %-22s %s\n", d.key.c_str(), d.type.c_str(), def.c_str(),
                d.description.c_str());
  }
}

}  // namespace

void add_plugins_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("plugins", "list node types, or one type's ports and parameters");
  auto type = std::make_shared<std::string>();
  auto paths = std::make_shared<std::vector<std::string>>();
  cmd->add_option("type", *type, "a node type to describe");
  cmd->add_option("--plugin-path", *paths, "extra plugin folders, searched first");
  cmd->callback([=, &status] {
    Registry registry;
    Pipeline::add_builtin_types(registry);  // `input`, the host's source (fusegraph/pipeline.hpp)
    registry.scan(Registry::search_path(*paths));
    for (const auto& f : registry.failures()) std::fprintf(stderr, "warning: %s\n", f.c_str());
    if (!type->empty()) {
      const NodeTypeInfo* info = registry.find(*type);
      if (!info) registry.create(*type);  // throws the "unknown node type" message
      print_type(registry, *info);
    } else {
      for (const auto* info : registry.types()) {
        std::printf("%-24s %s\n", info->type.c_str(), info->description.c_str());
      }
    }
    status = 0;
  });
}

}  // namespace fusegraph::cli
