#include "config/yaml_tree.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <cctype>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>

#include "config/limits.h"

namespace amm::scenario_detail {

const Node* Node::find(std::string_view key) const {
  for (const auto& e : entries)
    if (e.key == key) return &e.value;
  return nullptr;
}

std::size_t Node::size_in_nodes() const {
  std::size_t n = 1;
  for (const auto& i : items) n += i.size_in_nodes();
  for (const auto& e : entries) n += 1 + e.value.size_in_nodes();
  return n;
}

bool is_bool_word(std::string_view s) {
  static const char* const words[] = {"true", "false", "yes", "no", "on", "off", "y", "n"};
  for (const char* w : words) {
    if (s.size() != std::strlen(w)) continue;
    bool eq = true;
    for (std::size_t i = 0; i < s.size(); ++i) eq = eq && std::tolower(static_cast<unsigned char>(s[i])) == w[i];
    if (eq) return true;
  }
  return false;
}

std::string describe(const Node& n) {
  switch (n.kind) {
    case Node::Kind::Null: return "null";
    case Node::Kind::List: return "a list";
    case Node::Kind::Map: return "a map";
    case Node::Kind::Scalar: break;
  }
  if (!n.plain) return "string " + in_quotes(n.scalar);
  if (is_bool_word(n.scalar)) return "boolean " + in_quotes(n.scalar);
  return in_quotes(n.scalar);
}

namespace {

// Builds a Node tree from yaml-cpp parser events.
class TreeBuilder final : public YAML::EventHandler {
 public:
  TreeBuilder(const Source& src, int override_index, std::string base_path)
      : src_(src), override_index_(override_index), base_path_(std::move(base_path)) {}

  std::optional<Node>& root() { return root_; }
  bool started() const { return started_; }
  const Loc& document_loc() const { return doc_loc_; }

  void OnDocumentStart(const YAML::Mark& m) override {
    started_ = true;
    doc_loc_ = loc(m);
  }
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override {
    Node n;
    n.loc = loc(m);
    finish(std::move(n), anchor);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    if (it == anchors_.end()) src_.fail(loc(m), "an alias refers to an anchor that is not complete here");
    count(m, it->second.size_in_nodes());
    finish(it->second, 0, /*counted=*/true);
  }
  void OnScalar(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor, const std::string& value) override {
    check_tag(m, tag);
    Node n;
    n.kind = Node::Kind::Scalar;
    n.plain = tag == "?";
    n.scalar = value;
    n.loc = loc(m);
    finish(std::move(n), anchor);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(m, tag, anchor, Node::Kind::List);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(m, tag, anchor, Node::Kind::Map);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    Node node;
    YAML::anchor_t anchor = 0;
    std::string path;
    bool have_key = false;
    std::string key;
    Loc key_loc;
    std::map<std::string, Loc> keys;  // map: the keys so far, for duplicates
  };

  Loc loc(const YAML::Mark& m) const {
    Loc l;
    if (m.line >= 0 && m.column >= 0) {
      l.line = m.line + 1;
      l.col = m.column + 1;
    }
    l.override_index = override_index_;
    return l;
  }

  void check_tag(const YAML::Mark& m, const std::string& tag) const {
    if (tag != "?" && tag != "!") src_.fail(loc(m), "YAML tags are not supported (got " + in_quotes(tag) + ")");
  }

  void count(const YAML::Mark& m, std::size_t n) {
    nodes_ += n;
    if (nodes_ > kMaxNodes)
      src_.fail(loc(m), "too many YAML nodes (more than " + std::to_string(kMaxNodes) + ", aliases expanded)");
  }

  // The dotted path of the node about to be added.
  std::string next_path() const {
    if (stack_.empty()) return base_path_;
    const Frame& f = stack_.back();
    if (f.node.kind == Node::Kind::List) return child(f.path, f.node.items.size());
    return f.have_key ? child(f.path, f.key) : f.path;
  }

