#include "core/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include "core/binary_io.h"
#include "core/cancel.h"
#include "core/text.h"

namespace amm {

namespace {

// One read(2) of up to n bytes, retried on EINTR; on an error the descriptor is closed
// and an IoError names the file. Returns the bytes read (0 at the end of the file).
std::size_t read_retrying(int fd, char* dst, std::size_t n, const std::string& path) {
  for (;;) {
    const ssize_t got = ::read(fd, dst, n);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno == EINTR) continue;
    const int e = errno;
    ::close(fd);
    throw IoError("cannot read " + path + ": " + std::strerror(e));
  }
}

}  // namespace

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

// FIFOs opened by check_output_path(), by target path, until they are written.
std::mutex g_held_mutex;
std::map<std::string, int>& held_fifos() {
  static std::map<std::string, int> m;
  return m;
}

int take_held_fifo(const std::string& target) {
  const std::lock_guard<std::mutex> lock(g_held_mutex);
  auto& m = held_fifos();
  const auto it = m.find(target);
  if (it == m.end()) return -1;
  const int fd = it->second;
  m.erase(it);
  return fd;
}

bool in_group(gid_t g) {
  if (g == ::getegid()) return true;
  const int n = ::getgroups(0, nullptr);
  if (n <= 0) return false;
  std::vector<gid_t> groups(static_cast<std::size_t>(n));
  const int got = ::getgroups(n, groups.data());
  return got > 0 && std::find(groups.begin(), groups.begin() + got, g) != groups.begin() + got;
}

std::string octal_mode(mode_t m) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(m & 07777));
  return buf;
}

long name_max(const std::string& dir) {
  errno = 0;
  const long n = ::pathconf(dir.empty() ? "." : dir.c_str(), _PC_NAME_MAX);
  return n > 0 ? n : 255;
}

}  // namespace

void check_no_nul(std::string_view path, std::string_view what) {
  const auto at = path.find('\0');
  if (at != std::string_view::npos)
    throw IoError(std::string(what) + " " + one_line(path.substr(0, at), 400) +
                  "\\x00...: a path must not contain a NUL byte");
}

std::string temp_path_for(const std::string& target, const std::string& ext) {
  const fs::path t(target);
  const std::string dir = t.parent_path().string();
  const std::string name = ext.empty() ? t.filename().string() : t.stem().string();
  const std::string suffix = ".tmp-" + std::to_string(::getpid()) + (ext.empty() ? "" : "." + ext);
  const std::size_t limit = static_cast<std::size_t>(name_max(dir));
  std::string base = name + suffix;
  if (base.size() > limit) {
    // "<prefix>~<16 hex digits>" + suffix: a prefix of the name and its hash.
    const std::size_t keep = limit > suffix.size() + 17 ? limit - suffix.size() - 17 : 0;
    base = name.substr(0, keep) + "~" + hex(fnv1a64(name)) + suffix;
  }
  return (t.parent_path() / base).string();
}

std::size_t remove_stale_temp_files(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  std::size_t removed = 0;
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    const auto at = name.rfind(".tmp-");
    if (at == std::string::npos) continue;
    std::size_t i = at + 5, j = i;
    while (j < name.size() && name[j] >= '0' && name[j] <= '9') ++j;
    if (j == i || j - i > 9) continue;
    // "<name>.tmp-<pid>" or "<stem>.tmp-<pid>.<ext>" (an extension of letters and digits)
    if (j < name.size()) {
      if (name[j] != '.' || j + 1 == name.size()) continue;
      if (!std::all_of(name.begin() + static_cast<std::ptrdiff_t>(j + 1), name.end(),
                       [](char c) { return std::isalnum(static_cast<unsigned char>(c)); }))
        continue;
    }
    const long pid = std::stol(name.substr(i, j - i));
    if (pid == ::getpid()) continue;
    if (pid > 0 && pid <= INT_MAX && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM)) continue;  // alive
    stale.push_back(name);
  }
  ::closedir(d);
  for (const std::string& name : stale) {
    const std::string p = dir + "/" + name;
    struct stat st {};
    if (::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::unlink(p.c_str()) == 0) ++removed;
  }
  return removed;
}

void keep_target_attributes(const std::string& tmp, const std::string& target) {
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return;  // a new file
  struct stat mine {};
  if (::stat(tmp.c_str(), &mine) != 0) throw IoError("cannot write " + target + ": " + std::strerror(errno));
  if ((mine.st_uid != st.st_uid || mine.st_gid != st.st_gid) && ::chown(tmp.c_str(), st.st_uid, st.st_gid) != 0)
    throw IoError("cannot write " + target + ": cannot keep its owner and group: " + std::strerror(errno));
  if (::chmod(tmp.c_str(), st.st_mode & 07777) != 0)
    throw IoError("cannot write " + target + ": cannot keep its mode " + octal_mode(st.st_mode) + ": " +
                  std::strerror(errno));
}

