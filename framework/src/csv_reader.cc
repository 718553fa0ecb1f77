// Streaming CSV reader (contract in fusegraph/csv.hpp).
//
// The file is read through zlib's gzread, which inflates gzip data and passes plain files through
// unchanged, into one fixed buffer. A row is a line in that buffer; when the buffer holds no
// complete line, the partial line is moved to the front and the rest refilled. Only the selected
// columns are converted: short decimals by an exact fast path (parse_decimal_fast), the rest by
// std::from_chars; neither allocates or depends on the locale, and both round correctly.
#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "csv_cell.hpp"
#include "fusegraph/csv.hpp"

namespace fusegraph {
namespace {

using csv_detail::find_char;
using csv_detail::is_blank;
using csv_detail::kMissing;
using csv_detail::parse_cell;
using csv_detail::trim;
constexpr std::size_t kMaxQuotedCell = 40;  // longest cell text quoted in an error message

std::string csv_error_message(const std::string& file, std::int64_t line, const std::string& column,
                              const std::string& detail) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!column.empty()) m += "column '" + column + "': ";
  return m + detail;
}

enum class RowError { kNone, kNotANumber, kOutOfRange, kCellCount, kBadQuote };

}  // namespace

CsvError::CsvError(std::string file, std::int64_t line, std::string column, std::string detail)
    : std::runtime_error(csv_error_message(file, line, column, detail)),
      file_(std::move(file)),
      line_(line),
      column_(std::move(column)),
      detail_(std::move(detail)) {}

struct CsvReader::Impl {
  std::string path;
  CsvReadOptions opt;
  gzFile gz = nullptr;
  bool gz_compressed = false;
  double file_size = 0.0;

  std::unique_ptr<char[]> buf;
  std::size_t cap = 0;
  std::size_t pos = 0;  // start of the unread part of buf
  std::size_t len = 0;  // bytes held in buf
  bool eof = false;
  bool finished = false;
  std::int64_t dropped_bytes = 0;   // uncompressed bytes moved out of buf before `pos`
  std::int64_t compressed_pos = 0;  // gzoffset after the last refill

  std::vector<std::string> header;
  std::vector<int> slot_of_column;                  // first selected slot, or -1
  std::vector<std::pair<int, int>> repeated_slots;  // (from, to): a column selected twice
  std::vector<double> values;

  std::int64_t line_no = 0;  // lines taken from the buffer so far
  std::int64_t current_line = 0;
  std::int64_t rows = 0;
  std::int64_t skipped = 0;
  std::string first_skip;

  // Where a row failed (filled only on failure).
  int error_column = -1;
  const char* error_cell_begin = nullptr;
  const char* error_cell_end = nullptr;

  ~Impl() {
    if (gz != nullptr) gzclose(gz);
  }

  void refill() {
    if (pos > 0) {
      std::memmove(buf.get(), buf.get() + pos, len - pos);
      dropped_bytes += static_cast<std::int64_t>(pos);
      len -= pos;
      pos = 0;
    }
    if (len == cap) {
      throw CsvError(path, line_no + 1, "",
                     "line longer than the read buffer (" + std::to_string(cap) + " bytes)");
    }
    const int n = gzread(gz, buf.get() + len, static_cast<unsigned>(cap - len));
    if (n < 0) {
      int code = 0;
      const char* what = gzerror(gz, &code);
      throw CsvError(path, line_no + 1, "",
                     std::string("read error: ") + (code == Z_ERRNO ? std::strerror(errno) : what));
    }
    if (n == 0) {
      // A gzip stream cut short reads as a plain end of file with Z_BUF_ERROR pending.
      int code = Z_OK;
      const char* what = gzerror(gz, &code);
      if (gz_compressed && code != Z_OK) {
        throw CsvError(path, line_no + 1, "",
                       std::string("read error: truncated or corrupt gzip data (") + what + ")");
      }
      eof = true;
    }
    len += static_cast<std::size_t>(n);
    compressed_pos = gzoffset(gz);
  }

