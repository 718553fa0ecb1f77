// The parameters of a table source: a node that delivers one row of a table per sample, each
// output port from named columns (csv_source, plugins/csv_source; and the Python package's
// in-memory source, framework/python, which must accept exactly the same parameters).
//
//   time: t              # time column (default "t"), or instead
//   rate: 200            #   the sample rate (Hz) of a table without a time column
//   time_scale: 1.0      # seconds per unit of the time column
//   max_skipped_share: 0.01
//   start: 10.0          # optional: first time delivered (s)
//   stop: 70.0           # optional: the run ends after this time (s)
//   outputs:             # one output port per entry
//     gyro:  {type: vector3, columns: [gx, gy, gz], scale: 0.0174533}
//
// Invariants of what parse_table_source() returns (outside describing()): every output's type
// has dim > 0 and is not `any`, columns.size() == dim, scale.size() == dim; a type whose
// components have no names (vector<n>) takes the column names as its component names; at least
// one output; rate and a time column are not both given; stop ≥ start.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/io/export.hpp"
#include "fusegraph/params.hpp"
#include "fusegraph/port.hpp"

namespace fusegraph {

/// One output port of a table source: value = scale ⊙ the row's cells of `columns`.
struct TableColumns {
  std::string name;
  PortType type;
  std::vector<std::string> columns;
  Eigen::VectorXd scale;
  Location columns_where;   // the config line of `columns`, for "column not found" errors
  std::string columns_key;  // nodes.<node>.params.outputs.<name>.columns
};

struct TableSourceParams {
  std::string time_column = "t";
  Location time_where;
  std::optional<double> rate;  // Hz; replaces the time column
  double time_scale = 1.0;     // s per unit of the time column
  double max_skipped_share = 0.01;
  std::optional<double> start, stop;  // s
  std::vector<TableColumns> outputs;  // in the config's order
};

/// Reads (and, when p.describing(), declares) the parameters above of node `node`; a bad value
/// is a ConfigError at its line. `rate_doc` describes `rate` for the source's kind of table.
FUSEGRAPH_IO_API TableSourceParams parse_table_source(const Params& p, const std::string& node,
                                                      const char* rate_doc);

}  // namespace fusegraph