OutputKind check_output_path(const std::string& path, bool allow_devices, std::string* target) {
  if (path.empty()) throw IoError("cannot write an empty path");
  check_no_nul(path, "cannot write");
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
  if (S_ISREG(st.st_mode)) {
    // As cp: a file we may not write is refused, and one whose owner we could not keep.
    if (::access(t.c_str(), W_OK) != 0)
      throw IoError("cannot write " + path + ": it is write-protected (mode " + octal_mode(st.st_mode) +
                    "): " + std::strerror(errno));
    if (::geteuid() != 0 && (st.st_uid != ::geteuid() || !in_group(st.st_gid)))
      throw IoError("cannot write " + path +
                    ": it belongs to another user or group, whose ownership a replacement "
                    "could not keep");
    std::string dir = fs::path(t).parent_path().string();
    if (dir.empty()) dir = ".";
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      throw IoError("cannot write " + path + ": folder " + dir + ": " + std::strerror(errno));
    return OutputKind::Replace;
  }
  if (allow_devices && S_ISFIFO(st.st_mode)) {
    // Opened now, so a FIFO without a reader is refused before any work (O_NONBLOCK:
    // ENXIO instead of a hang) and a reader does not see an early end of file.
    const std::lock_guard<std::mutex> lock(g_held_mutex);
    if (held_fifos().count(t) == 0) {
      const int fd = ::open(t.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
      if (fd < 0) throw IoError("cannot write " + path + ": " + std::strerror(errno) + " (a FIFO needs a reader)");
      held_fifos()[t] = fd;
    }
    return OutputKind::WriteThrough;
  }
  if (allow_devices && S_ISCHR(st.st_mode)) return OutputKind::WriteThrough;
  throw IoError("cannot write " + path + ": it is " + kind_name(st.st_mode) + ", which an output never replaces");
}

void write_file_atomic(const std::string& path, std::string_view content) {
  std::string target;
  if (check_output_path(path, true, &target) == OutputKind::WriteThrough) {
    // A device or FIFO: written through, never replaced. O_NONBLOCK: a FIFO without a
    // reader fails (ENXIO) instead of hanging.
    int fd = take_held_fifo(target);
    if (fd < 0) fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw IoError("cannot write " + path + ": " + std::strerror(errno));
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
    const bool ok = write_all(fd, content);
    const int e = errno;
    ::close(fd);
    if (!ok) throw IoError("cannot write " + path + ": " + std::strerror(e));
    return;
  }
  const std::string tmp = temp_path_for(target);
  const TempFileGuard guard(tmp);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError("cannot write " + path + ": " + std::strerror(errno));
  try {
    keep_target_attributes(tmp, target);
  } catch (const IoError&) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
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

namespace {

// Opens a regular file of at most max_bytes for reading (read_file()'s checks).
int open_regular(const std::string& path, std::size_t max_bytes, struct stat& st) {
  check_no_nul(path, "cannot read");
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot read " + path + ": " + std::strerror(errno));
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw IoError("cannot read " + path + ": " + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw IoError("cannot read " + path + ": it is " + std::string(kind_name(st.st_mode)) + ", not a regular file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw IoError("cannot read " + path + ": larger than " + std::to_string(max_bytes) +
                  " bytes, the limit for this kind of file");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

}  // namespace

FileHead read_file_head(const std::string& path, std::size_t n, std::size_t max_bytes) {
  struct stat st {};
  const int fd = open_regular(path, max_bytes, st);
  FileHead head;
  head.size = static_cast<std::uint64_t>(st.st_size);
  head.bytes.resize(n);
  std::size_t done = 0;
  while (done < n) {
    const std::size_t got = read_retrying(fd, head.bytes.data() + done, n - done, path);
    if (got == 0) break;
    done += got;
  }
  ::close(fd);
  head.bytes.resize(done);
  return head;
}

std::string read_file(const std::string& path, std::size_t max_bytes) {
  // O_NONBLOCK while opening: a FIFO without a writer must not hang (it is refused).
  struct stat st {};
  const int fd = open_regular(path, max_bytes, st);
  const auto too_large = [&] {
    return IoError("cannot read " + path + ": larger than " + std::to_string(max_bytes) +
                   " bytes, the limit for this kind of file");
  };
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
    const std::size_t n = read_retrying(fd, out.data() + done, out.size() - done, path);
    if (n == 0) break;
    done += n;
  }
  ::close(fd);
  out.resize(done);
  if (done > max_bytes) throw too_large();
  return out;
}

}  // namespace amm
