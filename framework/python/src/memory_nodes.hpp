// In-memory stand-ins for csv_source and csv_sink (fusegraph.run(config, data=...)).
//
// The binding parses the config, gives each csv_source the type `memory_source` and each
// csv_sink the type `memory_sink`, and adds a parameter naming a table (source) or a capture
// (sink) registered here. Both accept every parameter of the node they replace (so a config and
// its overrides are checked as for a file run) and keep its semantics: the source's column
// mapping, time column or rate, time_scale, scale, start, stop, max_skipped_share, the skipping
// of missing / repeated / backward stamps, NaN or infinite cells → the output invalid for the row,
// the latest-row rule as a secondary source; the sink's columns (t, <port>.<component>), `every`
// and `precision` (values rounded as the CSV writer prints them), NaN for an invalid input.
// The types exist only in the registry the binding builds for such a run.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fusegraph/plugin.hpp"

namespace fusegraph::python {

/// Columns of doubles, all of one length (NaN = missing).
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
};

/// What a memory_sink captured: its header and rows (row-major).
struct Capture {
  std::vector<std::string> header;
  std::vector<double> values;  // rows × header.size()
  std::size_t rows() const { return header.empty() ? 0 : values.size() / header.size(); }
};

/// Tables and captures by token, for the nodes to find at configure time. A token lives for one
/// run (release() drops what it registered).
class MemoryStore {
 public:
  static MemoryStore& instance();
  std::string add_table(std::shared_ptr<const Table> table);
  std::string add_capture(std::shared_ptr<Capture> capture);
  std::shared_ptr<const Table> table(const std::string& token) const;
  std::shared_ptr<Capture> capture(const std::string& token) const;
  void release(const std::string& token);

 private:
  mutable std::mutex mutex_;
  std::size_t next_ = 0;
  std::vector<std::pair<std::string, std::shared_ptr<const Table>>> tables_;
  std::vector<std::pair<std::string, std::shared_ptr<Capture>>> captures_;
};

/// The manifest of memory_source and memory_sink (Registry::add_static).
const PluginManifest* memory_manifest();

}  // namespace fusegraph::python
