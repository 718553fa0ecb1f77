// Atomic, buffered CSV writer (contract in fusegraph/io/csv.hpp).
//
// Rows are formatted with std::to_chars into one buffer, which goes to the temporary file with a
// single write() (or gzwrite) when it fills. With `write_behind` (the default), write_row() only
// copies the numbers into a block of rows; a second thread formats and writes full blocks (a
// ring of three, so memory is fixed), and starts the kernel's write-back as it goes so that the
// final fsync is short. An I/O error on that thread is kept and thrown by the next write_row()
// or by commit(). commit() drains the thread, flushes, fsyncs and renames the temporary over the
// final path: readers see either the old file or the complete new one. A stream (stdout, a FIFO,
// a device: output_target.hpp) is written directly and only closed at commit().
#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "fusegraph/io/csv.hpp"
#include "output_target.hpp"

namespace fusegraph {
namespace {

constexpr std::size_t kMaxCellChars = 32;  // "-1.2345678901234567e-308" and a delimiter
constexpr std::size_t kRowBlocks = 3;      // one being filled, one queued, one being written
constexpr std::size_t kBlockValues = std::size_t{1} << 13;       // doubles per block (64 KiB)
constexpr std::int64_t kWritebackBytes = std::int64_t{8} << 20;  // start write-back this often

std::string quoted_if_needed(const std::string& name, char delimiter) {
  if (name.find_first_of(std::string{delimiter, '"', '\n', '\r'}) == std::string::npos &&
      (name.empty() || (name.front() != ' ' && name.back() != ' '))) {
    return name;
  }
  std::string q = "\"";
  for (char c : name) {
    q += c;
    if (c == '"') q += '"';
  }
  return q + "\"";
}

}  // namespace

struct CsvWriter::Impl {
  std::string path;      // as given (messages)
  std::string tmp_path;  // the temporary beside the file it replaces; empty for a stream
  bool streaming = false;
  std::string final_path;  // the regular file replaced (symlinks followed); empty for a stream
  CsvWriteOptions opt;
  std::size_t columns = 0;
  int fd = -1;
  gzFile gz = nullptr;
  std::unique_ptr<char[]> buf;
  std::size_t cap = 0;
  std::size_t len = 0;
  std::int64_t rows = 0;
  std::int64_t written_back = 0;  // file bytes whose write-back was started
  // Per column: the last value formatted (its bits; a NaN pattern matches no number) and text.
  std::vector<std::uint64_t> above_bits;
  std::vector<std::uint8_t> above_size;
  std::unique_ptr<char[]> above_text;  // columns × kMaxCellChars
  bool committed = false;

  // Write-behind: blocks head, head+1, ... (mod kRowBlocks) are queued, `queued` of them; the
  // caller fills block (head + queued), the writer thread formats the head block.
  std::vector<std::vector<double>> blocks;
  std::size_t block_rows = 0;  // rows per block
  std::size_t filling = 0;     // rows in the caller's block
  std::size_t fill_index = 0;  // the caller's block, (head + queued) % kRowBlocks; caller only
  std::mutex mutex;
  std::condition_variable block_queued, block_done;
  std::size_t head = 0;
  std::size_t queued = 0;
  bool closing = false;        // no more blocks: write what is queued, then end
  bool abandon = false;        // stop at once (no commit)
  std::exception_ptr failure;  // the writer thread's error
  std::thread writer;

  [[noreturn]] void fail(const std::string& what, int err) const {
    throw CsvError(path, 0, "", what + ": " + std::strerror(err));
  }

