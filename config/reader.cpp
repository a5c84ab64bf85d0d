#include "config/reader.h"

namespace amm::scenario_detail {

[[noreturn]] void fail_expected(const Reader& r, const Node& n, const std::string& path, const char* what) {
  r.src.fail(n.loc, std::string("expected ") + what + " for " + in_quotes(path) + ", got " + describe(n));
}

void check_range(const Reader& r, const Node& n, const std::string& path, double v, const Range& range) {
  if (!range.contains(v))
    r.src.fail(n.loc, in_quotes(path) + " must be " + range.describe() + ", got " + printable(n.scalar));
}

const Node& read_list(const Reader& r, const Node& n, const std::string& path, std::size_t min, std::size_t max) {
  if (n.kind != Node::Kind::List) fail_expected(r, n, path, "a list");
  if (n.items.size() < min || n.items.size() > max)
    r.src.fail(n.loc, in_quotes(path) + " must have " +
                          (min == max ? std::to_string(min)
                                      : "between " + std::to_string(min) + " and " + std::to_string(max)) +
                          " items, got " + std::to_string(n.items.size()));
  return n;
}

bool integer_syntax(std::string_view s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool is_name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

bool is_name(std::string_view name) {
  return !name.empty() && name.size() <= kMaxNameLength && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), is_name_char);
}

void check_name(const Reader& r, const Loc& loc, const std::string& path, const std::string& name) {
  if (!is_name(name))
    r.src.fail(loc, in_quotes(path) + " must be 1 to " + std::to_string(kMaxNameLength) +
                        " characters from [A-Za-z0-9_.-] (not '.' or '..'), got " + in_quotes(name));
}

}  // namespace amm::scenario_detail
