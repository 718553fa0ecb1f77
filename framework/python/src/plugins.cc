// fusegraph.plugins(): every node type with its ports and parameters, as `fusegraph plugins TYPE`
// shows them.
#include "binding.hpp"
#include "fusegraph/pipeline.hpp"
#include "fusegraph/registry.hpp"

namespace fusegraph::python {
namespace {

struct TypeDoc {
  std::string type, description, origin;
  std::vector<Ports::Declared> inputs, outputs;
  std::vector<ParamDoc> params;
};

py::list ports_list(const std::vector<Ports::Declared>& ports) {
  py::list out;
  for (const auto& p : ports) {
    py::dict d;
    d["name"] = p.name;
    d["type"] = p.type.name;
    d["dim"] = p.type.dim;
    d["doc"] = p.description;
    d["optional"] = p.optional;
    out.append(d);
  }
  return out;
}

py::list plugins(const std::vector<std::string>& plugin_path) {
  std::vector<TypeDoc> docs;
  std::vector<std::string> failures;
  {
    py::gil_scoped_release release;
    Registry registry;
    Pipeline::add_builtin_types(registry);  // as `fusegraph plugins` lists them
    registry.scan(Registry::search_path(plugin_path));
    failures = registry.failures();
    for (const auto* info : registry.types()) {
      NodePtr node = registry.create(info->type);
      Params params = Params::describe();
      Ports ports;
      node->configure(params, ports);
      docs.push_back({info->type, info->description, info->origin, ports.inputs(), ports.outputs(),
                      params.docs()});
    }
  }
  if (!failures.empty()) {
    const py::object warn = py::module_::import("warnings").attr("warn");
    for (const auto& f : failures) warn(f);
  }
  py::list out;
  for (const auto& t : docs) {
    py::list params;
    for (const auto& p : t.params) {
      py::dict d;
      d["name"] = p.key;
      d["type"] = p.type;
      d["default"] = p.required ? py::object(py::none()) : py::object(py::str(p.default_value));
      d["required"] = p.required;
      d["unit"] = p.unit;
      d["doc"] = p.description;
      params.append(d);
    }
    py::dict d;
    d["type"] = t.type;
    d["description"] = t.description;
    d["origin"] = t.origin;
    d["inputs"] = ports_list(t.inputs);
    d["outputs"] = ports_list(t.outputs);
    d["parameters"] = params;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_plugins(py::module_& m) {
  m.def("plugins", &plugins, py::arg("plugin_path") = std::vector<std::string>{},
        "Every node type found on the plugin search path, with its ports and parameters.");
}

}  // namespace fusegraph::python