  void flush() {
    if (len == 0) return;
    if (gz != nullptr) {
      const int n = gzwrite(gz, buf.get(), static_cast<unsigned>(len));
      if (n <= 0) {
        int code = 0;
        const char* what = gzerror(gz, &code);
        throw CsvError(
            path, 0, "",
            std::string("write failed: ") + (code == Z_ERRNO ? std::strerror(errno) : what));
      }
    } else {
      const char* p = buf.get();
      std::size_t left = len;
      while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
          if (errno == EINTR) continue;
          fail("write failed", errno);
        }
        p += n;
        left -= static_cast<std::size_t>(n);
      }
    }
    len = 0;
    start_writeback();
  }

  /// Asks the kernel to start writing what is in the file so far (it does not wait), so that
  /// commit()'s fsync has little left to do. Only a hint: errors are left to fsync.
  void start_writeback() {
    const off_t end = ::lseek(fd, 0, SEEK_CUR);  // gzip writes through a dup: same offset
    if (end < 0 || end - written_back < kWritebackBytes) return;
    ::sync_file_range(fd, written_back, end - written_back, SYNC_FILE_RANGE_WRITE);
    written_back = end;
  }

  void put(std::string_view text) {
    if (cap - len < text.size()) flush();
    if (text.size() > cap) {  // a header longer than the buffer: write it through
      std::memcpy(buf.get(), text.data(), cap);
      len = cap;
      flush();
      put(text.substr(cap));
      return;
    }
    std::memcpy(buf.get() + len, text.data(), text.size());
    len += text.size();
  }

  /// Formats rows of `columns` values into the buffer, writing it out when full.
  /// Formats rows of `columns` values into the buffer, writing it out when full. A value equal
  /// to the one above it (a bias between updates, a flag) copies that cell's text instead of
  /// converting again: a conversion costs ~35 ns, the copy a few.
  void format(const double* values, std::size_t n_rows) {
    for (std::size_t r = 0; r < n_rows; ++r, values += columns) {
      if (cap - len < columns * kMaxCellChars + 1) flush();
      char* p = buf.get() + len;
      char* const end = buf.get() + cap;
      for (std::size_t i = 0; i < columns; ++i) {
        if (i > 0) *p++ = opt.delimiter;
        const double v = values[i];
        if (std::isnan(v)) continue;  // missing: empty cell
        const auto bits = std::bit_cast<std::uint64_t>(v);
        char* const cached = above_text.get() + i * kMaxCellChars;
        if (bits == above_bits[i]) {
          std::memcpy(p, cached, kMaxCellChars);  // room: checked for the whole row above
          p += above_size[i];
          continue;
        }
        const auto result =
            opt.precision == 0
                ? std::to_chars(p, end, v)
                : std::to_chars(p, end, v, std::chars_format::general, opt.precision);
        above_bits[i] = bits;
        above_size[i] = static_cast<std::uint8_t>(result.ptr - p);
        std::memcpy(cached, p, above_size[i]);
        p = result.ptr;
      }
      *p++ = '\n';
      len = static_cast<std::size_t>(p - buf.get());
    }
  }

  void write_blocks() {
    for (;;) {
      std::size_t index = 0;
      {
        std::unique_lock lock(mutex);
        block_queued.wait(lock, [&] { return abandon || queued > 0 || closing; });
        if (abandon || queued == 0) return;  // closing with nothing queued: done
        index = head;
      }
      const std::vector<double>& b = blocks[index];
      try {
        format(b.data(), b.size() / columns);
      } catch (...) {
        std::lock_guard lock(mutex);
        failure = std::current_exception();
        queued = 0;
        block_done.notify_all();
        return;
      }
      {
        std::lock_guard lock(mutex);
        head = (head + 1) % kRowBlocks;
        --queued;
      }
      block_done.notify_one();
    }
  }

  /// Hands the caller's block to the writer thread and waits for a free one. Throws the writer
  /// thread's error, if it had one.
  void queue_block() {
    std::unique_lock lock(mutex);
    if (failure) std::rethrow_exception(failure);
    blocks[fill_index].resize(filling * columns);
    ++queued;
    block_queued.notify_one();
    block_done.wait(lock, [&] { return queued < kRowBlocks || failure; });
    if (failure) std::rethrow_exception(failure);
    filling = 0;
    fill_index = (fill_index + 1) % kRowBlocks;
    blocks[fill_index].resize(block_rows * columns);
  }

  /// Queues the last rows and waits for the writer thread to write everything. Throws its
  /// error, if it had one.
  void drain() {
    if (!writer.joinable()) return;
    if (filling > 0) queue_block();
    {
      std::lock_guard lock(mutex);
      closing = true;
    }
    block_queued.notify_one();
    writer.join();
    if (failure) std::rethrow_exception(failure);
  }

  void stop_writer() noexcept {
    if (!writer.joinable()) return;
    {
      std::lock_guard lock(mutex);
      abandon = true;
    }
    block_queued.notify_one();
    writer.join();
  }

  /// Closes the temporary and deletes it. Never throws.
  void discard() noexcept {
    stop_writer();
    if (gz != nullptr) {
      gzclose(gz);
      gz = nullptr;
    }
    if (fd >= 0) {
      ::close(fd);
      fd = -1;
    }
    if (!tmp_path.empty()) {
      ::unlink(tmp_path.c_str());
      tmp_path.clear();
    }
  }

  ~Impl() {
    if (!committed) discard();
  }
};

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header,
                     const CsvWriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.path = path;
  w.opt = options;
  w.columns = header.size();
  if (header.empty()) throw CsvError(path, 0, "", "a CSV file needs at least one column");
  if (options.precision < 0 || options.precision > 17) {
    throw CsvError(path, 0, "", "precision must be 0 (shortest) or 1..17 significant digits");
  }
  io::OutputTarget target = io::resolve_output_target(path);
  w.streaming = target.kind == io::OutputTarget::Kind::kStream;
  if (w.streaming) {
    w.fd = target.fd;
  } else {
    w.final_path = std::move(target.path);
    const io::Temporary t = io::create_temporary_beside(w.final_path, w.path);
    w.fd = t.fd;
    w.tmp_path = t.path;
  }
  if (path.ends_with(".gz")) {
    const int level = options.gzip_level < 1 || options.gzip_level > 9 ? 6 : options.gzip_level;
    const int gz_fd = ::dup(w.fd);  // gzclose closes its descriptor; keep ours for fsync
    const std::string mode = "wb" + std::to_string(level);
    w.gz = gz_fd < 0 ? nullptr : gzdopen(gz_fd, mode.c_str());
    if (w.gz == nullptr) {
      if (gz_fd >= 0) ::close(gz_fd);
      w.fail("cannot start gzip output", errno == 0 ? ENOMEM : errno);
    }
    gzbuffer(w.gz, 256 * 1024);
  }
  w.cap = std::max(options.buffer_bytes, w.columns * kMaxCellChars + 2);
  w.above_bits.assign(w.columns,
                      std::bit_cast<std::uint64_t>(std::numeric_limits<double>::quiet_NaN()));
  w.above_size.assign(w.columns, 0);
  w.above_text = std::make_unique<char[]>(w.columns * kMaxCellChars);
  w.buf = std::make_unique<char[]>(w.cap);
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (i > 0) line += options.delimiter;
    line += quoted_if_needed(header[i], options.delimiter);
  }
  line += '\n';
  w.put(line);
  if (options.write_behind) {
    w.block_rows = std::max<std::size_t>(1, kBlockValues / w.columns);
    w.blocks.resize(kRowBlocks);
    w.blocks[0].resize(w.block_rows * w.columns);
    w.writer = std::thread([&w] { w.write_blocks(); });
  }
}

