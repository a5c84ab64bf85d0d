// Text of the scenario loader's messages and of the YAML it writes.
//
// Promise: printable() makes a value one line (control characters escaped, long values
// clipped); format_number() is the shortest text that reads back as exactly the number;
// yaml_string() is a double-quoted YAML string that reads back as exactly `s`.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.h"
#include "core/text.h"

namespace amm::scenario_detail {

// Messages are one line: control characters are escaped, long values clipped.
std::string printable(std::string_view s, std::size_t max = 60);
std::string in_quotes(std::string_view s);
std::string join(const std::vector<std::string>& v, const char* sep = ", ");
using amm::format_number;  // core/text.h
// The dotted key path of a map key or a list item under `path`.
std::string child(const std::string& path, std::string_view key);
std::string child(const std::string& path, std::size_t index);

std::string yaml_string(std::string_view s);
std::string yaml_point(Vec2 p);
template <class T, class F>
std::string yaml_list(const std::vector<T>& v, F format) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format(v[i]);
  return out + "]";
}

}  // namespace amm::scenario_detail
