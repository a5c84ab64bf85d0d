#include "sweep/sweep.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cluster/executor.h"
#include "core/binary_io.h"
#include "core/run_metrics.h"
#include "core/statistics.h"
#include "core/text.h"

namespace amm {

namespace {

namespace fs = std::filesystem;

// Limits (docs/SWEEPS.md).
constexpr std::size_t kMaxPoints = 1000;
constexpr std::size_t kMaxGridKeys = 16;
constexpr std::size_t kMaxOverrides = 256;  // in `set`, or in one point
constexpr std::size_t kMaxOverrideLength = 4096;
constexpr std::size_t kMaxNameLength = 64;

std::string what(const YamlNode& n) {
  switch (n.kind) {
    case YamlNode::Kind::Null: return "null";
    case YamlNode::Kind::List: return "a list";
    case YamlNode::Kind::Map: return "a map";
    case YamlNode::Kind::Scalar: break;
  }
  return (n.plain ? "" : "string ") + yaml_quoted(n.scalar);
}

struct Reader {
  std::string path;
  [[noreturn]] void fail(const YamlNode& n, const std::string& msg) const { fail_at(path, n.line, n.col, msg); }
  [[noreturn]] void fail(const YamlNode::Entry& e, const std::string& msg) const { fail_at(path, e.line, e.col, msg); }

  const YamlNode& list(const YamlNode& n, const std::string& key, std::size_t min, std::size_t max) const {
    if (n.kind != YamlNode::Kind::List) fail(n, "expected a list for " + yaml_quoted(key) + ", got " + what(n));
    if (n.items.size() < min || n.items.size() > max) {
      fail(n, yaml_quoted(key) + " must have between " + std::to_string(min) + " and " + std::to_string(max) +
                  " items, got " + std::to_string(n.items.size()));
    }
    return n;
  }
  std::string string(const YamlNode& n, const std::string& key) const {
    if (n.kind != YamlNode::Kind::Scalar) fail(n, "expected a string for " + yaml_quoted(key) + ", got " + what(n));
    if (n.scalar.find('\0') != std::string::npos)
      fail(n, "a NUL byte (\\0) in " + yaml_quoted(key) + " is not allowed");
    return n.scalar;
  }
  // One KEY.PATH=VALUE override (the scenario loader checks the rest).
  std::string override_text(const YamlNode& n, const std::string& key) const {
    const std::string text = string(n, key);
    if (text.size() > kMaxOverrideLength) {
      fail(n, yaml_quoted(key) + " is longer than " + std::to_string(kMaxOverrideLength) + " characters");
    }
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || trim(std::string_view(text).substr(0, eq)).empty()) {
      fail(n, "expected an override KEY.PATH=VALUE for " + yaml_quoted(key) + ", got " + yaml_quoted(text));
    }
    return text;
  }
  std::vector<std::string> overrides(const YamlNode& n, const std::string& key) const {
    std::vector<std::string> out;
    if (n.kind == YamlNode::Kind::Scalar) return {override_text(n, key)};
    list(n, key, 0, kMaxOverrides);
    for (std::size_t i = 0; i < n.items.size(); ++i)
      out.push_back(override_text(n.items[i], key + "." + std::to_string(i)));
    return out;
  }
};

bool name_ok(const std::string& name) {
  return !name.empty() && name.size() <= kMaxNameLength && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
                  c == '-';
         });
}

