#include "csv_source.hpp"

#include "fusegraph/plugin.hpp"

namespace fusegraph::csv {

void CsvSource::configure(const Params& p, Ports& ports) {
  path_ = p.path("path", "CSV or .csv.gz file with a header row; - for standard input");
  path_where_ = p.where("path");
  TableSourceParams t = parse_table_source(
      p, name(), "sample rate of a file without a time column (replaces 'time')");
  delimiter_ = p.text("delimiter", ",", "cell separator", {",", ";", "\t", "|"})[0];
  skip_bad_rows_ = p.boolean("skip_bad_rows", false,
                             "skip and count malformed rows instead of stopping the run");
  if (p.describing()) return;
  // A stream is read once, in constant memory: it cannot be sorted here.
  configure_table(std::move(t),
                  {path_, "line",
                   "csv_source streams the file and cannot sort it; if its rows are only out of "
                   "order, sort them by time first (keep the header: head -n 1 F; tail -n +2 F | "
                   "sort -t, -k1,1g), or set max_skipped_share"},
                  ports);
}

void CsvSource::rewind(const std::vector<TableColumnRef>& columns) {
  CsvReadOptions options;
  options.skip_bad_rows = skip_bad_rows_;
  options.delimiter = delimiter_;
  if (path_ == "-" && read_stdin_) {  // a replay (an offline node downstream) or a second run
    throw ConfigError(path_where_, "nodes." + name() + ".params.path",
                      "standard input (-) can be read only once, and this pipeline reads its "
                      "input again (an offline node, such as attitude_smoother, replays it): give "
                      "a file");
  }
  read_stdin_ = path_ == "-";
  reader_ = std::make_unique<CsvReader>(path_, options);
  std::vector<int> selection;
  for (const TableColumnRef& c : columns) {
    if (reader_->find_column(c.name) < 0) {
      throw missing_column(c, "the header of " + path_, reader_->header());
    }
    try {
      selection.push_back(reader_->column(c.name));  // also rejects a name the header has twice
    } catch (const CsvError& e) {
      throw ConfigError(c.where, c.key, e.what());
    }
  }
  reader_->select(std::move(selection));
}

bool CsvSource::next_row(Row& row) {
  const bool more = reader_->next();
  row.malformed = reader_->skipped_rows();
  if (!more) return false;
  row.cells = reader_->values();
  return true;
}

std::int64_t CsvSource::place() const { return reader_->line(); }

std::string CsvSource::malformed_reason() const {
  return reader_ ? reader_->first_skip_reason() : std::string();
}

double CsvSource::progress() const { return reader_ ? reader_->progress() : -1.0; }

FUSEGRAPH_REGISTER_NODE(CsvSource, "csv_source",
                        "samples from a CSV/.csv.gz file: one output port per column group");

}  // namespace fusegraph::csv
