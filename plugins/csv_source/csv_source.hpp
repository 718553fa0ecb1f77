// csv_source: samples from a CSV or .csv.gz file, one row per sample (DESIGN "Data in and out").
//
//   imu:
//     type: csv_source
//     params:
//       path: data/walk.csv                 # required; relative to the config file; - for stdin
//       time: t                             # time column (default "t"), or instead:
//       # rate: 200                         #   sample rate (Hz) of a file without time column
//       time_scale: 1.0                     # seconds per unit of the time column (0.001: ms)
//       delimiter: ","                      # cell separator: "," ";" "\t" or "|"
//       skip_bad_rows: false                # skip and count malformed rows instead of failing
//       start: 10.0                         # optional: first time delivered (s)
//       stop: 70.0                          # optional: the run ends after this time (s)
//       outputs:                            # required: one output port per entry
//         gyro:  {type: vector3, columns: [gx, gy, gz], scale: 0.0174533}   # deg/s → rad/s
//         accel: {type: vector3, columns: [ax, ay, az]}
//         temp:  {type: scalar,  columns: [temp]}
//
// Ports: one output per `outputs` entry, of the named port type (scalar, vector3, imu, vector<5>,
// ...; `columns` lists exactly dim(type) column names). value = scale ⊙ cells, with `scale` one
// number or one per column (default 1). The stamp is the row's time (s). A type whose components
// have no names (vector<n>) takes the column names as its component names.
//
// Invariants and bad data:
//   - Delivered timestamps strictly increase. A row whose time is missing, repeated or earlier
//     than the previous row's is skipped and counted (report), never integrated over.
//   - A missing cell (empty, NaN) or a non-finite one (inf) makes that output valid = false for
//     the row (counted per output); the row's other outputs are still delivered.
//   - A malformed row (text in a used column, wrong cell count) stops the run with
//     "file:line: column 'ax': ..." unless `skip_bad_rows`, when it is skipped and counted.
//   - A column missing from the header is reported at start with the config line of `columns`.
//
// As the graph's clock (its first source) every advance() delivers the next row. As a secondary
// source it is stepped: at tick time T it delivers the latest not yet delivered row with time
// ≤ T (older ones are dropped and counted), and valid = false when there is none.
//
// Memory does not grow with the file length: rows are streamed through a fixed buffer.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fusegraph/io/csv.hpp"
#include "fusegraph/io/table_source.hpp"

namespace fusegraph::csv {

/// The rows of a CSV file for TableSource, which does the rest (fusegraph/io/table_source.hpp).
class CsvSource final : public TableSource {
 public:
  void configure(const Params& p, Ports& ports) override;
  double progress() const override;

 private:
  void rewind(const std::vector<TableColumnRef>& columns) override;
  bool next_row(Row& row) override;
  std::int64_t place() const override;
  std::string malformed_reason() const override;

  // Parameters.
  std::string path_;  // "-": standard input
  Location path_where_;
  char delimiter_ = ',';
  bool skip_bad_rows_ = false;

  // Run state.
  std::unique_ptr<CsvReader> reader_;
  bool read_stdin_ = false;  // standard input was opened once: it cannot be read again
};

}  // namespace fusegraph::csv
