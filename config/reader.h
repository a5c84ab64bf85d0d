// The typed reader: one accessor layer between the YAML tree and what is read from it,
// for scenario files (the config structs) and sweep files (sweep/sweep.cpp) alike.
//
// Promise: read<T>(node) returns the node as a T (double, int, uint64, bool, string,
// point, list) range-checked against a Range, or throws the ScenarioError that names the
// node, what was expected and what was given; read_list() checks a list's length. A
// MapReader rejects unknown keys up front (naming the closest known key) and reads keys
// by type; an absent section reads as an empty map located at its parent.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "config/limits.h"
#include "config/source.h"
#include "config/text.h"
#include "config/yaml_tree.h"
#include "core/geometry.h"
#include "core/text.h"

namespace amm::scenario_detail {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range positive(double hi = std::numeric_limits<double>::infinity()) { return {0, hi, true, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range half_open(double lo, double hi) { return {lo, hi, false, true}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }

  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string describe() const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
             (hi_open ? ")" : "]");
    if (has_lo) return (lo_open ? "> " : ">= ") + format_number(lo);
    if (has_hi) return (hi_open ? "< " : "<= ") + format_number(hi);
    return "any value";
  }
};

inline const Range kCoordinate = Range::closed(-kMaxCoordinate, kMaxCoordinate);
inline const Range kUnit = Range::closed(0, 1);
inline const Range kNonNegative = Range::at_least(0);

struct Reader {
  const Source& src;
  const std::filesystem::path& base_dir;  // relative layout files are resolved against it
};

[[noreturn]] void fail_expected(const Reader& r, const Node& n, const std::string& path, const char* what);

void check_range(const Reader& r, const Node& n, const std::string& path, double v, const Range& range);

inline bool is_plain_scalar(const Node& n) { return n.kind == Node::Kind::Scalar && n.plain; }

// The node as a list of between min and max items.
const Node& read_list(const Reader& r, const Node& n, const std::string& path, std::size_t min, std::size_t max);

bool integer_syntax(std::string_view s);

// read<T>(node): the node as a T, range-checked (element-wise for lists).
template <class T>
struct Read;

template <class T>
T read(const Reader& r, const Node& n, const std::string& path, const Range& range = Range::any()) {
  return Read<T>::from(r, n, path, range);
}

template <>
struct Read<double> {
  static double from(const Reader& r, const Node& n, const std::string& path, const Range& range) {
    std::optional<double> v;
    if (is_plain_scalar(n)) v = parse_double(n.scalar);
    if (!v) fail_expected(r, n, path, "a number");
    check_range(r, n, path, *v, range);
    return *v;
  }
};

template <>
struct Read<int> {
  static int from(const Reader& r, const Node& n, const std::string& path, const Range& range) {
    if (!is_plain_scalar(n) || !integer_syntax(n.scalar)) fail_expected(r, n, path, "an integer");
    const std::string_view s = n.scalar[0] == '+' ? std::string_view(n.scalar).substr(1) : n.scalar;
    long long v = 0;
    const bool fits = std::from_chars(s.data(), s.data() + s.size(), v).ec == std::errc();
    const Range limited{std::max(range.lo, double(std::numeric_limits<int>::min())),
                        std::min(range.hi, double(std::numeric_limits<int>::max())), range.lo_open, range.hi_open};
    const double inf = std::numeric_limits<double>::infinity();
    check_range(r, n, path, fits ? static_cast<double>(v) : (n.scalar[0] == '-' ? -inf : inf), limited);
    return static_cast<int>(v);
  }
};

template <>
struct Read<std::uint64_t> {
  // `range` (if any) must lie within [0, 2^53], where doubles are exact.
  static std::uint64_t from(const Reader& r, const Node& n, const std::string& path, const Range& range) {
    if (!is_plain_scalar(n) || !integer_syntax(n.scalar) || n.scalar[0] == '-')
      fail_expected(r, n, path, "a non-negative integer");
    const std::string_view s = n.scalar[0] == '+' ? std::string_view(n.scalar).substr(1) : n.scalar;
    std::uint64_t v = 0;
    if (std::from_chars(s.data(), s.data() + s.size(), v).ec != std::errc())
      r.src.fail(n.loc, in_quotes(path) + " must be in [0, " +
                            std::to_string(std::numeric_limits<std::uint64_t>::max()) + "], got " +
                            printable(n.scalar));
    if (v > (std::uint64_t{1} << 53)) {
      if (std::isfinite(range.hi)) check_range(r, n, path, std::numeric_limits<double>::infinity(), range);
    } else {
      check_range(r, n, path, static_cast<double>(v), range);
    }
    return v;
  }
};

template <>
struct Read<bool> {
  static bool from(const Reader& r, const Node& n, const std::string& path, const Range&) {
    // YAML 1.2 core booleans only (not yes/no/on/off).
    static const char* const yes[] = {"true", "True", "TRUE"};
    static const char* const no[] = {"false", "False", "FALSE"};
    if (is_plain_scalar(n)) {
      for (const char* w : yes)
        if (n.scalar == w) return true;
      for (const char* w : no)
        if (n.scalar == w) return false;
    }
    fail_expected(r, n, path, "a boolean (true or false)");
  }
};

template <>
struct Read<std::string> {
  static std::string from(const Reader& r, const Node& n, const std::string& path, const Range&) {
    if (n.kind != Node::Kind::Scalar) fail_expected(r, n, path, "a string");
    // A NUL would cut a path (or a name) short where the C library reads it.
    if (n.scalar.find('\0') != std::string::npos)
      r.src.fail(n.loc, "a NUL byte (\\0) in " + in_quotes(path) + " is not allowed");
    return n.scalar;
  }
};

template <>
struct Read<Vec2> {
  static Vec2 from(const Reader& r, const Node& n, const std::string& path, const Range& range) {
    if (n.kind != Node::Kind::List) fail_expected(r, n, path, "a point [x, y]");
    if (n.items.size() != 2)
      r.src.fail(n.loc, "expected a point [x, y] for " + in_quotes(path) + ", got a list of " +
                            std::to_string(n.items.size()));
    return {read<double>(r, n.items[0], child(path, 0), range), read<double>(r, n.items[1], child(path, 1), range)};
  }
};

template <class T>
struct Read<std::vector<T>> {
  static std::vector<T> from(const Reader& r, const Node& n, const std::string& path, const Range& range) {
    if (n.kind != Node::Kind::List) fail_expected(r, n, path, "a list");
    std::vector<T> out;
    for (std::size_t i = 0; i < n.items.size(); ++i) out.push_back(read<T>(r, n.items[i], child(path, i), range));
    return out;
  }
};

// One map of the scenario: rejects unknown keys up front, then reads keys by type.
// An absent section reads as an empty map located at its parent.
class MapReader {
 public:
  // Called for a key not in `keys`; may throw a more specific message.
  using UnknownKeyHook = std::function<void(const std::string& key, const Loc& loc)>;

