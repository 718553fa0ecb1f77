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
//
// class TableSource (below) is such a node's row loop, written once for every kind of table.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "fusegraph/config_tree.hpp"
#include "fusegraph/io/export.hpp"
#include "fusegraph/node.hpp"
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

/// A column a table source reads, and where the config names it (for "not found" errors).
struct TableColumnRef {
  std::string name;
  Location where;
  std::string key;   // nodes.<node>.params.time, or an output's columns_key
  std::string hint;  // ends the "not found" message
};

/// How a table source's messages name it and its rows.
struct TableSourceText {
  std::string source;  // what a "rows skipped" error begins with: a path, the node name
  std::string place;   // the word before a row's place: "line" (of a file), "row"
  std::string advice;  // ends that error: how to fix the data
};

/// The row loop of a table source: the time filter, the outputs and the counters, for a derived
/// class that only configures its own parameters and gives the rows of its table.
///
/// What a derived class provides:
///   configure()         its parameters and parse_table_source(), then (unless p.describing())
///                       configure_table(), which declares the outputs.
///   rewind(columns)     (on every reset) be before the first data row again, reading `columns`:
///                       the time column first unless `rate` is given, then each output's
///                       columns in order; a column may be listed twice. A column the table lacks
///                       is a ConfigError: throw missing_column().
///   next_row(row)       the next data row, false after the last. row.cells[i] is the cell of
///                       columns[i], NaN where the table has none (never 0) and valid until the
///                       next call. row.malformed counts the rows the table skipped as malformed
///                       so far (0 after rewind; update it on every call, also the one that
///                       returns false); they count as rows: with `rate`, a row's time is its
///                       position among the data rows, malformed ones included.
///   place()             the number messages give the row next_row() gave last: its line in a
///                       file ("line 12"), its index ("row 10"); asked only for a skipped row.
///   malformed_reason()  why the first malformed row was bad (only when there were some).
///   progress()          (Source) as for any source.
///
/// What TableSource guarantees: delivered timestamps strictly increase; a row whose time is
/// missing (NaN), infinite or not after the previous usable row's is skipped and counted, never
/// delivered; rows before `start` are passed over, the first row after `stop` ends the run;
/// each output is scale ⊙ its cells, and valid = false (counted) for a row with a non-finite
/// cell among them; at the end of the data the run fails if more than max_skipped_share of the
/// rows were skipped. As the clock, advance() delivers the next row; stepped as a secondary
/// source it delivers the latest row with time ≤ the tick's (older ones dropped and counted) or
/// valid = false. Per row: one virtual call (next_row) and no allocation.
class FUSEGRAPH_IO_API TableSource : public Source {
 public:
  ~TableSource() override;
  bool advance(double* time) final;
  std::int64_t dropped_by_last_advance() const final { return dropped_; }
  void step(const Tick& tick) final;
  void reset() final;
  void report(Report& r) const final;

 protected:
  struct Row {
    std::span<const double> cells;
    std::int64_t malformed = 0;
  };

  /// Takes the parsed parameters and declares one output port per entry of t.outputs.
  void configure_table(TableSourceParams&& t, TableSourceText text, Ports& ports);
  /// The error for column c missing from `table` ("the data"), whose columns are `names`.
  static ConfigError missing_column(const TableColumnRef& c, const std::string& table,
                                    const std::vector<std::string>& names);

  virtual void rewind(const std::vector<TableColumnRef>& columns) = 0;
  virtual bool next_row(Row& row) = 0;
  virtual std::int64_t place() const = 0;
  virtual std::string malformed_reason() const { return {}; }

 private:
  struct Output : TableColumns {
    explicit Output(TableColumns&& c) : TableColumns(std::move(c)) {}
    OutputPort<Eigen::Dynamic> port;
    std::size_t first_cell = 0;  // of its columns in Row::cells
    std::int64_t invalid = 0;
  };

  /// Reads rows until one with a usable time (into row_, row_time_); false at the end or after
  /// `stop`.
  bool read_row();
  std::int64_t skipped() const;
  /// At the end of the data: throws if more than max_skipped_share of the rows were skipped.
  void check_skipped_share() const;
  /// Sets every output from `cells` (in the order of columns_) at time t.
  void publish(std::span<const double> cells, double t);

  // Parameters.
  std::optional<double> rate_;
  double time_scale_ = 1.0;
  double max_skipped_share_ = 0.01;
  std::optional<double> start_time_, stop_time_;
  TableSourceText text_;
  std::vector<TableColumnRef> columns_;
  std::vector<std::unique_ptr<Output>> outputs_;  // handles must not move once declared

  // Run state.
  Row row_;
  std::int64_t rows_read_ = 0;  // next_row() calls that gave a row
  double row_time_ = 0.0;
  double last_time_ = 0.0;
  bool have_last_ = false;
  bool clock_ = false;
  bool primed_ = false;   // secondary: the first row was read ahead
  bool pending_ = false;  // secondary: a row read ahead waits in pending_row_
  std::vector<double> pending_row_, deliver_row_;
  double pending_time_ = 0.0;

  // Counters (report); the first of each kind skipped by its place().
  std::int64_t delivered_ = 0;
  std::int64_t non_increasing_ = 0, first_non_increasing_ = 0;
  std::int64_t missing_time_ = 0, first_missing_time_ = 0;    // NaN or empty stamp
  std::int64_t infinite_time_ = 0, first_infinite_time_ = 0;  // ±inf stamp
  std::int64_t malformed_ = 0;
  std::int64_t before_start_ = 0;
  std::int64_t dropped_ = 0;  // lost before the row read last (Tick::dropped)
  std::int64_t superseded_ = 0;
};

}  // namespace fusegraph
