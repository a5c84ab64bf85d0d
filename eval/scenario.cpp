// The strict scenario loader. See docs/SCENARIOS.md for the format.
//
// How it works:
//   1. The text is parsed with yaml-cpp's event parser into our own small tree (Node),
//      where every node carries its location: a file line/column, or the index of the
//      --set override it came from. Building our own tree lets us reject duplicate keys,
//      cap nesting depth and node count (yaml-cpp recurses per level), and report every
//      error at the exact node.
//   2. Overrides are parsed the same way and spliced into the tree.
//   3. The tree is validated through one typed accessor layer (MapReader::get<T> with a
//      Range) that fills the module config structs. Each struct's keys live in one
//      field table that both the reader and to_yaml() walk.
#include "eval/scenario.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>

#include "core/atomic_file.h"
#include "core/text.h"
#include "eval/method.h"
#include "eval/ransac_def.h"

namespace amm {

namespace fs = std::filesystem;

namespace {

// ----------------------------------------------------------------------------------
// Limits (documented in docs/SCENARIOS.md).

constexpr std::size_t kMaxInputBytes = 1 << 20;  // a scenario file or one --set value
constexpr std::size_t kMaxDepth = 64;            // YAML nesting levels
constexpr std::size_t kMaxNodes = 100000;        // YAML nodes, aliases expanded
constexpr std::size_t kMaxNameLength = 64;
constexpr std::size_t kMaxLayouts = 64;
constexpr std::size_t kMaxMethods = 64;
constexpr int kMaxSeeds = 1000;  // replicates of one run
constexpr double kMaxCoordinate = 1e5;  // m; Box2D works in 32-bit floats
constexpr double kMaxLength = 1e5;      // m; radius, spacing
constexpr double kMaxPoleRadius = 100;  // m; pole and robot radius
constexpr double kMaxRange = 1e4;       // m; ORF max_range
constexpr double kMaxCircularCount = 1e6;
constexpr double kMaxPrototypePoles = 1e7;
constexpr double kMaxTotalPoles = 2e9;  // over all environments of one layout
constexpr std::size_t kMaxTranslationSteps = 100;
constexpr std::size_t kMaxRotations = 360;
constexpr double kMaxActions = 100000;
constexpr double kMinBytesPerCsvPole = 4;  // "x,y\n": upper bound on a CSV's poles
constexpr double kMaxTrainingSteps = 1e8;  // learned methods: each step may add a memory item
// Work budgets (docs/SCENARIOS.md, "Size limits"; docs/RELIABILITY.md).
constexpr double kMaxFreeSamplesPerScan = 1e7;  // rays * max_range / free_resolution
constexpr double kMaxRunSteps = 1e8;            // episode steps of a whole run
constexpr double kMaxRunFreeSamples = 1e12;     // free-space samples of a whole run
constexpr double kMaxCsvBytes = static_cast<double>(kMaxPoleCsvBytes);  // a file layout

// ----------------------------------------------------------------------------------
// Text helpers.

// Messages are one line: control characters are escaped, long values clipped.
std::string printable(std::string_view s, std::size_t max = 60) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (out.size() >= max) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string in_quotes(std::string_view s) {
  std::string out(1, '\'');
  out += printable(s);
  out += '\'';
  return out;
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

// Shortest text that reads back as exactly `v`.
std::string format_number(double v) {
  if (v == 0) return std::signbit(v) ? "-0" : "0";
  if (v == std::trunc(v) && std::fabs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string child(const std::string& path, std::size_t index) { return child(path, std::to_string(index)); }

// ----------------------------------------------------------------------------------
// Locations and errors.

struct Loc {
  int line = 1, col = 1;    // 1-based, in the scenario text
  int override_index = -1;  // >= 0: the node came from that --set override
};

// Names locations in messages and throws.
class Source {
 public:
  Source(std::string origin, const std::vector<std::string>& overrides)
      : origin_(std::move(origin)), overrides_(overrides) {}
  const std::string& origin() const { return origin_; }

  std::string where(const Loc& loc) const {
    if (loc.override_index >= 0)
      return "--set " + printable(overrides_[static_cast<std::size_t>(loc.override_index)], 200);
    return printable(origin_, 400) + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.col);
  }
  [[noreturn]] void fail(const Loc& loc, const std::string& msg) const {
    throw ScenarioError(printable(where(loc) + ": " + msg, 2000));
  }
  [[noreturn]] void fail_file(const std::string& msg) const {
    throw ScenarioError(printable(origin_ + ": " + msg, 2000));
  }

 private:
  std::string origin_;
  const std::vector<std::string>& overrides_;
};

// Of several nodes that together break a rule, the one to blame: the latest override
// among them, else the last one in the file (the value that made the set inconsistent).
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

// ----------------------------------------------------------------------------------
// The YAML tree.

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

// What a node is, for "expected X, got Y" messages.
std::string describe(const Node& n) {
  switch (n.kind) {
    case Node::Kind::Null:
      return "null";
    case Node::Kind::List:
      return "a list";
    case Node::Kind::Map:
      return "a map";
    case Node::Kind::Scalar:
      break;
  }
  if (!n.plain) return "string " + in_quotes(n.scalar);
  if (is_bool_word(n.scalar)) return "boolean " + in_quotes(n.scalar);
  return in_quotes(n.scalar);
}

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
        src_.fail(n.loc, "a key in " + (path.empty() ? std::string("the scenario") : in_quotes(path)) +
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

// Parses one YAML document. `override_index` < 0: the scenario text; else that --set
// value (then `base_path` is the key path it is assigned to, for messages).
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

// ----------------------------------------------------------------------------------
// Overrides.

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

// ----------------------------------------------------------------------------------
// The typed accessor layer.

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

const Range kCoordinate = Range::closed(-kMaxCoordinate, kMaxCoordinate);
const Range kUnit = Range::closed(0, 1);
const Range kNonNegative = Range::at_least(0);

struct Reader {
  const Source& src;
  const fs::path& base_dir;
};

[[noreturn]] void fail_expected(const Reader& r, const Node& n, const std::string& path, const char* what) {
  r.src.fail(n.loc, std::string("expected ") + what + " for " + in_quotes(path) + ", got " + describe(n));
}

void check_range(const Reader& r, const Node& n, const std::string& path, double v, const Range& range) {
  if (!range.contains(v))
    r.src.fail(n.loc, in_quotes(path) + " must be " + range.describe() + ", got " + printable(n.scalar));
}

bool is_plain_scalar(const Node& n) { return n.kind == Node::Kind::Scalar && n.plain; }

bool integer_syntax(std::string_view s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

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
      const auto near = closest_match(e.key, keys_);
      r_.src.fail(e.key_loc, "unknown key " + in_quotes(child(path_, e.key)) +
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
    if (!n) return nullptr;
    if (n->kind != Node::Kind::List) fail_expected(r_, *n, path(key), "a list");
    if (n->items.size() < min || n->items.size() > max)
      r_.src.fail(n->loc, in_quotes(path(key)) + " must have " +
                              (min == max ? std::to_string(min)
                                          : "between " + std::to_string(min) + " and " + std::to_string(max)) +
                              " items, got " + std::to_string(n->items.size()));
    return n;
  }
  [[noreturn]] void fail(const Loc& loc, const std::string& msg) const { r_.src.fail(loc, msg); }

 private:
  const Reader& r_;
  const Node* node_;
  Loc loc_;
  std::string path_;
  std::vector<std::string> keys_;
};

// Names of the scenario and its layouts end up in folder and file names.
bool is_name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
}

void check_name(const Reader& r, const Loc& loc, const std::string& path, const std::string& name) {
  const bool ok = !name.empty() && name.size() <= kMaxNameLength && name != "." && name != ".." &&
                  std::all_of(name.begin(), name.end(), is_name_char);
  if (!ok)
    r.src.fail(loc, in_quotes(path) + " must be 1 to " + std::to_string(kMaxNameLength) +
                        " characters from [A-Za-z0-9_.-] (not '.' or '..'), got " + in_quotes(name));
}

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

// ----------------------------------------------------------------------------------
// Writing helpers.

std::string yaml_string(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string yaml_point(Vec2 p) {
  std::string out(1, '[');
  out += format_number(p.x);
  out += ", ";
  out += format_number(p.y);
  out += ']';
  return out;
}

template <class T, class F>
std::string yaml_list(const std::vector<T>& v, F format) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format(v[i]);
  return out + "]";
}

// ----------------------------------------------------------------------------------
// Field tables: each config struct's keys, read and written through one table, so the
// loader and to_yaml() cannot disagree about a key.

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

std::string yaml_value(double v) { return format_number(v); }
std::string yaml_value(int v) { return std::to_string(v); }
std::string yaml_value(bool v) { return v ? "true" : "false"; }
std::string yaml_value(std::uint64_t v) { return std::to_string(v); }
std::string yaml_value(const std::string& v) { return yaml_string(v); }
std::string yaml_value(Vec2 v) { return yaml_point(v); }

template <class S>
void write_fields(std::string& y, const std::string& indent, const S& s, const Fields<S>& fields) {
  for (const auto& f : fields) {
    const std::string value = std::visit(
        Overloaded{[&](const Choice<S>& c) { return c.write(s); }, [&](auto member) { return yaml_value(s.*member); }},
        f.member);
    y += indent + f.key + ": " + value + "\n";
  }
}

// ----------------------------------------------------------------------------------
// The schema (docs/SCENARIOS.md documents every key).

const Fields<LayoutDef>& layout_common_fields() {  // besides `type`
  static const Fields<LayoutDef> f = {
      {"name", &LayoutDef::name},
      {"pole_radius", &LayoutDef::pole_radius, Range::positive(kMaxPoleRadius)},
  };
  return f;
}

struct LayoutTypeInfo {
  LayoutType type;
  const char* name;
  Fields<LayoutDef> fields;  // this type's own keys
};

const std::vector<LayoutTypeInfo>& layout_types() {
  static const std::vector<LayoutTypeInfo> types = {
      {LayoutType::Circular,
       "circular",
       {{"center", &LayoutDef::center, kCoordinate},
        {"radius", &LayoutDef::radius, Range::positive(kMaxLength)},
        {"count", &LayoutDef::count, Range::closed(1, kMaxCircularCount)}}},
      {LayoutType::Road,
       "road",
       {{"start", &LayoutDef::road_start, kCoordinate},
        {"end_x", &LayoutDef::road_end_x, kCoordinate},
        {"spacing", &LayoutDef::spacing, Range::positive(kMaxLength)}}},
      {LayoutType::Rectangular,
       "rectangular",
       {{"min", &LayoutDef::rect_min, kCoordinate},
        {"max", &LayoutDef::rect_max, kCoordinate},
        {"spacing", &LayoutDef::spacing, Range::positive(kMaxLength)}}},
      {LayoutType::File, "file", {{"path", &LayoutDef::file}}},  // resolved by the loader
  };
  return types;
}

const Fields<DomainShiftDef>& domain_shift_fields() {
  static const Fields<DomainShiftDef> f = {
      {"train_environments", &DomainShiftDef::train_environments, Range::closed(1, 100000)},
      {"test_environments", &DomainShiftDef::test_environments, Range::closed(1, 100000)},
      {"train_change_fraction", &DomainShiftDef::train_change_fraction, kUnit},
      {"test_change_fraction", &DomainShiftDef::test_change_fraction, kUnit},
      {"appearance_probability", &DomainShiftDef::appearance_probability, kUnit},
  };
  return f;
}

const Fields<RobotDef>& robot_fields() {  // and the sections orf, odometry
  static const Fields<RobotDef> f = {{"radius", &RobotDef::radius, Range::positive(kMaxPoleRadius)}};
  return f;
}

const Fields<RangeFinderDef>& orf_fields() {
  static const Fields<RangeFinderDef> f = {
      {"rays", &RangeFinderDef::rays, Range::closed(1, 36000)},
      {"resolution_deg", &RangeFinderDef::resolution_deg, Range{0, 360, true, false}},
      {"max_range", &RangeFinderDef::max_range, Range::positive(kMaxRange)},
      {"range_noise", &RangeFinderDef::range_noise, Range::closed(0, kMaxRange)},
      {"dropout", &RangeFinderDef::dropout, Range::half_open(0, 1)},
  };
  return f;
}

const Fields<OdometryDef>& odometry_fields() {
  static const Fields<OdometryDef> f = {
      {"translation_noise", &OdometryDef::translation_noise, Range::closed(0, 10)},
      {"rotation_noise_deg", &OdometryDef::rotation_noise_deg, Range::closed(0, 360)},
  };
  return f;
}

const Fields<EpisodeDef>& episode_fields() {
  static const Fields<EpisodeDef> f = {
      {"steps", &EpisodeDef::steps, Range::closed(1, 100000)},
      {"start_attempts", &EpisodeDef::start_attempts, Range::closed(1, 100000000)},
      {"start_min_poles", &EpisodeDef::start_min_poles, Range::closed(1, 1000)},
  };
  return f;
}

// Perception: not keys are the local map's pole radius (the layout's), the ICS range (the
// ORF's) and the ICS mode (the method's); Scenario::episode_setup() fills them in.
const Fields<LocalMapDef>& local_map_fields() {
  static const Fields<LocalMapDef> f = {
      {"merge_radius", &LocalMapDef::merge_radius, Range::closed(0.001, 100)},
      {"cluster_gap", &LocalMapDef::cluster_gap, Range::positive(100)},
      {"free_resolution", &LocalMapDef::free_resolution, Range::closed(0.01, 10)},
  };
  return f;
}

const Fields<IcsDef>& ics_fields() {
  static const Fields<IcsDef> f = {
      {"axis_step_deg", &IcsDef::axis_step_deg, Range::closed(0.01, 180)},
      {"bin_size", &IcsDef::bin_size, Range::closed(0.01, 100)},
      {"origin_snap", &IcsDef::origin_snap, Range::closed(0, 100)},
      {"entropy_tolerance", &IcsDef::entropy_tolerance, Range::closed(0, 100)},
      {"bin_phases", &IcsDef::bin_phases, Range::closed(1, 16)},
      {"refine_axis", &IcsDef::refine_axis},
  };
  return f;
}

const Fields<DescriptorDef>& descriptor_fields() {
  static const Fields<DescriptorDef> f = {
      {"grid", &DescriptorDef::grid, Range::closed(1, 32)},
      {"cell", &DescriptorDef::cell, Range::positive(100)},
      {"projection_rows", &DescriptorDef::projection_rows, Range::closed(1, 1024)},
      {"fold", &DescriptorDef::fold, Range::closed(1, 32)},
      {"seed", &DescriptorDef::seed},
  };
  return f;
}

const Fields<PlaceClassesDef>& vpr_fields() {
  static const Fields<PlaceClassesDef> f = {
      {"classes", &PlaceClassesDef::classes, Range::closed(1, 1000000)},
      {"iterations", &PlaceClassesDef::iterations, Range::closed(0, 10000)},
      {"engine", choice(&PlaceClassesDef::engine, {PlaceEngine::KMajority, PlaceEngine::Faiss}, place_engine_name)},
      {"init", choice(&PlaceClassesDef::init, {PlaceInit::KMeansPlusPlus, PlaceInit::Random}, place_init_name)},
      {"max_descriptors", &PlaceClassesDef::max_descriptors, Range::closed(1, 10000000)},
  };
  return f;
}

const Fields<RrfDef>& rrf_fields() {
  static const Fields<RrfDef> f = {{"top", &RrfDef::top, Range::closed(1, kMaxRrfRank)}};
  return f;
}

const Fields<NnqlDef>& nnql_fields() {
  static const Fields<NnqlDef> f = {
      {"alpha", &NnqlDef::alpha, kUnit},
      {"gamma", &NnqlDef::gamma, kUnit},
      {"rho", &NnqlDef::rho, Range::closed(0, 64)},
      {"rho_insert", &NnqlDef::rho_insert, Range::closed(0, 64)},
      {"q0", &NnqlDef::q0, Range::closed(-1e9, 1e9)},
      {"epsilon_slope", &NnqlDef::epsilon_slope, Range::closed(0, 1e9)},
      {"epsilon_offset", &NnqlDef::epsilon_offset, Range{0, 1e9, true, false}},
      {"epochs", &NnqlDef::epochs, Range::closed(1, 1000)},
      {"fast_index", &NnqlDef::fast_index},
      {"unseen", choice(&NnqlDef::unseen, {NnqlUnseen::Q0, NnqlUnseen::ActionMean}, nnql_unseen_name)},
  };
  return f;
}

const Fields<LocalizationDef>& localization_fields() {  // and the section ransac
  static const Fields<LocalizationDef> f = {
      {"success_radius", &LocalizationDef::success_radius, Range::positive(1000)},
      {"dummy_maps", &LocalizationDef::dummy_maps, Range::closed(0, 100)},
      {"local_radius", &LocalizationDef::local_radius, Range::closed(0, 100000)},
      {"tracking", &LocalizationDef::tracking}};
  return f;
}

const Fields<RansacDef>& ransac_fields() {
  static_assert(std::is_same_v<std::size_t, std::uint64_t>, "max_pairs is read as a 64-bit integer");
  static const Fields<RansacDef> f = {
      {"inlier_radius", &RansacDef::inlier_radius, Range::closed(0.001, 100)},
      {"max_pair_length", &RansacDef::max_pair_length, Range::positive(10000)},
      {"min_pair_length", &RansacDef::min_pair_length, Range::positive(10000)},
      {"pair_tolerance", &RansacDef::pair_tolerance, Range::closed(0, 100)},
      {"max_pairs", &RansacDef::max_pairs, Range::closed(1, 1e9)},
      {"max_iterations", &RansacDef::max_iterations, Range::closed(1, 10000000)},
      {"stop_score", &RansacDef::stop_score, kUnit},
      {"confidence", &RansacDef::confidence, Range::open(0, 1)},
      {"refine_iterations", &RansacDef::refine_iterations, Range::closed(0, 100)},
      {"max_hypotheses", &RansacDef::max_hypotheses, Range::closed(1, 1000)},
      {"min_score", &RansacDef::min_score, kUnit},
      {"relative_score", &RansacDef::relative_score, kUnit},
      {"score_slack", &RansacDef::score_slack, Range::closed(0, 1000)},
      {"merge_distance", &RansacDef::merge_distance, Range::closed(0, 100000)},
      {"merge_angle_deg", &RansacDef::merge_angle_deg, Range::closed(0, 180)},
  };
  return f;
}

const Fields<OutputDef>& output_fields() {
  static const Fields<OutputDef> f = {
      {"dir", &OutputDef::dir},
      {"episodes", &OutputDef::episodes, Range::closed(0, 1000)},
      {"bootstrap_resamples", &OutputDef::bootstrap_resamples, Range::closed(100, 1000000)},
  };
  return f;
}

const std::vector<std::string> kTopKeys = {"name",    "seed",    "seeds",         "layouts", "domain_shift", "robot", "episode",
                                           "actions", "local_map",    "ics",     "descriptor",   "vpr",   "rrf",
                                           "nnql",    "localization", "methods", "output"};

// ----------------------------------------------------------------------------------
// Layouts.

const LayoutTypeInfo& type_info(LayoutType t) {
  for (const auto& i : layout_types())
    if (i.type == t) return i;
  return layout_types().front();
}

const LayoutTypeInfo& parse_layout_type(const Reader& r, const Node& n, const std::string& path) {
  const std::string name = read<std::string>(r, n, path);
  std::vector<std::string> names;
  for (const auto& i : layout_types()) {
    if (name == i.name) return i;
    names.emplace_back(i.name);
  }
  const auto near = closest_match(name, names);
  r.src.fail(n.loc, "unknown layout type " + in_quotes(name) + " for " + in_quotes(path) +
                        (near ? "; did you mean '" + *near + "'?" : "; valid types: " + join(names)));
}

struct LayoutRead {
  LayoutDef def;
  Loc loc;                    // the item
  Loc name_loc;               // its name (or the item)
  Loc size_loc;               // the value that sets its pole count
  double expected_poles = 0;  // upper estimate of the prototype's poles
};

std::string resolve_layout_file(const MapReader& m) {
  const Node& n = m.need("path", " for layout type 'file'");
  const std::string given = read<std::string>(m.reader(), n, m.path("path"));
  if (given.empty()) m.fail(n.loc, in_quotes(m.path("path")) + " must not be empty");
  std::error_code ec;
  fs::path p(given);
  if (p.is_relative()) p = m.reader().base_dir / p;
  fs::path abs = fs::absolute(p, ec);
  if (ec) m.fail(n.loc, "cannot resolve layout file " + in_quotes(given) + ": " + ec.message());
  abs = abs.lexically_normal();
  const std::string shown = in_quotes(abs.string());
  if (fs::is_directory(abs, ec)) m.fail(n.loc, "cannot read layout file " + shown + ": " + std::strerror(EISDIR));
  const fs::file_status st = fs::status(abs, ec);  // symlinks followed
  if (!ec && fs::exists(st) && !fs::is_regular_file(st))
    m.fail(n.loc, "cannot read layout file " + shown + ": not a regular file (a device, FIFO or socket)");
  if (!ec && fs::is_regular_file(st)) {
    const auto bytes = fs::file_size(abs, ec);
    if (!ec && static_cast<double>(bytes) > kMaxCsvBytes)
      m.fail(n.loc, "layout file " + shown + " is larger than " + format_number(kMaxCsvBytes) + " bytes");
  }
  errno = 0;
  std::FILE* f = std::fopen(abs.c_str(), "rb");
  if (!f) m.fail(n.loc, "cannot read layout file " + shown + ": " + std::strerror(errno));
  std::fclose(f);
  return abs.string();
}

// The cross-field rules of a layout, and its expected pole count.
void check_layout(const MapReader& m, LayoutRead& out) {
  const LayoutDef& d = out.def;
  switch (d.type) {
    case LayoutType::Circular:
      out.size_loc = m.loc("count");
      break;
    case LayoutType::Road:
      if (!(d.road_end_x > d.road_start.x))
        m.fail(blame({m.loc("start"), m.loc("end_x")}),
               in_quotes(m.path("end_x")) + " (" + format_number(d.road_end_x) + ") must be greater than start.x (" +
                   format_number(d.road_start.x) + ")");
      out.size_loc = blame({m.loc("start"), m.loc("end_x"), m.loc("spacing")});
      break;
    case LayoutType::Rectangular:
      if (!(d.rect_max.x > d.rect_min.x) || !(d.rect_max.y > d.rect_min.y))
        m.fail(blame({m.loc("min"), m.loc("max")}), in_quotes(m.path("max")) + " must be greater than " +
                                                        in_quotes(m.path("min")) + " in both x and y, got min " +
                                                        yaml_point(d.rect_min) + ", max " + yaml_point(d.rect_max));
      out.size_loc = blame({m.loc("min"), m.loc("max"), m.loc("spacing")});
      break;
    case LayoutType::File:
      out.size_loc = m.loc("path");
      break;
  }

  // The increment rule (r * spacing, r ~ U[0,1)) places on average 2 / spacing poles per
  // metre; a CSV has at most one pole per kMinBytesPerCsvPole bytes.
  switch (d.type) {
    case LayoutType::Circular:
      out.expected_poles = d.count;
      break;
    case LayoutType::Road:
      out.expected_poles = 2 * (d.road_end_x - d.road_start.x) / d.spacing + 1;
      break;
    case LayoutType::Rectangular:
      out.expected_poles = 2 * 2 * ((d.rect_max.x - d.rect_min.x) + (d.rect_max.y - d.rect_min.y)) / d.spacing + 1;
      break;
    case LayoutType::File: {
      std::error_code ec;
      const auto bytes = fs::file_size(d.file, ec);
      out.expected_poles = ec ? 1 : std::max(1.0, static_cast<double>(bytes) / kMinBytesPerCsvPole);
      break;
    }
  }
  if (d.type != LayoutType::File && !(out.expected_poles <= kMaxPrototypePoles))
    m.fail(out.size_loc, "layout " + in_quotes(d.name) + " would have about " +
                             format_number(std::round(out.expected_poles)) + " poles; the limit is " +
                             format_number(kMaxPrototypePoles) + " (increase spacing or shorten the layout)");
}

LayoutRead read_layout(const Reader& r, const Node& item, const std::string& path) {
  LayoutRead out;
  out.loc = out.name_loc = out.size_loc = item.loc;
  if (item.kind == Node::Kind::Scalar) {  // a type name: all defaults
    const LayoutTypeInfo& info = parse_layout_type(r, item, path);
    if (info.type == LayoutType::File)
      r.src.fail(item.loc, "layout type 'file' needs a 'path'; write " + in_quotes(path) +
                               " as a map: {type: file, path: poles.csv}");
    out.def.type = info.type;
    out.def.name = info.name;
    const MapReader none(r, nullptr, item.loc, path, {});
    check_layout(none, out);
    return out;
  }
  if (item.kind != Node::Kind::Map) fail_expected(r, item, path, "a layout type name or a map");

  const Node* type_node = item.find("type");
  if (!type_node)
    r.src.fail(item.loc,
               "missing required key " + in_quotes(child(path, "type")) + " (circular, road, rectangular or file)");
  const LayoutTypeInfo& info = parse_layout_type(r, *type_node, child(path, "type"));
  std::vector<std::string> keys = keys_of(layout_common_fields());  // type, name, pole_radius, own keys
  keys.insert(keys.begin(), "type");
  for (const auto& f : info.fields) keys.push_back(f.key);
  const auto other_type_key = [&](const std::string& key, const Loc& loc) {
    for (const auto& other : layout_types())
      for (const auto& f : other.fields)
        if (f.key == key)
          r.src.fail(loc, "key " + in_quotes(key) + " is not valid for layout type '" + info.name +
                              "'; valid keys: " + join(keys));
  };
  const MapReader m(r, &item, item.loc, path, keys, other_type_key);
  LayoutDef& d = out.def;
  d.type = info.type;
  d.name = info.name;
  read_fields(m, d, layout_common_fields());
  read_fields(m, d, info.fields);
  if (m.find("name")) {
    out.name_loc = m.loc("name");
    check_name(r, out.name_loc, m.path("name"), d.name);
  }
  if (d.type == LayoutType::File) d.file = resolve_layout_file(m);
  check_layout(m, out);
  return out;
}

// ----------------------------------------------------------------------------------
// The scenario.

Scenario parse_scenario(const Node& root, const Reader& r, const std::string& default_name) {
  Scenario s;
  s.name = default_name;
  const MapReader top(r, &root, root.loc, "", kTopKeys);

  if (top.get("name", s.name)) check_name(r, top.loc("name"), "name", s.name);
  top.get("seed", s.seed);
  top.get("seeds", s.seeds, Range::closed(1, kMaxSeeds));

  // layouts
  top.need("layouts", " (a list of layouts, e.g. [circular])");
  const Node& layouts = *top.list("layouts", 1, kMaxLayouts);
  std::vector<LayoutRead> read_layouts;
  for (std::size_t i = 0; i < layouts.items.size(); ++i) {
    read_layouts.push_back(read_layout(r, layouts.items[i], child("layouts", i)));
    const LayoutRead& l = read_layouts.back();
    for (std::size_t j = 0; j < i; ++j)
      if (read_layouts[j].def.name == l.def.name)
        r.src.fail(l.name_loc, "duplicate layout name " + in_quotes(l.def.name) + " (also " +
                                   in_quotes(child("layouts", j)) + "); give each layout a distinct 'name'");
    s.layouts.push_back(l.def);
  }

  // domain_shift
  const MapReader ds = top.section("domain_shift", keys_of(domain_shift_fields()));
  read_fields(ds, s.domain_shift, domain_shift_fields());
  const DomainShiftDef& d = s.domain_shift;
  for (const LayoutRead& l : read_layouts) {
    // Upper estimate: every operation an appearance.
    const double per_env = l.expected_poles * (1 + d.train_change_fraction) * (1 + d.test_change_fraction);
    const double total = per_env * (static_cast<double>(d.train_environments) + d.test_environments);
    if (total > kMaxTotalPoles)
      r.src.fail(blame({l.size_loc, ds.loc("train_environments"), ds.loc("test_environments")}),
                 "layout " + in_quotes(l.def.name) + " with " + std::to_string(d.train_environments) +
                     " training and " + std::to_string(d.test_environments) +
                     " test environments would generate about " + format_number(std::round(total)) +
                     " poles in total; the limit is " + format_number(kMaxTotalPoles) +
                     " (use fewer environments or a smaller layout)");
  }

  // robot
  const MapReader robot = top.section("robot", keys_of(robot_fields(), {"orf", "odometry"}));
  read_fields(robot, s.robot, robot_fields());
  const MapReader orf = robot.section("orf", keys_of(orf_fields()));
  read_fields(orf, s.robot.orf, orf_fields());
  const RangeFinderDef& o = s.robot.orf;
  if (o.rays * o.resolution_deg > 360 + 1e-9)
    orf.fail(blame({orf.loc("rays"), orf.loc("resolution_deg")}),
             "rays * resolution_deg must be at most 360 degrees (the rays would overlap), got " +
                 std::to_string(o.rays) + " * " + format_number(o.resolution_deg) + " = " +
                 format_number(o.rays * o.resolution_deg));
  const MapReader odo = robot.section("odometry", keys_of(odometry_fields()));
  read_fields(odo, s.robot.odometry, odometry_fields());

  // episode
  const MapReader ep = top.section("episode", keys_of(episode_fields()));
  read_fields(ep, s.episode, episode_fields());

  // actions (lists, so not a field table)
  const MapReader act = top.section("actions", {"translation_steps", "rotations_deg"});
  act.list("translation_steps", 1, kMaxTranslationSteps);
  act.list("rotations_deg", 1, kMaxRotations);
  act.get("translation_steps", s.actions.translation_steps, Range::positive(kMaxRange));
  act.get("rotations_deg", s.actions.rotations_deg, Range::open(-360, 360));
  check_distinct(act, "translation_steps", s.actions.translation_steps, std::equal_to<>());
  check_distinct(act, "rotations_deg", s.actions.rotations_deg,
                 [](double a, double b) { return std::remainder(a - b, 360.0) == 0; });
  const double n_steps = static_cast<double>(s.actions.translation_steps.size());
  const double actions =
      ((2 * n_steps + 1) * (2 * n_steps + 1) - 1) * static_cast<double>(s.actions.rotations_deg.size());
  if (actions > kMaxActions)
    act.fail(
        blame({act.loc("translation_steps"), act.loc("rotations_deg")}),
        "the action set would have " + format_number(actions) + " actions; the limit is " + format_number(kMaxActions));

  // methods
  if (const Node* methods = top.list("methods", 1, kMaxMethods)) {
    s.methods = read<std::vector<std::string>>(r, *methods, "methods");
    const auto& known = known_methods();
    for (std::size_t i = 0; i < s.methods.size(); ++i) {
      if (std::find(known.begin(), known.end(), s.methods[i]) == known.end()) {
        const auto near = closest_match(s.methods[i], known);
        r.src.fail(methods->items[i].loc,
                   "unknown method " + in_quotes(s.methods[i]) + " in " + in_quotes(child("methods", i)) +
                       (near ? "; did you mean '" + *near + "'?" : "; known methods: " + join(known)));
      }
    }
    check_distinct(top, "methods", s.methods, std::equal_to<>());
  }

  // perception
  const MapReader lm = top.section("local_map", keys_of(local_map_fields()));
  read_fields(lm, s.perception.local_map, local_map_fields());
  // Every valid ray of every scan marks one free-space cell per free_resolution of its
  // length: the product sets the memory and time of each step.
  const double free_samples =
      o.rays * std::ceil(o.max_range / s.perception.local_map.free_resolution);
  if (free_samples > kMaxFreeSamplesPerScan)
    r.src.fail(blame({orf.loc("rays"), orf.loc("max_range"), lm.loc("free_resolution")}),
               "a scan would mark " + format_number(free_samples) +
                   " free-space cells (robot.orf.rays * robot.orf.max_range / local_map.free_resolution); the "
                   "limit is " + format_number(kMaxFreeSamplesPerScan) +
                   " (fewer rays, a shorter range or a coarser free_resolution)");
  const MapReader ics = top.section("ics", keys_of(ics_fields()));
  read_fields(ics, s.perception.ics, ics_fields());
  const MapReader desc = top.section("descriptor", keys_of(descriptor_fields()));
  const DescriptorDef& e = s.perception.descriptor;
  read_fields(desc, s.perception.descriptor, descriptor_fields());
  if (e.fold > e.projection_rows)
    desc.fail(blame({desc.loc("fold"), desc.loc("projection_rows")}),
              "'descriptor.fold' (" + std::to_string(e.fold) + ") must not exceed 'descriptor.projection_rows' (" +
                  std::to_string(e.projection_rows) + "): the extra code bits would always be 0");

  // vpr, rrf, nnql
  const MapReader vpr = top.section("vpr", keys_of(vpr_fields()));
  read_fields(vpr, s.vpr, vpr_fields());
  const MapReader rrf = top.section("rrf", keys_of(rrf_fields()));
  read_fields(rrf, s.rrf, rrf_fields());
  const MapReader nn = top.section("nnql", keys_of(nnql_fields()));
  read_fields(nn, s.nnql, nnql_fields());
  const bool learned =
      std::any_of(s.methods.begin(), s.methods.end(), [](const std::string& m) { return method_spec(m).learned; });
  const double training_steps =
      static_cast<double>(s.domain_shift.train_environments) * s.episode.steps * s.nnql.epochs;
  if (learned && training_steps > kMaxTrainingSteps)
    nn.fail(blame({nn.loc("epochs"), top.loc("domain_shift"), top.loc("episode"), top.loc("methods")}),
            "training would take " + format_number(training_steps) +
                " steps (domain_shift.train_environments * episode.steps * nnql.epochs), each of which may add a "
                "memory item; the limit is " +
                format_number(kMaxTrainingSteps));
  // Every episode step of the run: exploration (RRF methods), training and tests.
  double run_steps = 0;
  for (const std::string& m : s.methods) {
    const MethodSpec& spec = method_spec(m);
    run_steps += static_cast<double>(s.domain_shift.test_environments);
    if (spec.learned) run_steps += static_cast<double>(s.domain_shift.train_environments) * s.nnql.epochs;
    if (spec.learned && spec.state == StateKind::Rrf) run_steps += s.domain_shift.train_environments;
  }
  run_steps *= static_cast<double>(s.episode.steps + 1) * static_cast<double>(s.layouts.size());
  const Loc run_blame = blame({ep.loc("steps"), ds.loc("train_environments"), ds.loc("test_environments"),
                               nn.loc("epochs"), top.loc("methods"), top.loc("layouts")});
  if (run_steps > kMaxRunSteps)
    r.src.fail(run_blame, "the run would take " + format_number(run_steps) +
                              " episode steps (layouts * (episode.steps + 1) * episodes of every method: "
                              "domain_shift.test_environments, and for learned methods "
                              "domain_shift.train_environments * (nnql.epochs + 1)); the limit is " +
                              format_number(kMaxRunSteps));
  if (run_steps * free_samples > kMaxRunFreeSamples)
    r.src.fail(run_blame, "the run would mark " + format_number(run_steps * free_samples) +
                              " free-space cells (episode steps * robot.orf.rays * robot.orf.max_range / "
                              "local_map.free_resolution); the limit is " + format_number(kMaxRunFreeSamples));

  // localization
  const MapReader loc = top.section("localization", keys_of(localization_fields(), {"ransac"}));
  read_fields(loc, s.localization, localization_fields());
  const MapReader rs = loc.section("ransac", keys_of(ransac_fields()));
  read_fields(rs, s.localization.ransac, ransac_fields());
  const RansacDef& a = s.localization.ransac;
  if (a.min_pair_length > a.max_pair_length)
    rs.fail(blame({rs.loc("min_pair_length"), rs.loc("max_pair_length")}),
            "'localization.ransac.min_pair_length' (" + format_number(a.min_pair_length) +
                ") must not exceed 'localization.ransac.max_pair_length' (" + format_number(a.max_pair_length) + ")");
  if (a.pair_tolerance > a.inlier_radius)
    rs.fail(blame({rs.loc("pair_tolerance"), rs.loc("inlier_radius")}),
            "'localization.ransac.pair_tolerance' (" + format_number(a.pair_tolerance) +
                ") must not exceed 'localization.ransac.inlier_radius' (" + format_number(a.inlier_radius) +
                "), so a sampled pair is always an inlier of its own hypothesis");
  try {
    validate(a);  // the localizer's own rules, should they grow beyond the ones above
  } catch (const std::exception& ex) {
    rs.fail(rs.loc(), std::string("invalid 'localization.ransac': ") + ex.what());
  }

  // output
  const MapReader out = top.section("output", keys_of(output_fields(), {"baselines"}));
  read_fields(out, s.output, output_fields());
  if (const Node* base = out.list("baselines", 0, kMaxMethods)) {
    s.output.baselines = read<std::vector<std::string>>(r, *base, "output.baselines");
    for (std::size_t i = 0; i < s.output.baselines.size(); ++i) {
      if (std::find(s.methods.begin(), s.methods.end(), s.output.baselines[i]) == s.methods.end()) {
        r.src.fail(base->items[i].loc, "baseline " + in_quotes(s.output.baselines[i]) + " in " +
                                           in_quotes(child("output.baselines", i)) +
                                           " is not one of the scenario's methods: " + join(s.methods));
      }
    }
    check_distinct(out, "baselines", s.output.baselines, std::equal_to<>());
  }
  return s;
}

Scenario load(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides,
              const std::string& default_name, const fs::path& base_dir) {
  const Source src(origin, overrides);
  Node root = parse_yaml(text, src, -1, "");
  for (std::size_t i = 0; i < overrides.size(); ++i) apply_override(root, overrides[i], static_cast<int>(i), src);
  if (root.kind == Node::Kind::Null) {
    // An empty document is an empty map (which then lacks 'layouts').
    const Loc loc = root.loc;
    root = Node{};
    root.kind = Node::Kind::Map;
    root.loc = loc;
  }
  const Reader r{src, base_dir};
  return parse_scenario(root, r, default_name);
}

// Default scenario name from a file name: its stem, made a valid name.
std::string name_from_path(const std::string& path) {
  std::string stem = fs::path(path).stem().string();
  for (char& c : stem)
    if (!is_name_char(c)) c = '_';
  if (stem.size() > kMaxNameLength) stem.resize(kMaxNameLength);
  if (stem.empty() || stem == "." || stem == "..") stem = "scenario";
  return stem;
}

}  // namespace

// ----------------------------------------------------------------------------------
// Public API.

EpisodeSetup Scenario::episode_setup(const LayoutDef& layout) const {
  EpisodeSetup setup;
  setup.pole_radius = layout.pole_radius;
  setup.robot = robot;
  setup.actions = actions;
  setup.episode = episode;
  setup.perception = perception;
  setup.perception.local_map.pole_radius = layout.pole_radius;  // the sensor model knows the poles
  setup.perception.ics.range = robot.orf.max_range;             // landmarks within the ORF range
  return setup;
}

const std::vector<std::string>& known_methods() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const MethodSpec& m : method_specs()) v.push_back(m.name);
    return v;
  }();
  return names;
}

