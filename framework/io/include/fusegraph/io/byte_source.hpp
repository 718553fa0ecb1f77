// Byte input of CsvReader (framework/io/src/csv_reader.cc), public so that the gzip inflaters can
// be tested and reused on their own.
//
// A ByteSource yields the bytes of a file, inflated if it is gzip data: the first two bytes
// 1f 8b select gzip, anything else is read through unchanged (the name does not matter).
// Concatenated gzip members are read one after the other; bytes after the last member that do
// not start another one are ignored (as zlib's gzread does). gzip is inflated by ISA-L when the
// build has it (FUSEGRAPH_HAVE_ISAL; about 3× faster than zlib on sensor logs), else by zlib.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "fusegraph/io/export.hpp"

namespace fusegraph::io {

enum class Inflater {
  kFastest,  // ISA-L if built with it, else zlib
  kZlib,     // zlib, whatever the build has (the fallback; tests compare both)
};

class FUSEGRAPH_IO_API ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Fills buf[0, n) as far as the file allows and returns the count: fewer than n bytes only
  /// at the end of the file, or when reading failed after them: then `error` is set
  /// ("truncated or corrupt gzip data (...)", or a system error text).
  virtual std::size_t read(char* buf, std::size_t n, std::string* error) = 0;
  /// Bytes of the file consumed so far (compressed bytes for gzip).
  virtual std::int64_t position() const = 0;
  virtual bool compressed() const = 0;
};

/// Opens `path`. Throws CsvError(path, 0, "", "cannot open: ...") if it cannot be read.
FUSEGRAPH_IO_API std::unique_ptr<ByteSource> open_byte_source(
    const std::string& path, Inflater inflater = Inflater::kFastest);

/// True if open_byte_source(..., kFastest) inflates with ISA-L.
FUSEGRAPH_IO_API bool fastest_inflater_is_isal();

}  // namespace fusegraph::io
