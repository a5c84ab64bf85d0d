// The names of an enum's values, kept in one table per enum: the name of a value, the
// value of a name, and the list of names for an error message.
//
// Promise: a table lists each value once; name_of() returns "?" for a value the table
// does not list (a cast from a bad integer), value_of() nullopt for an unknown name.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace amm {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

template <class E, std::size_t N>
const char* name_of(const EnumName<E> (&table)[N], E value) {
  for (const EnumName<E>& e : table) {
    if (e.value == value) return e.name;
  }
  return "?";
}

template <class E, std::size_t N>
std::optional<E> value_of(const EnumName<E> (&table)[N], std::string_view name) {
  for (const EnumName<E>& e : table) {
    if (name == e.name) return e.value;
  }
  return std::nullopt;
}

// "a", "a or b", "a, b or c".
template <class E, std::size_t N>
std::string names_list(const EnumName<E> (&table)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += table[i].name;
  }
  return out;
}

}  // namespace amm