// A grid value as the right-hand side of an override (quoted strings stay strings).
std::string value_text(const YamlNode& n) {
  if (n.plain) return n.scalar;
  std::string out = "'";
  for (const char c : n.scalar) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

Sweep load_sweep_file(const std::string& path, const std::vector<std::string>& extra) {
  const Reader r{path};
  const YamlNode root = read_yaml_file(path);
  if (root.kind == YamlNode::Kind::Null) r.fail(root, "empty sweep file: expected 'scenario' and 'points' or 'grid'");
  if (root.kind != YamlNode::Kind::Map)
    r.fail(root, "expected a map of sweep keys at the top level, got " + what(root));
  static const std::vector<std::string> keys{"name", "scenario", "set", "points", "grid"};
  const YamlNode *name = nullptr, *scenario = nullptr, *set = nullptr, *points = nullptr, *grid = nullptr;
  for (const YamlNode::Entry& e : root.entries) {
    const auto k = std::find(keys.begin(), keys.end(), e.key);
    if (k == keys.end()) {
      const auto near = closest_match(e.key, keys);
      r.fail(e, "unknown key " + yaml_quoted(e.key) + " in the sweep" +
                    (near ? "; did you mean '" + *near + "'?" : "; valid keys: name, scenario, set, points, grid"));
    }
    const YamlNode** slot[] = {&name, &scenario, &set, &points, &grid};
    *slot[k - keys.begin()] = &e.value;
  }

  Sweep sweep;
  sweep.name = fs::path(path).stem().string();
  if (name) {
    sweep.name = r.string(*name, "name");
    if (!name_ok(sweep.name)) {
      r.fail(*name,
             "'name' must be 1 to 64 characters from [A-Za-z0-9_.-] (not '.' or '..'), got " + yaml_quoted(sweep.name));
    }
  } else if (!name_ok(sweep.name)) {
    sweep.name = "sweep";
  }
  if (!scenario) r.fail(root, "missing required key 'scenario' (the base scenario file, relative to the sweep file)");
  fs::path base = r.string(*scenario, "scenario");
  if (base.empty()) r.fail(*scenario, "'scenario' must not be empty");
  if (base.is_relative()) base = fs::path(path).parent_path() / base;
  const std::vector<std::string> common = set ? r.overrides(*set, "set") : std::vector<std::string>{};
  if (!points == !grid)
    r.fail(points ? *points : root,
           "give exactly one of 'points' (a list of override lists) and 'grid' (values per key)");

  // The base scenario with the sweep's own overrides: its errors are its file's.
  std::vector<std::string> first = common;
  first.insert(first.end(), extra.begin(), extra.end());
  load_scenario_file(base.string(), first);

  // Every point's overrides, and the node blamed for a point that does not load.
  std::vector<std::pair<std::vector<std::string>, const YamlNode*>> wanted;
  const auto loads = [&](const std::vector<std::string>& own, const YamlNode& at, const std::string& label) {
    std::vector<std::string> all = common;
    all.insert(all.end(), own.begin(), own.end());
    all.insert(all.end(), extra.begin(), extra.end());
    try {
      return load_scenario_file(base.string(), all);
    } catch (const ScenarioError& e) {
      r.fail(at, label + ": " + e.what());
    }
  };
  if (points) {
    r.list(*points, "points", 1, kMaxPoints);
    for (std::size_t i = 0; i < points->items.size(); ++i) {
      wanted.push_back({r.overrides(points->items[i], "points." + std::to_string(i)), &points->items[i]});
    }
  } else {
    if (grid->kind != YamlNode::Kind::Map)
      r.fail(*grid, "expected a map KEY.PATH: [values] for 'grid', got " + what(*grid));
    if (grid->entries.empty() || grid->entries.size() > kMaxGridKeys) {
      r.fail(*grid, "'grid' must have between 1 and " + std::to_string(kMaxGridKeys) + " keys, got " +
                        std::to_string(grid->entries.size()));
    }
    std::vector<std::vector<std::string>> values;
    std::size_t total = 1;
    for (const YamlNode::Entry& e : grid->entries) {
      const std::string key = "grid." + e.key;
      r.list(e.value, key, 1, kMaxPoints);
      total *= e.value.items.size();
      if (total > kMaxPoints) r.fail(e.value, "the grid has more than " + std::to_string(kMaxPoints) + " points");
      values.emplace_back();
      for (const YamlNode& v : e.value.items) {
        if (v.kind != YamlNode::Kind::Scalar)
          r.fail(v, "expected a scalar value in " + yaml_quoted(key) + ", got " + what(v));
        values.back().push_back(e.key + "=" + value_text(v));
        if (values.back().back().size() > kMaxOverrideLength) r.fail(v, "the override is too long");
        loads({values.back().back()}, v, yaml_quoted(values.back().back()));  // each value alone
      }
    }
    // Every combination, the first key slowest.
    for (std::size_t p = 0; p < total; ++p) {
      std::vector<std::string> own(values.size());
      std::size_t rest = p;
      for (std::size_t k = values.size(); k-- > 0;) {
        own[k] = values[k][rest % values[k].size()];
        rest /= values[k].size();
      }
      wanted.push_back({own, grid});
    }
  }
  for (std::size_t i = 0; i < wanted.size(); ++i) {
    sweep.points.push_back({wanted[i].first, loads(wanted[i].first, *wanted[i].second, "point " + std::to_string(i))});
  }
  return sweep;
}

std::string encode_sweep(const Sweep& sweep) {
  ByteWriter w;
  w.str(sweep.name);
  w.u32(static_cast<std::uint32_t>(sweep.points.size()));
  for (const SweepPoint& p : sweep.points) {
    w.u32(static_cast<std::uint32_t>(p.overrides.size()));
    for (const std::string& o : p.overrides) w.str(o);
    const std::string yaml = to_yaml(p.scenario);
    w.u64(yaml.size());
    w.bytes(yaml);
  }
  return w.data();
}

Sweep decode_sweep(const std::string& bytes) {
  ByteReader r(bytes);
  Sweep sweep;
  sweep.name = r.str();
  const std::uint32_t n = r.u32();
  for (std::uint32_t i = 0; i < n; ++i) {
    SweepPoint p;
    const std::uint32_t k = r.u32();
    for (std::uint32_t j = 0; j < k; ++j) p.overrides.push_back(r.str());
    p.scenario =
        load_scenario_text(std::string(r.bytes(r.u64())), "<sweep point " + std::to_string(i) + " from rank 0>");
    sweep.points.push_back(std::move(p));
  }
  return sweep;
}

std::string point_dir(const std::string& out_dir, std::size_t point) {
  return out_dir + "/point" + std::to_string(point);
}

std::vector<ExperimentResult> run_sweep(const Sweep& sweep, const std::string& out_dir, const RunOptions& options,
                                        bool progress) {
  LocalExecutor local;
  Executor& executor = options.executor ? *options.executor : local;
  std::vector<ExperimentResult> results;
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const SweepPoint& p = sweep.points[i];
    if (progress && executor.root()) {
      std::string what;
      for (const std::string& o : p.overrides) what += (what.empty() ? "" : " ") + o;
      std::fprintf(stderr, "sweep %s: point %zu of %zu: %s\n", sweep.name.c_str(), i + 1, sweep.points.size(),
                   what.empty() ? "(the base scenario)" : what.c_str());
    }
    RunOptions o = options;
    o.out_dir = point_dir(out_dir, i);
    ExperimentResult r = run_experiment(p.scenario, o);
    // A step of rank 0: a failure to write stops every rank, not rank 0 alone.
    executor.on_root([&] { write_outputs(o.out_dir, p.scenario, r); });
    results.push_back(std::move(r));
  }
  return results;
}

