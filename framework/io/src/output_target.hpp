// Where CsvWriter's bytes go (issue 14 item 4; contract in fusegraph/io/csv.hpp).
//
// A regular file, or a name that does not exist yet, is replaced atomically: the writer writes a
// temporary beside it and renames it over it. A symlink is followed first (to its final target,
// relative links against the folder that holds them), so the link survives and its target gets the
// new contents. Everything else is streamed, with no temporary and no rename:
//   - "-", "/dev/stdout", "/dev/stderr", "/dev/fd/N" and "/proc/self/fd/N" are the process's own
//     descriptor (a duplicate of it, so the write position is shared with the shell's redirect);
//   - a FIFO, a character device or a socket is opened for writing as it is.
#pragma once

#include <string>

namespace fusegraph::io {

struct OutputTarget {
  /// kReplace: write `path` atomically; kStream: write to `fd` as the rows come.
  enum class Kind { kReplace, kStream };
  Kind kind = Kind::kReplace;
  std::string path;  // kReplace: the file to replace, symlinks resolved; kStream: the name given
  int fd = -1;       // kStream: an open descriptor the writer owns (close-on-exec)
};

/// Resolves `path` as above. Throws CsvError naming `path` when a link cannot be read, the chain
/// is too long (a loop), a stream cannot be opened, or the target is a folder.
OutputTarget resolve_output_target(const std::string& path);

/// A temporary file open for writing, which commit renames over the file it stands beside.
struct Temporary {
  int fd = -1;       // open write-only, close-on-exec; the caller owns it
  std::string path;  // "<file>.tmp.<pid>", or "<file>.tmp.<pid>.<k>" if that name is taken
};

/// Creates the temporary beside `file` (a kReplace target), after the checks that `file` may be
/// replaced: not a folder, not one of the run's open inputs; creates `file`'s folder if needed.
/// Temporaries left by processes that no longer exist are deleted first. Throws CsvError naming
/// `name` (the path as the user gave it).
Temporary create_temporary_beside(const std::string& file, const std::string& name);

}  // namespace fusegraph::io