  void open(const YAML::Mark& m, const std::string& tag, YAML::anchor_t anchor, Node::Kind kind) {
    check_tag(m, tag);
    if (stack_.size() >= kMaxDepth)
      src_.fail(loc(m), "YAML nesting is deeper than " + std::to_string(kMaxDepth) + " levels");
    count(m, 1);
    Frame f;
    f.node.kind = kind;
    f.node.loc = loc(m);
    f.anchor = anchor;
    f.path = next_path();
    stack_.push_back(std::move(f));
  }

  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    finish(std::move(f.node), f.anchor, /*counted=*/true);
  }

  void finish(Node n, YAML::anchor_t anchor, bool counted = false) {
    if (!counted) {
      nodes_ += 1;
      if (nodes_ > kMaxNodes) src_.fail(n.loc, "too many YAML nodes (more than " + std::to_string(kMaxNodes) + ")");
    }
    if (anchor != 0) anchors_[anchor] = n;
    if (stack_.empty()) {
      root_ = std::move(n);
      return;
    }
    Frame& f = stack_.back();
    if (f.node.kind == Node::Kind::List) {
      f.node.items.push_back(std::move(n));
    } else if (!f.have_key) {
      const std::string path = f.path;
      if (n.kind != Node::Kind::Scalar || !n.plain)  // docs: map keys are plain scalars
        src_.fail(n.loc, "a key in " + (path.empty() ? std::string(src_.document_name()) : in_quotes(path)) +
                             " must be a plain name, got " + describe(n));
      if (const auto seen = f.keys.find(n.scalar); seen != f.keys.end()) {
        const Loc& first = seen->second;
        src_.fail(n.loc, "duplicate key " + in_quotes(child(path, n.scalar)) +
                             (first.override_index < 0 ? " (first given at line " + std::to_string(first.line) +
                                                             ", column " + std::to_string(first.col) + ")"
                                                       : ""));
      }
      f.keys.emplace(n.scalar, n.loc);
      f.have_key = true;
      f.key = std::move(n.scalar);
      f.key_loc = n.loc;
    } else {
      // yaml-cpp marks an empty value at the next token (often the next line); the key
      // is where the user looks.
      if (n.kind == Node::Kind::Null && n.loc.line > f.key_loc.line) n.loc = f.key_loc;
      f.node.entries.push_back({std::move(f.key), f.key_loc, std::move(n)});
      f.have_key = false;
    }
  }

  const Source& src_;
  int override_index_;
  std::string base_path_;
  std::vector<Frame> stack_;
  std::optional<Node> root_;
  std::map<YAML::anchor_t, Node> anchors_;
  std::size_t nodes_ = 0;
  bool started_ = false;
  Loc doc_loc_;
};

}  // namespace

Node parse_yaml(const std::string& text, const Source& src, int override_index, const std::string& base_path) {
  Loc whole;
  whole.override_index = override_index;
  if (text.size() > kMaxInputBytes)
    src.fail(whole, "the YAML text is larger than " + std::to_string(kMaxInputBytes) + " bytes");
  std::istringstream in(text);
  try {
    YAML::Parser parser(in);
    TreeBuilder builder(src, override_index, base_path);
    parser.HandleNextDocument(builder);
    Node root;
    if (builder.root()) root = std::move(*builder.root());
    if (!builder.started() || root.kind == Node::Kind::Null) root.loc = builder.document_loc();
    root.loc.override_index = override_index;
    TreeBuilder rest(src, override_index, base_path);
    if (parser.HandleNextDocument(rest))
      src.fail(rest.document_loc(), "expected a single YAML document, found another one here");
    return root;
  } catch (const YAML::Exception& e) {
    Loc l = whole;
    if (!e.mark.is_null()) {
      l.line = e.mark.line + 1;
      l.col = e.mark.column + 1;
    }
    src.fail(l, (override_index < 0 ? "YAML syntax error: " : "invalid YAML value: ") + e.msg);
  }
}

}  // namespace amm::scenario_detail