namespace {

// A point's own overrides, space separated, as one double-quoted CSV field.
std::string overrides_field(const SweepPoint& point) {
  std::string over;
  for (const std::string& o : point.overrides) over += (over.empty() ? "" : " ") + o;
  std::string field = "\"";
  for (const char c : over) field += c == '"' ? std::string("\"\"") : std::string(1, c);
  return field + '"';
}

}  // namespace

std::string sweep_csv(const Sweep& sweep, const std::vector<ExperimentResult>& results) {
  std::string out =
      "point,overrides,layout,method,seeds,detected_final,detected_lo,detected_hi,localization_final,localization_lo,"
      "localization_hi,detected_mean,detected_mean_lo,detected_mean_hi,localization_mean,localization_mean_lo,"
      "localization_mean_hi\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const ExperimentResult& r = results[i];
    const std::string field = overrides_field(sweep.points[i]);
    for (std::size_t c = 0; c < r.curves.size(); ++c) {
      const MethodCurve& m = r.curves[c];
      const Interval &dm = m.detected_mean, &lm = m.localization_mean;
      out += std::to_string(i) + ',' + field + ',' + m.layout + ',' + m.method + ',' + std::to_string(r.seeds.size()) +
             ',' + format_fixed(m.detected_pct.back()) + ',' + format_fixed(m.detected_lo.back()) + ',' +
             format_fixed(m.detected_hi.back()) + ',' + format_fixed(m.localization_pct.back()) + ',' +
             format_fixed(m.localization_lo.back()) + ',' + format_fixed(m.localization_hi.back()) + ',' +
             format_fixed(dm.mean) + ',' + format_fixed(dm.lo) + ',' + format_fixed(dm.hi) + ',' +
             format_fixed(lm.mean) + ',' + format_fixed(lm.lo) + ',' + format_fixed(lm.hi) + '\n';
    }
  }
  return out;
}

