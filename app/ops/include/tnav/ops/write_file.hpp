#pragma once
/// @file
/// Writing an output file safely: the one function every writer of tnav calls (`export`, the
/// shell's `export`, `snapshot`, the shell's `snapshot`, `nmea2csv -o`, `simulate`, `simulate-log`,
/// `demo`).

#include <tnav/core/error.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <span>
#include <string>

namespace tnav::ops
{

/// A file an output must not replace, and what it is ("the project file", "the stream being read").
struct KeptFile
{
  std::filesystem::path path;
  std::string what;
};

class PendingFile;

/// Writes `out` by `write`, so that `out` is either left as it was or holds all of what `write`
/// wrote: `write` fills a temporary file created beside it (the same folder, a unique name,
/// O_EXCL), which is flushed, fsync'ed and renamed over `out` (the folder fsync'ed too); when
/// `write` throws or a write fails, the temporary file is removed and `out` is untouched. A symbolic
/// link is followed: its target is replaced. The file gets the mode of the file it replaces, or
/// 0666 less the umask.
///
/// Refuses, with a tnav::Error naming `out` and what is wrong, before anything is written: an `out`
/// that is one of `keep` (the same file under any name: the open project, an input being read),
/// and an `out` that exists and is not a regular file (a directory, FIFO, device or socket).
void write_file(const std::filesystem::path& out, const std::function<void(PendingFile&)>& write,
  std::span<const KeptFile> keep = {});

/// The temporary file a writer writes: beside the output, under a name of its own.
class PendingFile
{
public:
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  ~PendingFile();

  /// The file as a stream (buffered writes to its descriptor).
  [[nodiscard]] std::ostream& stream();
  /// Its path, for a writer that opens the file by name (VTK's PNG writer); it exists, empty.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

private:
  friend void write_file(const std::filesystem::path&, const std::function<void(PendingFile&)>&,
    std::span<const KeptFile>);
  PendingFile(int fd, std::filesystem::path path);
  struct Buffer;
  int fd_;
  std::filesystem::path path_;
  std::unique_ptr<Buffer> buffer_;
  std::unique_ptr<std::ostream> stream_;
};

/// The checks of `write_file` alone, for a command that wants to refuse before long work.
void check_output(const std::filesystem::path& out, std::span<const KeptFile> keep = {});

} // namespace tnav::ops
