#include "fusegraph/io/table_source.hpp"

namespace fusegraph {
namespace {

TableColumns parse_output(const Params& o, const std::string& node, const std::string& name) {
  TableColumns c;
  c.name = name;
  const std::string type_name =
      o.required_text("type", "port type (scalar, vector3, euler, quaternion, imu, vector<n>)");
  c.columns = o.texts("columns", {}, "column names, one per component of the type");
  // `scale` is one number (scale: 2) or a list (scale: [1, 1, -1]).
  const char* scale_doc = "factor on the cells: one number, or one per column";
  std::vector<double> scale;
  try {
    scale = o.numbers("scale", {1.0}, scale_doc);
  } catch (const ConfigError&) {
    scale = {o.number("scale", 1.0, scale_doc)};
  }
  if (o.describing()) return c;
  c.type = types::by_name(type_name);
  if (c.type.dim <= 0 || c.type.is_any()) o.fail("type", "unknown port type '" + type_name + "'");
  const int dim = c.type.dim;
  if (static_cast<int>(c.columns.size()) != dim) {
    o.fail("columns", "type '" + c.type.name + "' has " + std::to_string(dim) + " components but " +
                          std::to_string(c.columns.size()) + " columns are given");
  }
  // A type without component names (vector<n>) is labelled with its columns, so that a consumer
  // can check what it is given (imu_model against its calibration's channel names) and a
  // csv_sink downstream writes the same names.
  if (c.type.components.empty() && dim > 1) c.type.components = c.columns;
  if (scale.size() != 1 && static_cast<int>(scale.size()) != dim) {
    o.fail("scale", (dim == 1 ? std::string("expected 1 number")
                              : "expected 1 or " + std::to_string(dim) + " numbers") +
                        ", got " + std::to_string(scale.size()));
  }
  c.scale = scale.size() == 1 ? Eigen::VectorXd::Constant(dim, scale[0])
                              : Eigen::Map<const Eigen::VectorXd>(scale.data(), dim).eval();
  c.columns_where = o.where("columns");
  c.columns_key = "nodes." + node + ".params.outputs." + name + ".columns";
  return c;
}

}  // namespace

TableSourceParams parse_table_source(const Params& p, const std::string& node,
                                     const char* rate_doc) {
  TableSourceParams t;
  t.time_column = p.text("time", "t", "name of the time column");
  t.time_where = p.where(p.has("time") ? "time" : "");
  t.rate = p.optional_number("rate", rate_doc, Check::positive(), "Hz");
  if (t.rate && p.has("time")) p.fail("rate", "give either 'time' (a column) or 'rate', not both");
  t.time_scale = p.number("time_scale", 1.0, "seconds per unit of the time column (0.001 for ms)",
                          Check::positive(), "s");
  t.max_skipped_share = p.number(
      "max_skipped_share", 0.01,
      "the run fails when a larger share of the data rows is skipped (time not increasing, "
      "missing or infinite; malformed rows with skip_bad_rows); 1: never",
      Check::range(0.0, 1.0));
  t.start = p.optional_number("start", "first time delivered (earlier rows are skipped)", {}, "s");
  t.stop = p.optional_number("stop", "the run ends after this time", {}, "s");
  if (t.start && t.stop && *t.stop < *t.start) p.fail("stop", "must not be before 'start'");

  const Params out = p.child("outputs", "one output port per entry: {type, columns, scale}");
  std::vector<std::string> names = out.keys();
  if (out.describing()) names = {"<port>"};
  if (names.empty()) {
    p.fail("outputs",
           "at least one output is needed, e.g. {accel: {type: vector3, columns: "
           "[ax, ay, az]}}");
  }
  for (const std::string& name : names) {
    t.outputs.push_back(parse_output(out.child(name, "an output port"), node, name));
    if (out.describing()) break;
  }
  return t;
}

}  // namespace fusegraph
