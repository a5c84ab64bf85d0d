#include "experiment/stages.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "config/method.h"
#include "core/binary_io.h"
#include "core/text.h"
#include "episode/action_set.h"

namespace amm::runner_detail {

Scenario reduced(const Scenario& s, const LayoutDef& layout) {
  Scenario r = s;
  r.name = "stage";
  r.seeds = 1;
  r.layouts = {layout};
  r.output = OutputDef{};
  return r;
}

std::string yaml_without(const Scenario& s, std::initializer_list<const char*> sections) {
  const std::string y = hashed_yaml(s);
  std::string out;
  bool skipping = false;
  for (std::size_t at = 0; at < y.size();) {
    std::size_t end = y.find('\n', at);
    end = end == std::string::npos ? y.size() : end + 1;
    const std::string_view line(y.data() + at, end - at);
    if (!line.empty() && line[0] != ' ' && line[0] != '#') {  // a top-level key
      skipping = false;
      for (const char* name : sections) skipping = skipping || line.starts_with(std::string(name) + ":");
    }
    if (!skipping) out.append(line);
    at = end;
  }
  return out;
}

namespace {
// The scenario one method's stage reads: reduced to the layout (and a transfer's sources)
// and to that method.
Scenario stage_scenario(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  Scenario r = reduced(s, layout);
  r.methods = {method};
  // A transfer NAME@LAYOUT's episodes depend on the layout its model trains on too (a
  // cross-layout NAME@A+B's on each of A and B).
  for (const std::string& source : split_method(method).sources) {
    for (const LayoutDef& l : s.layouts) {
      if (l.name == source && l.name != layout.name) r.layouts.push_back(l);
    }
  }
  return r;
}
}  // namespace

void drop_unread_ics(Scenario& r, const std::string& method) {
  if (method_spec(method).ics != IcsMode::AxisOrigin) r.perception.ics.origin_snap = IcsDef{}.origin_snap;
}

std::uint64_t stage_hash(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  Scenario r = stage_scenario(s, layout, method);
  const MethodSpec& spec = method_spec(method);
  drop_unread_ics(r, method);  // tested: those methods' episodes are the same bytes at any Td
  if (spec.learned) return fnv1a64(yaml_without(r, {"output"}));
  // A method without a model reads no place recognition or learning setting, and only
  // lookahead_oracle reads the reference section (tested: its episodes are the same
  // bytes when those change).
  if (spec.planner == PlannerKind::LookaheadOracle) {
    return fnv1a64(yaml_without(r, {"output", "descriptor", "vpr", "rrf", "nnql"}));
  }
  return fnv1a64(yaml_without(r, {"output", "descriptor", "vpr", "rrf", "nnql", "reference"}));
}

std::uint64_t full_stage_hash(const Scenario& s, const LayoutDef& layout, const std::string& method) {
  return fnv1a64(yaml_without(stage_scenario(s, layout, method), {"output"}));
}

std::string stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed, const std::string& method) {
  return o.out_dir + "/stages/" + layout.name + "__seed" + std::to_string(seed) + "__" + method + ".test.csv";
}

std::uint64_t legacy_stage_hash(const Scenario& s, const LayoutDef& layout) {
  return fnv1a64(yaml_without(reduced(s, layout), {"output"}));
}

std::string legacy_stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed) {
  return o.out_dir + "/stages/" + layout.name + "__seed" + std::to_string(seed) + ".test.csv";
}