Scenario load_scenario_text(const std::string& text, const std::string& origin,
                            const std::vector<std::string>& overrides) {
  return load(text, origin, overrides, "quick", fs::path(origin).parent_path());
}

namespace {

// A whole regular file of at most kMaxInputBytes.
std::string read_input_file(const std::string& path, const Source& src) {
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

YamlNode public_node(const Node& n) {
  YamlNode out;
  out.kind = static_cast<YamlNode::Kind>(n.kind);
  out.plain = n.plain;
  out.scalar = n.scalar;
  out.line = n.loc.line;
  out.col = n.loc.col;
  for (const Node& i : n.items) out.items.push_back(public_node(i));
  for (const Node::Entry& e : n.entries) out.entries.push_back({e.key, e.key_loc.line, e.key_loc.col, public_node(e.value)});
  return out;
}

}  // namespace

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  const Source src(path, overrides);
  const std::string text = read_input_file(path, src);
  return load(text, path, overrides, name_from_path(path), fs::path(path).parent_path());
}

const std::vector<std::string> kNoOverrides;

YamlNode read_yaml_file(const std::string& path) {
  const Source src(path, kNoOverrides);
  return public_node(parse_yaml(read_input_file(path, src), src, -1, ""));
}

void fail_at(const std::string& origin, int line, int col, const std::string& msg) {
  Loc loc;
  loc.line = line;
  loc.col = col;
  Source(origin, kNoOverrides).fail(loc, msg);
}

