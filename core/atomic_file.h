// Outputs that are never half-written, inputs that are never unbounded.
//
// Promise: write_file_atomic() writes to "<path>.tmp-<pid>" in the same directory and
// renames it over `path` only when everything was written and flushed; on any failure
// the temporary file is removed and an amm::IoError is thrown. A reader never sees a
// partial file under the final name. Only a regular file or a new path is replaced; a
// symlink is followed (its target is replaced, the link stays); a character device or
// FIFO (/dev/null, /dev/stdout, a pipe with a reader) is written through, never
// replaced; anything else (a directory, a socket, a block device, a FIFO without a
// reader) is refused with IoError. The temporary file is removed even when a second
// Ctrl-C ends the program (core/cancel.h).
//
// An existing regular file keeps its mode, owner and group (as cp keeps them); one we
// may not write (access(W_OK)), or whose owner we could not keep (another user's file,
// unless we are root), is refused before any work, like cp refuses it. The temporary
// name fits the folder's file-name limit (a hashed short name when "<name>.tmp-<pid>"
// would not), so every name the folder accepts can be written. A FIFO is opened when
// it is checked (a FIFO without a reader is refused then, not after the work) and that
// descriptor is the one written.
//
// read_file() reads only regular files (symlinks followed) of at most `max_bytes`
// bytes; a device, FIFO, directory or larger file is an IoError naming the file
// (docs/RELIABILITY.md lists the caps per file type). Every path with a NUL byte is
// refused (it would name a shorter path).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"

namespace amm {

// A file or path that cannot be read or written as asked: bad input.
struct IoError : InputError {
  using InputError::InputError;
};

// Caps on what the readers accept (docs/RELIABILITY.md).
inline constexpr std::size_t kMaxReadBytes = std::size_t{1} << 30;       // default: 1 GiB
inline constexpr std::size_t kMaxPoleCsvBytes = std::size_t{256} << 20;  // pole/map CSV: 256 MiB
inline constexpr std::size_t kMaxModelBytes = std::size_t{4} << 30;      // model files: 4 GiB

// Throws IoError when `path` holds a NUL byte (the C library would stop there).
void check_no_nul(std::string_view path, std::string_view what);

void write_file_atomic(const std::string& path, std::string_view content);
// Reads a whole file; throws IoError naming the file when it cannot be read, is not a
// regular file or is larger than max_bytes.
std::string read_file(const std::string& path, std::size_t max_bytes = kMaxReadBytes);

// The first `n` bytes of a regular file (fewer when it is shorter) and its size, with
// read_file()'s checks: a reader looks at a header before it reads a whole file.
struct FileHead {
  std::string bytes;
  std::uint64_t size = 0;
};
FileHead read_file_head(const std::string& path, std::size_t n, std::size_t max_bytes = kMaxReadBytes);

// The temporary file write_file_atomic() (and the video writer) writes before the
// rename: "<target>.tmp-<pid>", or with an extension "<stem>.tmp-<pid>.<ext>"; when
// that name is longer than the folder's file-name limit, "<prefix>~<hash>.tmp-<pid>..."
// (a prefix of the name and 16 hex digits of its FNV-1a hash).
std::string temp_path_for(const std::string& target, const std::string& ext = "");
// Removes the temporary files of processes that are gone ("*.tmp-<pid>" and
// "*.tmp-<pid>.<ext>" whose <pid> is no running process: left by a SIGKILL or a power
// cut) directly in `dir`; returns how many.
std::size_t remove_stale_temp_files(const std::string& dir);
// Gives the temporary file `tmp` the mode, owner and group of the existing regular file
// `target` (nothing when target is new). Throws IoError when that is refused.
void keep_target_attributes(const std::string& tmp, const std::string& target);

// How an output path will be written.
enum class OutputKind {
  Replace,       // a regular file or a new path: written atomically
  WriteThrough,  // a character device or FIFO: written in place
};
// Checks that `path` can be an output before any work is done: its folder exists (or
// can be created when create_dirs) and is a folder, and the path is a new path, a
// regular file, or (when allow_devices) a character device or FIFO. Symlinks are
// followed. Returns the path to write (the symlink's target) through `target` when
// given. Throws IoError naming the path otherwise.
OutputKind check_output_path(const std::string& path, bool allow_devices = true, std::string* target = nullptr);

}  // namespace amm