  /// The next line [*b, *e) without its line end; false at the end of the file.
  bool read_line(const char** b, const char** e) {
    for (;;) {
      const char* start = buf.get() + pos;
      const char* nl = static_cast<const char*>(std::memchr(start, '\n', len - pos));
      const char* end = nullptr;
      if (nl != nullptr) {
        end = nl;
        pos = static_cast<std::size_t>(nl - buf.get()) + 1;
      } else if (eof) {
        if (pos == len) return false;
        end = buf.get() + len;
        pos = len;
      } else {
        refill();
        continue;
      }
      ++line_no;
      if (end > start && end[-1] == '\r') --end;
      *b = start;
      *e = end;
      return true;
    }
  }

  /// Splits off the cell starting at p: its content [*cb, *ce) (quotes removed) and the position
  /// after it (the delimiter, or e). False for a malformed quoted cell.
  bool split_cell(const char* p, const char* e, const char** cb, const char** ce,
                  const char** after) const {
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
        if (t < e && *t != opt.delimiter) return false;
        *after = t;
        return true;
      }
    }
    const char* d = find_char(p, e, opt.delimiter);
    *cb = p;
    *ce = d == nullptr ? e : d;
    *after = *ce;
    return true;
  }

  RowError parse_row(const char* b, const char* e) {
    const int ncols = static_cast<int>(header.size());
    int col = 0;
    const char* p = b;
    for (;;) {
      const char *cb, *ce, *after;
      if (!split_cell(p, e, &cb, &ce, &after)) {
        error_column = col < ncols ? col : -1;
        error_cell_begin = p;
        error_cell_end = e;
        return RowError::kBadQuote;
      }
      if (col < ncols) {
        const int slot = slot_of_column[col];
        bool out_of_range = false;
        if (slot >= 0 && !parse_cell(cb, ce, &values[slot], &out_of_range)) {
          error_column = col;
          error_cell_begin = cb;
          error_cell_end = ce;
          return out_of_range ? RowError::kOutOfRange : RowError::kNotANumber;
        }
      }
      ++col;
      if (after == e) break;
      p = after + 1;
    }
    if (col != ncols) {
      error_column = col;  // the number of cells found
      return RowError::kCellCount;
    }
    for (const auto& [from, to] : repeated_slots) values[to] = values[from];
    return RowError::kNone;
  }

  CsvError row_error(RowError what) const {
    const auto cell = [&] {
      std::string text(error_cell_begin, error_cell_end);
      if (text.size() > kMaxQuotedCell) text = text.substr(0, kMaxQuotedCell) + "...";
      return "\"" + text + "\"";
    };
    const std::string column = error_column >= 0 && what != RowError::kCellCount
                                   ? header[static_cast<std::size_t>(error_column)]
                                   : std::string();
    switch (what) {
      case RowError::kNotANumber:
        return CsvError(path, current_line, column, "not a number: " + cell());
      case RowError::kOutOfRange:
        return CsvError(path, current_line, column, "number out of range: " + cell());
      case RowError::kBadQuote:
        return CsvError(path, current_line, column, "malformed quoted cell: " + cell());
      case RowError::kCellCount:
      case RowError::kNone:
        break;
    }
    return CsvError(path, current_line, "",
                    "expected " + std::to_string(header.size()) +
                        " cells (as in the header), found " + std::to_string(error_column));
  }

  void read_header() {
    const char *b, *e;
    do {
      if (!read_line(&b, &e)) throw CsvError(path, 0, "", "empty file: no header row");
      trim(b, e);
    } while (b == e);
    if (e - b >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;  // UTF-8 byte order mark
    const char* p = b;
    for (;;) {
      const char *cb, *ce, *after;
      if (!split_cell(p, e, &cb, &ce, &after)) {
        throw CsvError(path, line_no, "", "malformed quoted name in the header");
      }
      trim(cb, ce);
      std::string name;
      for (const char* c = cb; c < ce; ++c) {  // undo "" escapes inside quoted names
        name += *c;
        if (*c == '"' && c + 1 < ce && c[1] == '"') ++c;
      }
      header.push_back(std::move(name));
      if (after == e) break;
      p = after + 1;
    }
  }
};