std::string yaml_quoted(std::string_view s) { return in_quotes(s); }

Scenario builtin_scenario(const std::vector<std::string>& overrides) {
  return load_scenario_text(builtin_scenario_text(), "<builtin>", overrides);
}

std::string to_yaml(const Scenario& s) {
  std::string y = "# Resolved scenario: every value explicit (docs/SCENARIOS.md).\n";
  y += "name: " + yaml_string(s.name) + "\n";
  y += "seed: " + std::to_string(s.seed) + "\n";
  y += "seeds: " + std::to_string(s.seeds) + "\n";
  y += "layouts:\n";
  for (const LayoutDef& l : s.layouts) {
    y += std::string("  - type: ") + type_info(l.type).name + "\n";
    write_fields(y, "    ", l, layout_common_fields());
    write_fields(y, "    ", l, type_info(l.type).fields);
  }
  const auto section = [&y](const char* name) { y += std::string(name) + ":\n"; };
  section("domain_shift");
  write_fields(y, "  ", s.domain_shift, domain_shift_fields());
  section("robot");
  write_fields(y, "  ", s.robot, robot_fields());
  y += "  orf:\n";
  write_fields(y, "    ", s.robot.orf, orf_fields());
  y += "  odometry:\n";
  write_fields(y, "    ", s.robot.odometry, odometry_fields());
  section("episode");
  write_fields(y, "  ", s.episode, episode_fields());
  section("actions");
  const auto num = [](double v) { return format_number(v); };
  y += "  translation_steps: " + yaml_list(s.actions.translation_steps, num) + "\n";
  y += "  rotations_deg: " + yaml_list(s.actions.rotations_deg, num) + "\n";
  section("local_map");
  write_fields(y, "  ", s.perception.local_map, local_map_fields());
  section("ics");
  write_fields(y, "  ", s.perception.ics, ics_fields());
  section("descriptor");
  write_fields(y, "  ", s.perception.descriptor, descriptor_fields());
  section("vpr");
  write_fields(y, "  ", s.vpr, vpr_fields());
  section("rrf");
  write_fields(y, "  ", s.rrf, rrf_fields());
  section("nnql");
  write_fields(y, "  ", s.nnql, nnql_fields());
  section("localization");
  write_fields(y, "  ", s.localization, localization_fields());
  y += "  ransac:\n";
  write_fields(y, "    ", s.localization.ransac, ransac_fields());
  y += "methods: " + yaml_list(s.methods, [](const std::string& m) { return yaml_string(m); }) + "\n";
  section("output");
  write_fields(y, "  ", s.output, output_fields());
  y += "  baselines: " + yaml_list(s.output.baselines, [](const std::string& m) { return yaml_string(m); }) + "\n";
  return y;
}

}  // namespace amm