  MapReader(const Reader& r, const Node* node, Loc absent_loc, std::string path, std::vector<std::string> keys,
            const UnknownKeyHook& hook = {})
      : r_(r), node_(node), loc_(node ? node->loc : absent_loc), path_(std::move(path)), keys_(std::move(keys)) {
    if (!node_) return;
    if (node_->kind != Node::Kind::Map) {
      if (path_.empty()) r_.src.fail(loc_, "expected a map of sections at the top level, got " + describe(*node_));
      fail_expected(r_, *node_, path_, "a map");
    }
    for (const auto& e : node_->entries) {
      if (std::find(keys_.begin(), keys_.end(), e.key) != keys_.end()) continue;
      if (hook) hook(e.key, e.key_loc);
      // A scenario's key is named by its path alone (what --set takes); another
      // document's top-level key by the document too ("in the sweep").
      const std::string in = path_.empty() && r_.src.document() != Document::Scenario
                                 ? std::string(" in ") + r_.src.document_name()
                                 : std::string();
      const auto near = closest_match(e.key, keys_);
      r_.src.fail(e.key_loc, "unknown key " + in_quotes(child(path_, e.key)) + in +
                                 (near ? "; did you mean '" + *near + "'?" : "; valid keys: " + join(keys_)));
    }
  }
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  const std::string& path() const { return path_; }
  std::string path(std::string_view key) const { return child(path_, key); }
  const Reader& reader() const { return r_; }
  const Node* find(std::string_view key) const { return node_ ? node_->find(key) : nullptr; }
  // Where the key's value is, or the map (or its absent section's parent) if not given.
  Loc loc() const { return loc_; }
  Loc loc(std::string_view key) const {
    const Node* n = find(key);
    return n ? n->loc : loc_;
  }

  // Reads the key into `out` if present (else `out` keeps its default). Returns whether present.
  template <class T>
  bool get(std::string_view key, T& out, const Range& range = Range::any()) const {
    const Node* n = find(key);
    if (!n) return false;
    out = read<T>(r_, *n, path(key), range);
    return true;
  }
  // Reads one of a fixed set of named values (an enum, named by `name_of`).
  template <class E>
  bool get_choice(std::string_view key, E& out, const std::vector<E>& values, const char* (*name_of)(E)) const {
    const Node* n = find(key);
    if (!n) return false;
    const std::string given = read<std::string>(r_, *n, path(key));
    std::vector<std::string> names;
    for (E v : values) {
      if (given == name_of(v)) {
        out = v;
        return true;
      }
      names.emplace_back(name_of(v));
    }
    const auto near = closest_match(given, names);
    r_.src.fail(n->loc, "unknown value " + in_quotes(given) + " for " + in_quotes(path(key)) +
                            (near ? "; did you mean '" + *near + "'?" : "; valid values: " + join(names)));
  }
  // A key that must be given; `context` completes the message.
  const Node& need(std::string_view key, const std::string& context) const {
    const Node* n = find(key);
    if (!n) r_.src.fail(loc_, "missing required key " + in_quotes(path(key)) + context);
    return *n;
  }
  // A nested section.
  MapReader section(std::string_view key, std::vector<std::string> keys) const {
    return MapReader(r_, find(key), loc_, path(key), std::move(keys));
  }
  // A list that must have between min and max items.
  const Node* list(std::string_view key, std::size_t min, std::size_t max) const {
    const Node* n = find(key);
    return n ? &read_list(r_, *n, path(key), min, max) : nullptr;
  }
  [[noreturn]] void fail(const Loc& loc, const std::string& msg) const { r_.src.fail(loc, msg); }

 private:
  const Reader& r_;
  const Node* node_;
  Loc loc_;
  std::string path_;
  std::vector<std::string> keys_;
};

// Names of the scenario, its layouts and a sweep end up in folder and file names: 1 to
// kMaxNameLength characters from [A-Za-z0-9_.-], not '.' or '..'.
bool is_name_char(char c);
bool is_name(std::string_view name);

void check_name(const Reader& r, const Loc& loc, const std::string& path, const std::string& name);

// Rejects duplicate items of the list under `key` (by `same`), at the later one.
template <class T, class Same>
void check_distinct(const MapReader& m, std::string_view key, const std::vector<T>& v, Same same) {
  if (!m.find(key)) return;  // the default
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (same(v[i], v[j]))
        m.fail(m.find(key)->items[i].loc, in_quotes(child(m.path(key), i)) + " repeats " +
                                              in_quotes(child(m.path(key), j)) + "; list each value once");
}

}  // namespace amm::scenario_detail