namespace {
constexpr const char* kStageMagic = "# amm test stage v4";        // one method
constexpr const char* kLegacyStageMagic = "# amm test stage v3";  // every method of a run

// A per-step error: "-" for none (NaN), else the float's shortest exact text (9 digits).
std::string error_text(float v) {
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

// Reads what error_text wrote: a finite value in [0, limit], or "-".
bool parse_errors(std::string_view text, std::size_t want, double limit, std::vector<float>& out) {
  const auto items = split(text, ' ');
  if (items.size() != want) return false;
  for (const auto item : items) {
    if (item == "-") {
      out.push_back(NAN);
      continue;
    }
    const auto v = parse_double(item);
    if (!v || !(*v >= 0 && *v <= limit)) return false;
    out.push_back(static_cast<float>(*v));
  }
  return true;
}
}  // namespace

std::string episode_line(const std::string& method, std::size_t k, const EpisodeOutcome& o) {
  std::string line = method + ',' + std::to_string(k) + ',' + std::to_string(o.poles) + ',';
  for (std::size_t t = 0; t < o.detected.size(); ++t) {
    if (t) line += ' ';
    line += std::to_string(o.detected[t]);
  }
  line += ',';
  for (const std::uint8_t l : o.localized) line += l ? '1' : '0';
  for (const std::vector<float>* errors : {&o.position_error, &o.heading_error, &o.own_error}) {
    line += ',';
    for (std::size_t t = 0; t < errors->size(); ++t) {
      if (t) line += ' ';
      line += error_text((*errors)[t]);
    }
  }
  return line;
}

std::string read_episode_line(std::string_view line, const std::string& method, std::size_t k, int steps,
                              int poles_expected, EpisodeOutcome& o) {
  const auto f = split(line, ',');
  if (f.size() != 8 || f[0] != method || parse_int(f[1]) != static_cast<long long>(k))
    return "expected " + method + "," + std::to_string(k);
  const auto poles = parse_int(f[2]);
  if (!poles || *poles < 0 || *poles > 100'000'000) return "bad pole count";
  if (poles_expected >= 0 && *poles != poles_expected)
    return std::to_string(*poles) + " poles, test environment " + std::to_string(k) + " has " +
           std::to_string(poles_expected);
  o = EpisodeOutcome{};
  o.poles = static_cast<int>(*poles);
  const auto counts = split(f[3], ' ');
  if (counts.size() != static_cast<std::size_t>(steps) + 1 || f[4].size() != counts.size()) {
    return "expected " + std::to_string(steps + 1) + " steps";
  }
  int last = 0;
  for (const auto c : counts) {
    const auto v = parse_int(c);
    if (!v || *v < last || *v > *poles) return "bad detected count";
    last = static_cast<int>(*v);
    o.detected.push_back(last);
  }
  for (const char ch : f[4]) {
    if (ch != '0' && ch != '1') return "bad localized flags";
    o.localized.push_back(ch == '1');
  }
  // Errors: positions within the coordinate range, headings within [0, 180] degrees.
  if (!parse_errors(f[5], counts.size(), 1e9, o.position_error)) return "bad position errors";
  if (!parse_errors(f[6], counts.size(), 180, o.heading_error)) return "bad heading errors";
  if (!parse_errors(f[7], counts.size(), 1e9, o.own_error)) return "bad own pose errors";
  return "";
}

namespace {
std::string encode_with(const char* magic, std::uint64_t hash, const std::vector<const MethodRun*>& runs) {
  std::string body;
  for (const MethodRun* run : runs) {
    const MethodRun& r = *run;
    // The model's sizes travel with the stage, so a resumed run reports what the first
    // one did without loading the models.
    body += "model," + r.method + ',' + std::to_string(r.model_items) + ',' + std::to_string(r.model_bytes) + ',' +
            std::to_string(r.train_steps) + '\n';
    for (std::size_t e = 0; e < r.episodes.size(); ++e) body += episode_line(r.method, e, r.episodes[e]) + '\n';
  }
  return std::string(magic) + " hash=" + hex(hash) + " body=" + hex(fnv1a64(body)) + "\n" + body;
}
}  // namespace

std::string encode_stage(std::uint64_t hash, const MethodRun& run) { return encode_with(kStageMagic, hash, {&run}); }

std::string encode_legacy_stage(std::uint64_t hash, const std::vector<MethodRun>& runs) {
  std::vector<const MethodRun*> all;
  all.reserve(runs.size());
  for (const MethodRun& r : runs) all.push_back(&r);
  return encode_with(kLegacyStageMagic, hash, all);
}

StageExpectation stage_expectation(const Scenario& s, const EnvironmentSet* envs) {
  StageExpectation e;
  e.episodes = s.domain_shift.test_environments;
  e.steps = s.episode.steps;
  if (envs) {
    e.poles.reserve(static_cast<std::size_t>(e.episodes));
    for (int k = 0; k < e.episodes; ++k) e.poles.push_back(static_cast<int>(envs->test(k).map.size()));
  }
  // A cross-layout transfer's model trains on each of its layouts (the most of any method).
  std::size_t layouts = 1;
  for (const std::string& m : s.methods) layouts = std::max(layouts, split_method(m).sources.size());
  e.max_train_steps = static_cast<long>(s.domain_shift.train_environments) * s.nnql.epochs * s.episode.steps *
                      static_cast<long>(layouts);
  // An item: its state (a code, or an RRF of rrf.top entries with the vector's spare
  // capacity), its q value, and its place in the index tables, all generously (measured:
  // 160-190 bytes for a code, 510-1,010 for an RRF of 10 entries).
  e.max_model_bytes_per_item = 4096 + 64 * static_cast<std::size_t>(s.rrf.top);
  e.actions = ActionSet(s.actions).size();
  return e;
}

namespace {
std::string decode_with(const char* magic, const char* format, const std::string& text, std::uint64_t hash,
                        const StageExpectation& expect, std::vector<MethodRun*>& runs) {
  const int episodes = expect.episodes, steps = expect.steps;
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos) return "no header line";
  const std::string header = text.substr(0, eol);
  const std::string body = text.substr(eol + 1);
  if (header.rfind(magic, 0) != 0) return std::string("not an amm test stage (") + format + ")";
  if (header != std::string(magic) + " hash=" + hex(hash) + " body=" + hex(fnv1a64(body))) {
    return header.find("hash=" + hex(hash)) == std::string::npos ? "made by another scenario"
                                                                 : "checksum mismatch (the file was changed)";
  }
  const auto lines = split(body, '\n');
  const std::size_t want = runs.size() * (1 + static_cast<std::size_t>(episodes));
  if (lines.size() != want + 1 || !lines.back().empty()) return "wrong number of lines";
  std::size_t line = 0;
  for (MethodRun* run : runs) {
    MethodRun& r = *run;
    {
      const auto f = split(lines[line], ',');
      const auto items = f.size() == 5 ? parse_int(f[2]) : std::nullopt;
      const auto bytes = f.size() == 5 ? parse_int(f[3]) : std::nullopt;
      const auto train = f.size() == 5 ? parse_int(f[4]) : std::nullopt;
      if (f.size() != 5 || f[0] != "model" || f[1] != r.method || !items || !bytes || !train || *items < 0 ||
          *bytes < 0 || *train < 0) {
        return "line " + std::to_string(line + 2) + ": expected model," + r.method + ",ITEMS,BYTES,STEPS";
      }
      // What the scenario allows: no model for an unlearned method; at most the planned
      // training steps, at most one memory item a step, a bounded size per item.
      const std::string where = "line " + std::to_string(line + 2) + ": ";
      const MethodSpec* spec = find_method_spec(split_method(r.method).base);
      if (!spec) return where + "unknown method " + r.method;
      if (!spec->learned && (*items != 0 || *bytes != 0 || *train != 0))
        return where + r.method + " has no model, the stage reports one";
      if (*train > expect.max_train_steps)
        return where + std::to_string(*train) + " training steps, more than the scenario's " +
               std::to_string(expect.max_train_steps);
      if (*items > *train)
        return where + std::to_string(*items) + " memory items from " + std::to_string(*train) + " steps";
      const auto max_bytes = static_cast<long double>(*items) * expect.max_model_bytes_per_item +
                             static_cast<long double>(expect.actions + 1) * 65536;  // and each empty memory
      if (static_cast<long double>(*bytes) > max_bytes)
        return where + std::to_string(*bytes) + " memory bytes for " + std::to_string(*items) + " items";
      r.model_items = static_cast<std::size_t>(*items);
      r.model_bytes = static_cast<std::size_t>(*bytes);
      r.train_steps = static_cast<long>(*train);
      ++line;
    }
    r.episodes.assign(static_cast<std::size_t>(episodes), EpisodeOutcome{});
    for (int e = 0; e < episodes; ++e, ++line) {
      const std::size_t k = static_cast<std::size_t>(e);
      const std::string why = read_episode_line(lines[line], r.method, k, steps,
                                                expect.poles.empty() ? -1 : expect.poles[k], r.episodes[k]);
      if (!why.empty()) return "line " + std::to_string(line + 2) + ": " + why;
    }
  }
  return "";
}
}  // namespace

