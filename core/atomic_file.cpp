#include "core/atomic_file.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

#include "core/cancel.h"

namespace amm {

namespace fs = std::filesystem;

namespace {

const char* kind_name(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

bool write_all(int fd, std::string_view content) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

OutputKind check_output_path(const std::string& path, bool allow_devices, std::string* target) {
  if (path.empty()) throw IoError("cannot write an empty path");
  std::string t = path;
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    // A device or FIFO behind the link (/dev/stdout) is written through the link; a
    // regular file or a dangling link's target is replaced at the target's path.
    const bool exists = ::stat(path.c_str(), &st) == 0;
    if (!exists || S_ISREG(st.st_mode)) {
      std::error_code ec;
      const fs::path resolved = exists ? fs::canonical(fs::path(path), ec) : fs::weakly_canonical(fs::path(path), ec);
      if (ec) throw IoError("cannot write " + path + ": cannot follow the symlink: " + ec.message());
      t = resolved.string();
    }
  }
  if (target) *target = t;
  if (::stat(t.c_str(), &st) != 0) {
    if (errno != ENOENT) throw IoError("cannot write " + path + ": " + std::strerror(errno));
    fs::path parent = fs::path(t).parent_path();
    if (parent.empty()) parent = ".";
    struct stat ps {};
    if (::stat(parent.c_str(), &ps) != 0)
      throw IoError("cannot write " + path + ": folder " + parent.string() + ": " + std::strerror(errno));
    if (!S_ISDIR(ps.st_mode)) throw IoError("cannot write " + path + ": " + parent.string() + " is not a folder");
    if (::access(parent.c_str(), W_OK | X_OK) != 0)
      throw IoError("cannot write " + path + ": folder " + parent.string() + ": " + std::strerror(errno));
    return OutputKind::Replace;
  }
  if (S_ISREG(st.st_mode)) return OutputKind::Replace;
  if (allow_devices && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) return OutputKind::WriteThrough;
  throw IoError("cannot write " + path + ": it is " + kind_name(st.st_mode) + ", which an output never replaces");
}

void write_file_atomic(const std::string& path, std::string_view content) {
  std::string target;
  if (check_output_path(path, true, &target) == OutputKind::WriteThrough) {
    // A device or FIFO: written through, never replaced. O_NONBLOCK: a FIFO without a
    // reader fails (ENXIO) instead of hanging.
    const int fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw IoError("cannot write " + path + ": " + std::strerror(errno));
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    const bool ok = write_all(fd, content);
    const int e = errno;
    ::close(fd);
    if (!ok) throw IoError("cannot write " + path + ": " + std::strerror(e));
    return;
  }
  const std::string tmp = target + ".tmp-" + std::to_string(::getpid());
  const TempFileGuard guard(tmp);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError("cannot write " + path + ": " + std::strerror(errno));
  const bool ok = write_all(fd, content) && ::fsync(fd) == 0;
  const int e = errno;
  const bool closed = ::close(fd) == 0;
  if (!ok || !closed) {
    ::unlink(tmp.c_str());
    throw IoError("cannot write " + path + ": " + std::strerror(ok ? errno : e));
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e2 = errno;
    ::unlink(tmp.c_str());
    throw IoError("cannot rename " + tmp + " to " + target + ": " + std::strerror(e2));
  }
}

std::string read_file(const std::string& path, std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO without a writer must not hang (it is refused below).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot read " + path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw IoError("cannot read " + path + ": " + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw IoError("cannot read " + path + ": it is " + std::string(kind_name(st.st_mode)) +
                  ", not a regular file");
  }
  const auto too_large = [&] {
    return IoError("cannot read " + path + ": larger than " + std::to_string(max_bytes) +
                   " bytes, the limit for this kind of file");
  };
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw too_large();
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::string out;
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  for (;;) {
    if (done == out.size()) {
      if (out.size() > max_bytes) {
        ::close(fd);
        throw too_large();  // it grew while we read
      }
      out.resize(std::min(max_bytes + 1, out.size() + (std::size_t{1} << 16)));
    }
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw IoError("cannot read " + path + ": " + std::strerror(e));
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  out.resize(done);
  if (done > max_bytes) throw too_large();
  return out;
}

}  // namespace amm