namespace {

// Replicate k's value of one curve of layout l, method m: its last step ("final") or its
// mean over steps 0..T ("mean").
double replicate_value(const Scenario& s, const ExperimentResult& r, std::size_t k, std::size_t l, std::size_t m,
                       bool localization, bool final_step) {
  const MethodRun& run = run_at(s, r, k, l, m);
  const std::vector<double> curve = localization ? run.localization_pct() : run.detected_pct();
  return final_step ? curve.back() : mean_of(curve);
}

// scores[layout][replicate] of one method.
std::vector<std::vector<double>> method_scores(const Scenario& s, const ExperimentResult& r, std::size_t m,
                                               bool localization, bool final_step) {
  std::vector<std::vector<double>> scores(s.layouts.size());
  for (std::size_t l = 0; l < s.layouts.size(); ++l)
    for (std::size_t k = 0; k < r.seeds.size(); ++k)
      scores[l].push_back(replicate_value(s, r, k, l, m, localization, final_step));
  return scores;
}

}  // namespace

std::string sweep_summary_csv(const Sweep& sweep, const std::vector<ExperimentResult>& results) {
  std::string out =
      "point,overrides,method,metric,window,layouts,seeds,iqm,iqm_lo,iqm_hi,improvement_vs_random,"
      "improvement_lo,improvement_hi\n";
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Scenario& s = sweep.points[i].scenario;
    const ExperimentResult& r = results[i];
    if (r.runs.empty()) continue;
    const std::string field = overrides_field(sweep.points[i]);
    const auto random = std::find(s.methods.begin(), s.methods.end(), "random");
    // random's scores per (metric, window), once for every method compared with it.
    std::vector<std::vector<double>> random_scores[2][2];
    if (random != s.methods.end())
      for (const bool localization : {false, true})
        for (const bool final_step : {true, false})
          random_scores[localization][final_step] =
              method_scores(s, r, static_cast<std::size_t>(random - s.methods.begin()), localization, final_step);
    for (std::size_t m = 0; m < s.methods.size(); ++m) {
      for (const bool localization : {false, true}) {
        for (const bool final_step : {true, false}) {
          const std::string metric = localization ? "localization" : "detected";
          const std::string window = final_step ? "final" : "mean";
          const std::string name = s.methods[m] + "/" + metric + "/" + window;
          const auto scores = method_scores(s, r, m, localization, final_step);
          Rng rng = Rng::stream(s.seed, "sweep-iqm/" + name, i);
          const Interval iqm = interquartile_mean_interval(scores, s.output.bootstrap_resamples, rng);
          std::string improvement = ",,";  // random itself, or no random in the point
          if (random != s.methods.end() && s.methods[m] != "random") {
            Rng prng = Rng::stream(s.seed, "sweep-improvement/" + name, i);
            const Interval p = probability_of_improvement_interval(scores, random_scores[localization][final_step],
                                                                   s.output.bootstrap_resamples, prng);
            improvement = format_fixed(p.mean) + ',' + format_fixed(p.lo) + ',' + format_fixed(p.hi);
          }
          out += std::to_string(i) + ',' + field + ',' + s.methods[m] + ',' + metric + ',' + window + ',' +
                 std::to_string(s.layouts.size()) + ',' + std::to_string(r.seeds.size()) + ',' +
                 format_fixed(iqm.mean) + ',' + format_fixed(iqm.lo) + ',' + format_fixed(iqm.hi) + ',' + improvement +
                 '\n';
        }
      }
    }
  }
  return out;
}

}  // namespace amm