std::string decode_stage(const std::string& text, std::uint64_t hash, const StageExpectation& expect, MethodRun& run) {
  std::vector<MethodRun*> runs{&run};
  return decode_with(kStageMagic, "v4", text, hash, expect, runs);
}

std::string read_stage(const std::string& text, const Scenario& s, const LayoutDef& layout, const std::string& method,
                       const StageExpectation& e, MethodRun& run) {
  const MethodRun empty = run;
  const std::uint64_t hash = stage_hash(s, layout, method);
  std::string why = decode_stage(text, hash, e, run);
  if (why.empty()) return why;
  const std::uint64_t full = full_stage_hash(s, layout, method);
  if (full == hash) return why;  // the same text: a learned method's at fig5's Td, say
  run = empty;
  if (decode_stage(text, full, e, run).empty()) return {};
  run = empty;
  return why;
}

std::string read_legacy_stage(const std::string& text, const Scenario& s, const LayoutDef& layout,
                              const StageExpectation& expect, std::vector<MethodRun>& runs) {
  // The methods the file names, in order: its "model,METHOD,..." lines. Each must be a
  // method this program knows, once; the hash then says whether the rest is this run's.
  Scenario named = s;
  named.methods.clear();
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos) return "no header line";
  for (const auto line : split(std::string_view(text).substr(eol + 1), '\n')) {
    if (!line.starts_with("model,")) continue;
    const auto f = split(line, ',');
    if (f.size() < 2 || !find_method_spec(std::string(f[1]))) return "names an unknown method";
    const std::string method(f[1]);
    if (std::find(named.methods.begin(), named.methods.end(), method) != named.methods.end())
      return "names " + method + " twice";
    named.methods.push_back(method);
    if (named.methods.size() > 1000) return "names too many methods";
  }
  if (named.methods.empty()) return "names no method";
  runs.assign(named.methods.size(), MethodRun{});
  std::vector<MethodRun*> slots;
  for (std::size_t m = 0; m < runs.size(); ++m) {
    runs[m].seed = s.seed;
    runs[m].layout = layout.name;
    runs[m].method = named.methods[m];
    slots.push_back(&runs[m]);
  }
  std::string why = decode_with(kLegacyStageMagic, "v3", text, legacy_stage_hash(named, layout), expect, slots);
  if (!why.empty()) runs.clear();
  return why;
}

}  // namespace amm::runner_detail