CsvReader::CsvReader(const std::string& path, const CsvReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.path = path;
  r.opt = options;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw CsvError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw CsvError(path, 0, "", "cannot open: is a folder, not a file");
  r.file_size = static_cast<double>(st.st_size);
  r.gz = gzopen(path.c_str(), "rb");
  if (r.gz == nullptr) {
    throw CsvError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  }
  gzbuffer(r.gz, 128 * 1024);
  r.gz_compressed = gzdirect(r.gz) == 0;
  r.cap = std::max<std::size_t>(options.buffer_bytes, 64);
  r.buf = std::make_unique<char[]>(r.cap);
  r.read_header();
  std::vector<int> all(r.header.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  select(std::move(all));
}

CsvReader::~CsvReader() = default;
CsvReader::CsvReader(CsvReader&&) noexcept = default;
CsvReader& CsvReader::operator=(CsvReader&&) noexcept = default;

const std::string& CsvReader::path() const { return impl_->path; }
const std::vector<std::string>& CsvReader::header() const { return impl_->header; }

int CsvReader::find_column(std::string_view name) const {
  const auto& h = impl_->header;
  const auto it = std::find(h.begin(), h.end(), name);
  return it == h.end() ? -1 : static_cast<int>(it - h.begin());
}

int CsvReader::column(std::string_view name) const {
  const auto& h = impl_->header;
  const int first = find_column(name);
  if (first < 0) {
    std::string names;
    for (const auto& n : h) names += (names.empty() ? "" : ", ") + n;
    throw CsvError(impl_->path, 1, std::string(name), "not in the header (" + names + ")");
  }
  const auto again = std::find(h.begin() + first + 1, h.end(), name);
  if (again != h.end()) {
    throw CsvError(impl_->path, 1, std::string(name),
                   "appears twice in the header (cells " + std::to_string(first + 1) + " and " +
                       std::to_string(again - h.begin() + 1) + ")");
  }
  return first;
}

void CsvReader::select(std::vector<int> columns) {
  Impl& r = *impl_;
  const int ncols = static_cast<int>(r.header.size());
  r.slot_of_column.assign(r.header.size(), -1);
  r.repeated_slots.clear();
  for (std::size_t slot = 0; slot < columns.size(); ++slot) {
    const int c = columns[slot];
    if (c < 0 || c >= ncols) {
      throw std::out_of_range("CsvReader::select: column index " + std::to_string(c) +
                              " outside the header of " + r.path);
    }
    if (r.slot_of_column[c] < 0) {
      r.slot_of_column[c] = static_cast<int>(slot);
    } else {
      r.repeated_slots.emplace_back(r.slot_of_column[c], static_cast<int>(slot));
    }
  }
  r.values.assign(columns.size(), kMissing);
}

bool CsvReader::next() {
  Impl& r = *impl_;
  if (r.finished) return false;
  for (;;) {
    const char *b, *e;
    if (!r.read_line(&b, &e)) {
      r.finished = true;
      if (r.rows == 0 && !r.opt.allow_empty) {
        if (r.skipped > 0) {
          throw CsvError(r.path, 0, "",
                         "no valid data rows: all " + std::to_string(r.skipped) +
                             " were malformed (first: " + r.first_skip + ")");
        }
        throw CsvError(r.path, 0, "", "no data rows after the header");
      }
      return false;
    }
    const char* tb = b;
    const char* te = e;
    trim(tb, te);
    if (tb == te) continue;  // blank line
    r.current_line = r.line_no;
    const RowError error = r.parse_row(b, e);
    if (error == RowError::kNone) {
      ++r.rows;
      return true;
    }
    CsvError bad = r.row_error(error);
    if (!r.opt.skip_bad_rows) throw bad;
    if (r.skipped++ == 0) r.first_skip = bad.what();
  }
}

std::span<const double> CsvReader::values() const { return impl_->values; }
std::int64_t CsvReader::line() const { return impl_->current_line; }
std::int64_t CsvReader::rows() const { return impl_->rows; }
std::int64_t CsvReader::skipped_rows() const { return impl_->skipped; }
const std::string& CsvReader::first_skip_reason() const { return impl_->first_skip; }
bool CsvReader::compressed() const { return impl_->gz_compressed; }
std::size_t CsvReader::buffer_bytes() const { return impl_->cap; }

double CsvReader::progress() const {
  const Impl& r = *impl_;
  if (r.finished || r.file_size <= 0.0) return 1.0;
  const double done = r.gz_compressed
                          ? static_cast<double>(r.compressed_pos)
                          : static_cast<double>(r.dropped_bytes) + static_cast<double>(r.pos);
  return std::clamp(done / r.file_size, 0.0, 1.0);
}

}  // namespace fusegraph
