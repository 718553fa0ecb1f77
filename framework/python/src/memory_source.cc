// memory_source: csv_source's semantics over a Table in memory, with its parameters: the rows of
// the table for TableSource (fusegraph/io/table_source.hpp), which does the rest.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fusegraph/io/table_source.hpp"
#include "memory_nodes.hpp"

namespace fusegraph::python {
namespace {

class MemorySource final : public TableSource {
 public:
  void configure(const Params& p, Ports& ports) override;
  double progress() const override {
    return table_ && table_->rows() > 0
               ? static_cast<double>(next_) / static_cast<double>(table_->rows())
               : -1.0;
  }

 private:
  void rewind(const std::vector<TableColumnRef>& columns) override;
  bool next_row(Row& row) override;
  std::int64_t place() const override;

  std::shared_ptr<const Table> table_;
  std::vector<const std::vector<double>*> columns_;  // what Row::cells holds, in its order
  std::vector<double> cells_;                        // the current row of columns_
  std::size_t next_ = 0;                             // the row next_row() gives
};

void MemorySource::configure(const Params& p, Ports& ports) {
  const std::string token = p.text("table", "", "the in-memory table (set by the binding)");
  p.text("path", "", "the file csv_source would read (not read: the data is in memory)");
  TableSourceParams t =
      parse_table_source(p, name(), "sample rate of data without a time column (replaces 'time')");
  p.text("delimiter", ",", "cell separator (not used in memory)", {",", ";", "\t", "|"});
  p.boolean("skip_bad_rows", false, "not used in memory: there are no malformed rows");
  if (p.describing()) return;
  table_ = MemoryStore::instance().table(token);
  if (!table_) p.fail("table", "no in-memory table '" + token + "'");
  configure_table(std::move(t), {name(), "row", "sort the data by time, or set max_skipped_share"},
                  ports);
}

void MemorySource::rewind(const std::vector<TableColumnRef>& columns) {
  columns_.clear();
  for (const TableColumnRef& c : columns) {
    const auto it = std::find(table_->names.begin(), table_->names.end(), c.name);
    if (it == table_->names.end()) throw missing_column(c, "the data", table_->names);
    columns_.push_back(&table_->columns[static_cast<std::size_t>(it - table_->names.begin())]);
  }
  cells_.assign(columns_.size(), 0.0);
  next_ = 0;
}

bool MemorySource::next_row(Row& row) {
  if (next_ >= table_->rows()) return false;
  for (std::size_t i = 0; i < columns_.size(); ++i) cells_[i] = (*columns_[i])[next_];
  row.cells = cells_;
  ++next_;
  return true;
}

std::int64_t MemorySource::place() const { return static_cast<std::int64_t>(next_) - 1; }

}  // namespace

Node* new_memory_source() { return new MemorySource(); }
void delete_memory_source(Node* n) { delete n; }

MemoryStore& MemoryStore::instance() {
  static MemoryStore store;
  return store;
}

std::string MemoryStore::add_table(std::shared_ptr<const Table> table) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string token = "table" + std::to_string(next_++);
  tables_.emplace_back(token, std::move(table));
  return token;
}

std::string MemoryStore::add_capture(std::shared_ptr<Capture> capture) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string token = "capture" + std::to_string(next_++);
  captures_.emplace_back(token, std::move(capture));
  return token;
}

std::shared_ptr<const Table> MemoryStore::table(const std::string& token) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [t, table] : tables_) {
    if (t == token) return table;
  }
  return nullptr;
}

std::shared_ptr<Capture> MemoryStore::capture(const std::string& token) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [t, capture] : captures_) {
    if (t == token) return capture;
  }
  return nullptr;
}

void MemoryStore::release(const std::string& token) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::erase_if(tables_, [&](const auto& e) { return e.first == token; });
  std::erase_if(captures_, [&](const auto& e) { return e.first == token; });
}

}  // namespace fusegraph::python
