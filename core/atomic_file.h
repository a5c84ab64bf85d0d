// Outputs that are never half-written.
//
// Promise: write_file_atomic() writes to "<path>.tmp-<pid>" in the same directory and
// renames it over `path` only when everything was written and flushed; on any failure
// the temporary file is removed and an amm::IoError is thrown. A reader never sees a
// partial file under the final name.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace amm {

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void write_file_atomic(const std::string& path, std::string_view content);
// Reads a whole file; throws IoError naming the file when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace amm
