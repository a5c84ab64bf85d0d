#include "config/source.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "config/limits.h"

namespace amm::scenario_detail {

namespace fs = std::filesystem;

std::string read_input_file(const Source& src) {
  const std::string& path = src.origin();
  {
    std::error_code ec;  // a FIFO would block, a device never end: regular files only
    const fs::file_status st = fs::status(path, ec);
    if (!ec && fs::exists(st) && !fs::is_regular_file(st))
      src.fail_file(fs::is_directory(st) ? "cannot read: Is a directory" : "cannot read: not a regular file");
  }
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) src.fail_file(std::string("cannot read: ") + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    text.append(buf, n);
    if (text.size() > kMaxInputBytes) {
      std::fclose(f);
      src.fail_file("cannot read: larger than " + std::to_string(kMaxInputBytes) + " bytes");
    }
  }
  const int err = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (err) src.fail_file(std::string("cannot read: ") + std::strerror(err));
  return text;
}

Loc blame(std::initializer_list<Loc> locs) {
  Loc best = *locs.begin();
  for (const Loc& l : locs) {
    const bool better = (l.override_index != best.override_index)
                            ? l.override_index > best.override_index
                            : std::pair(l.line, l.col) > std::pair(best.line, best.col);
    if (better) best = l;
  }
  return best;
}

}  // namespace amm::scenario_detail
