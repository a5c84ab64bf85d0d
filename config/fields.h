// Field tables: each config struct's keys, read and written through one table, so the
// loader and to_yaml() cannot disagree about a key.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "config/reader.h"
#include "config/text.h"
#include "core/geometry.h"

namespace amm::scenario_detail {

// A member that is one of a fixed set of named values (an enum).
template <class S>
struct Choice {
  std::function<void(const MapReader&, std::string_view key, S&)> read;
  std::function<std::string(const S&)> write;
};

template <class S, class E>
Choice<S> choice(E S::*member, std::vector<E> values, const char* (*name_of)(E)) {
  return {[=](const MapReader& m, std::string_view key, S& s) { m.get_choice(key, s.*member, values, name_of); },
          [=](const S& s) { return std::string(name_of(s.*member)); }};
}

template <class S>
struct Field {
  std::string key;
  std::variant<double S::*, int S::*, bool S::*, std::uint64_t S::*, std::string S::*, Vec2 S::*, Choice<S>> member;
  Range range = Range::any();  // numbers; element-wise for points
  // false for a key added after results were pinned: at its default it is left out of
  // the text the stage and model hashes read (hashed_yaml()), so adding it changed no
  // hash of an existing scenario.
  bool hashed_at_default = true;
};

template <class S>
using Fields = std::vector<Field<S>>;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

template <class S>
std::vector<std::string> keys_of(const Fields<S>& fields, std::vector<std::string> extra = {}) {
  std::vector<std::string> keys;
  for (const auto& f : fields) keys.push_back(f.key);
  keys.insert(keys.end(), extra.begin(), extra.end());
  return keys;
}

template <class S>
void read_fields(const MapReader& m, S& s, const Fields<S>& fields) {
  for (const auto& f : fields)
    std::visit(Overloaded{[&](const Choice<S>& c) { c.read(m, f.key, s); },
                          [&](auto member) { m.get(f.key, s.*member, f.range); }},
               f.member);
}

inline std::string yaml_value(double v) { return format_number(v); }
inline std::string yaml_value(int v) { return std::to_string(v); }
inline std::string yaml_value(bool v) { return v ? "true" : "false"; }
inline std::string yaml_value(std::uint64_t v) { return std::to_string(v); }
inline std::string yaml_value(const std::string& v) { return yaml_string(v); }
inline std::string yaml_value(Vec2 v) { return yaml_point(v); }

// `hashed`: leave out the keys not hashed_at_default that hold their default (S{}'s value).
template <class S>
void write_fields(std::string& y, const std::string& indent, const S& s, const Fields<S>& fields, bool hashed = false) {
  for (const auto& f : fields) {
    auto value_of = [&](const S& of) {
      return std::visit(Overloaded{[&](const Choice<S>& c) { return c.write(of); },
                                   [&](auto member) {
                                     // A member of a type larger than S cannot be one of S's:
                                     // never visited, and GCC 12 warns (-Warray-bounds) on the
                                     // read that the variant instantiates for it anyway.
                                     using T = std::remove_cvref_t<decltype(of.*member)>;
                                     if constexpr (sizeof(T) > sizeof(S)) {
                                       return std::string();
                                     } else {
                                       return yaml_value(of.*member);
                                     }
                                   }},
                        f.member);
    };
    const std::string value = value_of(s);
    if constexpr (std::is_default_constructible_v<S>) {
      if (hashed && !f.hashed_at_default && value == value_of(S{})) continue;
    }
    y += indent + f.key + ": " + value + "\n";
  }
}

}  // namespace amm::scenario_detail
