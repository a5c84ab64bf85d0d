// The YAML tree of a scenario or a sweep file: yaml-cpp's event parser builds our own
// small tree (the one tree type; config/reader.h reads it).
//
// Promise: every node carries its location (a file line/column, or the index of the
// --set override it came from). Building our own tree lets us reject duplicate keys,
// cap nesting depth and node count (yaml-cpp recurses per level), and report every
// error at the exact node. yaml-cpp stays out of this header.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/scenario.h"
#include "config/source.h"

namespace amm::scenario_detail {

struct Node {
  enum class Kind { Null, Scalar, List, Map };
  struct Entry;

  Kind kind = Kind::Null;
  bool plain = true;  // scalar: unquoted (may be a number/boolean), else a string
  std::string scalar;
  std::vector<Node> items;     // list
  std::vector<Entry> entries;  // map, in file order, keys unique
  Loc loc;

  const Node* find(std::string_view key) const;
  Node* find(std::string_view key) { return const_cast<Node*>(std::as_const(*this).find(key)); }
  std::size_t size_in_nodes() const;
};

struct Node::Entry {
  std::string key;
  Loc key_loc;
  Node value;
};

bool is_bool_word(std::string_view s);
// What a node is, for "expected X, got Y" messages.
std::string describe(const Node& n);

// Parses one YAML document. `override_index` < 0: the scenario text; else that --set
// value (then `base_path` is the key path it is assigned to, for messages).
Node parse_yaml(const std::string& text, const Source& src, int override_index, const std::string& base_path);

}  // namespace amm::scenario_detail