CsvWriter::~CsvWriter() = default;
CsvWriter::CsvWriter(CsvWriter&&) noexcept = default;
CsvWriter& CsvWriter::operator=(CsvWriter&&) noexcept = default;

void CsvWriter::write_row(std::span<const double> values) {
  Impl& w = *impl_;
  if (w.committed) throw CsvError(w.path, 0, "", "write after commit");
  if (values.size() != w.columns) {
    throw std::invalid_argument("CsvWriter::write_row: " + std::to_string(values.size()) +
                                " values for " + std::to_string(w.columns) + " columns (" + w.path +
                                ")");
  }
  if (!w.writer.joinable()) {
    w.format(values.data(), 1);
  } else {
    if (w.filling == w.block_rows) w.queue_block();
    std::copy(values.begin(), values.end(),
              w.blocks[w.fill_index].begin() + static_cast<std::ptrdiff_t>(w.filling * w.columns));
    ++w.filling;
  }
  ++w.rows;
}

void CsvWriter::commit() {
  Impl& w = *impl_;
  if (w.committed) throw CsvError(w.path, 0, "", "committed twice");
  try {
    w.drain();
    w.flush();
    if (w.gz != nullptr) {
      const int rc = gzclose(w.gz);
      w.gz = nullptr;
      if (rc != Z_OK) throw CsvError(w.path, 0, "", "gzip output failed to finish");
    }
    // A pipe or a terminal has nothing to sync (EINVAL); a file behind "-" does.
    if (::fsync(w.fd) != 0 && !(w.streaming && (errno == EINVAL || errno == EROFS))) {
      w.fail("fsync failed", errno);
    }
    const int fd = w.fd;
    w.fd = -1;
    if (::close(fd) != 0) w.fail("close failed", errno);
    if (!w.streaming && ::rename(w.tmp_path.c_str(), w.final_path.c_str()) != 0) {
      w.fail("cannot rename " + w.tmp_path + " to the final name", errno);
    }
  } catch (...) {
    w.discard();
    throw;
  }
  w.tmp_path.clear();
  w.committed = true;
}

const std::string& CsvWriter::path() const { return impl_->path; }
const std::string& CsvWriter::temporary_path() const { return impl_->tmp_path; }
std::int64_t CsvWriter::rows() const { return impl_->rows; }
bool CsvWriter::committed() const { return impl_->committed; }

}  // namespace fusegraph
