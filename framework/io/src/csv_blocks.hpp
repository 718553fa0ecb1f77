// Blocks of rows for CsvReader (framework/io/src/csv_reader.cc); private to the framework.
//
// CsvReader reads ahead in blocks: a Block holds the text of complete lines (at most the read
// buffer's size), where each non-blank line starts and ends, and, once parsed, the selected
// values of every row and the rows that were malformed. BlockFiller fills a block from the
// ByteSource (carrying a partial last line over to the next block), parse_rows() converts it;
// both run on the read-ahead thread. Errors are recorded, never thrown across threads: a bad row
// is a RowFault the consumer turns into the same CsvError, in order, that a one-thread reader
// would throw; a read error is stored as an exception after the block's rows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "csv_cell.hpp"
#include "fusegraph/io/byte_source.hpp"

namespace fusegraph::csv_detail {

enum class RowError : std::uint8_t { kNone, kNotANumber, kOutOfRange, kCellCount, kBadQuote };

/// A malformed row: what is wrong and where.
struct RowFault {
  std::size_t row = 0;  // index in its block
  RowError what = RowError::kNone;
  int column = -1;   // header index of the bad cell; for kCellCount the number of cells found
  std::string cell;  // the bad cell's text (shortened), for the message
};

/// Which columns are converted and where their values go.
struct Selection {
  int columns = 0;  // cells per row (the header's)
  char delimiter = ',';
  std::vector<int> slot_of_column;                  // first slot of each column, or -1
  std::vector<std::pair<int, int>> repeated_slots;  // (from, to): a column selected twice
  std::size_t width = 0;                            // values per row
};

struct Block {
  explicit Block(std::size_t capacity) : text(std::make_unique<char[]>(capacity)) {}
  std::unique_ptr<char[]> text;
  std::size_t size = 0;                   // bytes of text
  std::vector<std::uint32_t> begin, end;  // each row's text, line end removed
  std::vector<std::int64_t> line;         // each row's 1-based line number
  std::vector<double> values;             // rows × width, after parse_rows()
  std::vector<RowFault> faults;           // malformed rows, by row
  std::int64_t text_offset = 0;           // uncompressed file offset of text[0]
  std::int64_t file_position = 0;         // file bytes consumed when the block was read
  bool last = false;                      // nothing follows (end of the file, or `error`)
  std::exception_ptr error;               // reading failed after these rows

  std::size_t rows() const { return line.size(); }
};

/// Splits the file into blocks of complete lines. Not thread-safe; one thread at a time.
class BlockFiller {
 public:
  BlockFiller(std::string path, std::unique_ptr<io::ByteSource> source, std::size_t capacity);
  /// Refills `b` with the next lines: text, begin/end/line of each non-blank line, positions,
  /// and `last`/`error` at the end. Parsed values are left to parse_rows().
  void fill(Block& b);
  bool compressed() const { return source_->compressed(); }
  std::size_t capacity() const { return capacity_; }

 private:
  std::string path_;
  std::unique_ptr<io::ByteSource> source_;
  std::size_t capacity_;
  std::unique_ptr<char[]> carry_;  // a partial line left over from the previous block
  std::size_t carry_size_ = 0;
  std::int64_t carry_offset_ = 0;  // its uncompressed file offset
  std::int64_t lines_ = 0;         // lines split off so far
  bool end_ = false;               // the source is exhausted
};

/// Converts rows [from, rows()) of `b` with `sel`, recording malformed ones in b.faults.
void parse_rows(Block& b, const Selection& sel, std::size_t from);

/// Splits off the cell starting at p in [p, e): its content [*cb, *ce) (quotes removed) and the
/// position after it (the delimiter, or e). False for a malformed quoted cell.
inline bool split_cell(const char* p, const char* e, char delimiter, const char** cb,
                       const char** ce, const char** after) {
  const char* s = p;
  while (s < e && is_blank(*s)) ++s;
  if (s < e && *s == '"') {
    const char* q = s + 1;
    for (;;) {
      const char* quote = find_char(q, e, '"');
      if (quote == nullptr) return false;
      if (quote + 1 < e && quote[1] == '"') {
        q = quote + 2;
        continue;
      }
      *cb = s + 1;
      *ce = quote;
      const char* t = quote + 1;
      while (t < e && is_blank(*t)) ++t;
      if (t < e && *t != delimiter) return false;
      *after = t;
      return true;
    }
  }
  const char* d = p;  // cells are short: a byte loop beats a memchr call
  while (d < e && *d != delimiter) ++d;
  *cb = p;
  *ce = d;
  *after = d;
  return true;
}

}  // namespace fusegraph::csv_detail
