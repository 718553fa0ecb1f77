// Blocks of rows for CsvReader: line splitting and cell conversion (see csv_blocks.hpp).
#include "csv_blocks.hpp"

#include <algorithm>
#include <cstring>

#include "csv_cell.hpp"
#include "fusegraph/io/csv.hpp"

namespace fusegraph::csv_detail {
namespace {

constexpr std::size_t kMaxQuotedCell = 40;  // longest cell text quoted in an error message

std::string shortened(const char* b, const char* e) {
  std::string text(b, e);
  if (text.size() > kMaxQuotedCell) text = text.substr(0, kMaxQuotedCell) + "...";
  return text;
}

bool blank(const char* b, const char* e) {
  for (; b < e; ++b) {
    if (!is_blank(*b)) return false;
  }
  return true;
}

/// Converts one row into values[0, sel.width); on failure fills `fault` (but for its row).
RowError parse_row(const char* b, const char* e, const Selection& sel, double* values,
                   RowFault* fault) {
  int col = 0;
  const char* p = b;
  for (;;) {
    const char *cb, *ce, *after;
    if (!split_cell(p, e, sel.delimiter, &cb, &ce, &after)) {
      fault->column = col < sel.columns ? col : -1;
      fault->cell = shortened(p, e);
      return RowError::kBadQuote;
    }
    if (col < sel.columns) {
      const int slot = sel.slot_of_column[static_cast<std::size_t>(col)];
      bool out_of_range = false;
      if (slot >= 0 && !parse_cell(cb, ce, &values[slot], &out_of_range)) {
        fault->column = col;
        fault->cell = shortened(cb, ce);
        return out_of_range ? RowError::kOutOfRange : RowError::kNotANumber;
      }
    }
    ++col;
    if (after == e) break;
    p = after + 1;
  }
  if (col != sel.columns) {
    fault->column = col;  // the number of cells found
    return RowError::kCellCount;
  }
  for (const auto& [from, to] : sel.repeated_slots) values[to] = values[from];
  return RowError::kNone;
}

}  // namespace

BlockFiller::BlockFiller(std::string path, std::unique_ptr<io::ByteSource> source,
                         std::size_t capacity)
    : path_(std::move(path)),
      source_(std::move(source)),
      capacity_(capacity),
      carry_(std::make_unique<char[]>(capacity)) {}

void BlockFiller::fill(Block& b) {
  b.begin.clear();
  b.end.clear();
  b.line.clear();
  b.faults.clear();
  b.last = false;
  b.error = nullptr;
  b.text_offset = carry_offset_;
  std::memcpy(b.text.get(), carry_.get(), carry_size_);
  b.size = carry_size_;
  carry_size_ = 0;
  std::string error;  // reading failed after the bytes got
  if (!end_) {
    const std::size_t want = capacity_ - b.size;
    const std::size_t got = source_->read(b.text.get() + b.size, want, &error);
    b.size += got;
    end_ = got < want || !error.empty();
  }
  b.file_position = source_->position();
  const char* const text = b.text.get();
  const auto add_line = [&](const char* s, const char* e) {
    ++lines_;
    if (e > s && e[-1] == '\r') --e;
    if (blank(s, e)) return;
    b.begin.push_back(static_cast<std::uint32_t>(s - text));
    b.end.push_back(static_cast<std::uint32_t>(e - text));
    b.line.push_back(lines_);
  };
  const char* s = text;
  const char* const stop = text + b.size;
  while (const char* nl = find_char(s, stop, '\n')) {
    add_line(s, nl);
    s = nl + 1;
  }
  const std::size_t rest = static_cast<std::size_t>(stop - s);
  if (!error.empty()) {  // the rows read are delivered, then the error; a partial line is lost
    b.error = std::make_exception_ptr(CsvError(path_, lines_ + 1, "", "read error: " + error));
    b.last = true;
  } else if (end_) {
    if (rest > 0) add_line(s, stop);  // the last line need not end with a line break
    b.last = true;
  } else if (rest == capacity_) {
    b.error = std::make_exception_ptr(
        CsvError(path_, lines_ + 1, "",
                 "line longer than the read buffer (" + std::to_string(capacity_) + " bytes)"));
    b.last = true;
  } else {
    std::memcpy(carry_.get(), s, rest);
    carry_size_ = rest;
    carry_offset_ = b.text_offset + (s - text);
  }
}

void parse_rows(Block& b, const Selection& sel, std::size_t from) {
  const std::size_t rows = b.rows();
  b.values.resize(rows * sel.width);
  b.faults.erase(std::find_if(b.faults.begin(), b.faults.end(),
                              [&](const RowFault& f) { return f.row >= from; }),
                 b.faults.end());
  const char* const text = b.text.get();
  RowFault fault;
  for (std::size_t i = from; i < rows; ++i) {
    const RowError what =
        parse_row(text + b.begin[i], text + b.end[i], sel, &b.values[i * sel.width], &fault);
    if (what != RowError::kNone) {
      fault.row = i;
      fault.what = what;
      b.faults.push_back(std::move(fault));
      fault = RowFault{};
    }
  }
}

}  // namespace fusegraph::csv_detail
