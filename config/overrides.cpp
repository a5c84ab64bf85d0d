#include "config/overrides.h"

#include <algorithm>
#include <vector>

#include "core/text.h"

namespace amm::scenario_detail {

void apply_override(Node& root, const std::string& text, int index, const Source& src) {
  Loc here;
  here.override_index = index;
  const auto eq = text.find('=');
  if (eq == std::string::npos) src.fail(here, "expected KEY.PATH=VALUE (no '=')");
  const std::string path(trim(std::string_view(text).substr(0, eq)));
  if (path.empty()) src.fail(here, "empty key path before '='");
  std::vector<std::string> segments;
  for (auto seg : split(path, '.')) {
    if (seg.empty()) src.fail(here, "empty segment in key path " + in_quotes(path));
    segments.emplace_back(seg);
  }
  Node value = parse_yaml(text.substr(eq + 1), src, index, path);  // every node located at the override

  auto new_map = [&] {
    Node m;
    m.kind = Node::Kind::Map;
    m.loc = here;
    return m;
  };
  if (root.kind == Node::Kind::Null) root = new_map();

  Node* cur = &root;
  std::string at;  // path of *cur
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string& seg = segments[i];
    const bool last = i + 1 == segments.size();
    // A layout given by its type name is addressed by key through its map form.
    if (cur->kind == Node::Kind::Scalar && segments[0] == "layouts" && i == 2) {
      Node m = new_map();
      m.loc = cur->loc;
      m.entries.push_back({"type", cur->loc, std::move(*cur)});
      *cur = std::move(m);
    }
    Node* next = nullptr;
    if (cur->kind == Node::Kind::Map) {
      next = cur->find(seg);
      if (!next) {
        cur->entries.push_back({seg, here, last ? Node{} : new_map()});
        next = &cur->entries.back().value;
      }
    } else if (cur->kind == Node::Kind::List) {
      const bool digits = !seg.empty() && seg.size() <= 9 &&
                          std::all_of(seg.begin(), seg.end(), [](char c) { return c >= '0' && c <= '9'; });
      if (!digits) src.fail(here, in_quotes(at) + " is a list; expected an item index, got " + in_quotes(seg));
      const auto k = static_cast<std::size_t>(std::stoul(seg));
      if (k >= cur->items.size())
        src.fail(here, "index " + seg + " is out of range for " + in_quotes(at) + " (it has " +
                           std::to_string(cur->items.size()) + (cur->items.size() == 1 ? " item)" : " items)"));
      next = &cur->items[k];
    } else {
      src.fail(here, "cannot set " + in_quotes(path) + ": " +
                         (at.empty() ? std::string("the scenario") : in_quotes(at)) + " is " + describe(*cur) +
                         ", not a map or a list");
    }
    at = child(at, seg);
    if (last) {
      *next = std::move(value);
    } else if (next->kind == Node::Kind::Null) {
      *next = new_map();
    }
    cur = next;
  }
}

}  // namespace amm::scenario_detail
