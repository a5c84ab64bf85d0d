#include "sweep/sweep.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cluster/executor.h"
#include "config/reader.h"
#include "config/source.h"
#include "config/yaml_tree.h"
#include "core/binary_io.h"
#include "core/error.h"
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

using scenario_detail::child;
using scenario_detail::describe;
using scenario_detail::in_quotes;
using scenario_detail::Node;
using scenario_detail::read;
using scenario_detail::Reader;

// One KEY.PATH=VALUE override (the scenario loader checks the rest).
std::string read_override(const Reader& r, const Node& n, const std::string& path) {
  std::string text = read<std::string>(r, n, path);
  if (text.size() > kMaxOverrideLength)
    r.src.fail(n.loc, in_quotes(path) + " is longer than " + std::to_string(kMaxOverrideLength) + " characters");
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || trim(std::string_view(text).substr(0, eq)).empty())
    r.src.fail(n.loc, "expected an override KEY.PATH=VALUE for " + in_quotes(path) + ", got " + in_quotes(text));
  return text;
}

// One override, or a list of at most kMaxOverrides; `at` (if given) gets each one's node.
std::vector<std::string> read_overrides(const Reader& r, const Node& n, const std::string& path,
                                        std::vector<const Node*>* at = nullptr) {
  if (n.kind == Node::Kind::Scalar) {
    if (at) at->push_back(&n);
    return {read_override(r, n, path)};
  }
  scenario_detail::read_list(r, n, path, 0, kMaxOverrides);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.items.size(); ++i) {
    out.push_back(read_override(r, n.items[i], child(path, i)));
    if (at) at->push_back(&n.items[i]);
  }
  return out;
}

// A grid value as the right-hand side of an override (quoted strings stay strings).
std::string value_text(const Node& n) {
  if (n.plain) return n.scalar;
  std::string out = "'";
  for (const char c : n.scalar) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// The parsed sweep file `src` names (the one YAML tree type, config/yaml_tree.h).
Node parse_sweep_file(const scenario_detail::Source& src) {
  return scenario_detail::parse_yaml(scenario_detail::read_input_file(src), src, -1, "");
}

const std::vector<std::string> kNoOverrides;

}  // namespace

bool is_sweep_file(const std::string& path) {
  try {
    const Node root = parse_sweep_file({path, kNoOverrides, scenario_detail::Document::Sweep});
    return root.kind == Node::Kind::Map && root.find("scenario");
  } catch (const ScenarioError&) {
    return false;
  }
}

namespace {

// The first of the sections that fix a run's test episodes (environments, start poses,
// step count) in which a and b differ, by key ("" when none does).
std::string test_episodes_differ(const Scenario& a, const Scenario& b) {
  const auto only = [](const Scenario& s, int part) {
    Scenario t;
    if (part == 0) t.seed = s.seed;
    if (part == 1) t.seeds = s.seeds;
    if (part == 2) t.layouts = s.layouts;
    if (part == 3) t.domain_shift = s.domain_shift;
    if (part == 4) t.robot = s.robot;
    if (part == 5) t.episode = s.episode;
    return to_yaml(t);
  };
  const char* names[] = {"seed", "seeds", "layouts", "domain_shift", "robot", "episode"};
  for (int part = 0; part < 6; ++part) {
    if (only(a, part) != only(b, part)) return std::string("'") + names[part] + "'";
  }
  return "";
}

}  // namespace

Sweep load_sweep_file(const std::string& path, const std::vector<std::string>& extra) {
  const scenario_detail::Source src(path, kNoOverrides, scenario_detail::Document::Sweep);
  const fs::path dir = fs::path(path).parent_path();
  const Reader r{src, dir};
  const Node root = parse_sweep_file(src);
  if (root.kind == Node::Kind::Null) src.fail(root.loc, "empty sweep file: expected 'scenario' and 'points' or 'grid'");
  if (root.kind != Node::Kind::Map)
    src.fail(root.loc, "expected a map of sweep keys at the top level, got " + describe(root));
  const scenario_detail::MapReader top(r, &root, root.loc, "",
                                       {"name", "scenario", "set", "points", "grid", "paired_with"});

  Sweep sweep;
  sweep.name = fs::path(path).stem().string();
  if (top.get("name", sweep.name)) {
    scenario_detail::check_name(r, top.loc("name"), "name", sweep.name);
  } else if (!scenario_detail::is_name(sweep.name)) {
    sweep.name = "sweep";
  }
  const Node& scenario = top.need("scenario", " (the base scenario file, relative to the sweep file)");
  fs::path base = read<std::string>(r, scenario, "scenario");
  if (base.empty()) src.fail(scenario.loc, "'scenario' must not be empty");
  if (base.is_relative()) base = dir / base;
  const Node* set = top.find("set");
  std::vector<const Node*> common_at;  // each of `set`'s overrides' node
  const std::vector<std::string> common = set ? read_overrides(r, *set, "set", &common_at) : std::vector<std::string>{};
  const Node *points = top.find("points"), *grid = top.find("grid");
  if (!points == !grid)
    src.fail(points ? points->loc : root.loc,
             "give exactly one of 'points' (a list of override lists) and 'grid' (values per key)");

  // The base scenario with the sweep's own overrides: its errors are its file's, or name
  // the override of `set` (at its node) or of the command line.
  std::vector<std::string> first = common;
  first.insert(first.end(), extra.begin(), extra.end());
  try {
    load_scenario_file(base.string(), first);
  } catch (const ScenarioError& e) {
    const auto i = static_cast<std::size_t>(e.override_index);
    if (e.override_index < 0 || i >= common.size()) throw;
    src.fail(common_at[i]->loc, in_quotes(set->kind == Node::Kind::List ? child("set", i) : "set") + ": " + e.what());
  }

  // Every point's overrides, and the node blamed for a point that does not load.
  std::vector<std::pair<std::vector<std::string>, const Node*>> wanted;
  const auto loads = [&](const std::vector<std::string>& own, const Node& at, const std::string& label) {
    std::vector<std::string> all = common;
    all.insert(all.end(), own.begin(), own.end());
    all.insert(all.end(), extra.begin(), extra.end());
    try {
      return load_scenario_file(base.string(), all);
    } catch (const ScenarioError& e) {
      src.fail(at.loc, label + ": " + e.what());
    }
  };
  if (points) {
    top.list("points", 1, kMaxPoints);
    for (std::size_t i = 0; i < points->items.size(); ++i)
      wanted.push_back({read_overrides(r, points->items[i], child("points", i)), &points->items[i]});
  } else {
    if (grid->kind != Node::Kind::Map)
      src.fail(grid->loc, "expected a map KEY.PATH: [values] for 'grid', got " + describe(*grid));
    if (grid->entries.empty() || grid->entries.size() > kMaxGridKeys) {
      src.fail(grid->loc, "'grid' must have between 1 and " + std::to_string(kMaxGridKeys) + " keys, got " +
                              std::to_string(grid->entries.size()));
    }
    std::vector<std::vector<std::string>> values;
    std::size_t total = 1;
    for (const Node::Entry& e : grid->entries) {
      const std::string key = child("grid", e.key);
      scenario_detail::read_list(r, e.value, key, 1, kMaxPoints);
      total *= e.value.items.size();
      if (total > kMaxPoints) src.fail(e.value.loc, "the grid has more than " + std::to_string(kMaxPoints) + " points");
      values.emplace_back();
      for (const Node& v : e.value.items) {
        if (v.kind != Node::Kind::Scalar)
          src.fail(v.loc, "expected a scalar value in " + in_quotes(key) + ", got " + describe(v));
        values.back().push_back(e.key + "=" + value_text(v));
        if (values.back().back().size() > kMaxOverrideLength) src.fail(v.loc, "the override is too long");
        loads({values.back().back()}, v, in_quotes(values.back().back()));  // each value alone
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
  if (top.get("paired_with", sweep.paired_with,
              scenario_detail::Range::closed(0, static_cast<double>(wanted.size() - 1)))) {
    const Scenario& k = sweep.points[static_cast<std::size_t>(sweep.paired_with)].scenario;
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const std::string differs = test_episodes_differ(sweep.points[i].scenario, k);
      if (!differs.empty())
        src.fail(wanted[i].second->loc, "point " + std::to_string(i) + " cannot be paired with point " +
                                            std::to_string(sweep.paired_with) + " ('paired_with'): its " + differs +
                                            " differs, so its test episodes are others");
    }
  }
  return sweep;
}

std::string encode_sweep(const Sweep& sweep) {
  ByteWriter w;
  w.str(sweep.name);
  w.u32(static_cast<std::uint32_t>(sweep.paired_with + 1));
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
  sweep.paired_with = static_cast<int>(r.u32()) - 1;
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
    for (std::size_t j = 0; j < i; ++j) o.stage_sources.push_back(point_dir(out_dir, j));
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
          // Stream index 0 at every point: values equal to another point's (a method the
          // sweep does not change, its stages shared) get the same interval.
          Rng rng = Rng::stream(s.seed, "sweep-iqm/" + name, 0);
          const Interval iqm = interquartile_mean_interval(scores, s.output.bootstrap_resamples, rng);
          std::string improvement = ",,";  // random itself, or no random in the point
          if (random != s.methods.end() && s.methods[m] != "random") {
            Rng prng = Rng::stream(s.seed, "sweep-improvement/" + name, 0);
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

std::string sweep_pairs_csv(const Sweep& sweep, const std::vector<ExperimentResult>& results) {
  if (sweep.paired_with < 0) return "";
  const auto kp = static_cast<std::size_t>(sweep.paired_with);
  std::string out = "point,overrides,layout,method,metric,window,seeds,diff,lo,hi\n";
  if (kp >= results.size() || results[kp].runs.empty()) return out;
  const Scenario& ks = sweep.points[kp].scenario;
  const ExperimentResult& kr = results[kp];
  for (std::size_t i = 0; i < results.size(); ++i) {
    const Scenario& s = sweep.points[i].scenario;
    const ExperimentResult& r = results[i];
    if (i == kp || r.runs.empty()) continue;
    if (r.seeds != kr.seeds)
      throw Error("sweep_pairs_csv: point " + std::to_string(i) + "'s replicates are not point K's");
    const std::string field = overrides_field(sweep.points[i]);
    for (std::size_t l = 0; l < s.layouts.size(); ++l) {
      for (std::size_t m = 0; m < s.methods.size(); ++m) {
        const auto km = std::find(ks.methods.begin(), ks.methods.end(), s.methods[m]);
        if (km == ks.methods.end()) continue;
        for (const char* metric : {"detected", "localization"}) {
          for (const char* window : {"final", "mean"}) {
            std::vector<std::vector<double>> d(r.seeds.size());
            for (std::size_t k = 0; k < r.seeds.size(); ++k) {
              const MethodRun& a = run_at(s, r, k, l, m);
              const MethodRun& z = run_at(ks, kr, k, l, static_cast<std::size_t>(km - ks.methods.begin()));
              if (a.episodes.size() != z.episodes.size())
                throw Error("sweep_pairs_csv: point " + std::to_string(i) + "'s test episodes are not point K's");
              for (std::size_t e = 0; e < a.episodes.size(); ++e) {
                if (a.episodes[e].poles != z.episodes[e].poles)
                  throw Error("sweep_pairs_csv: point " + std::to_string(i) + "'s test environments are not point K's");
                d[k].push_back(episode_value(a.episodes[e], metric, window, 0) -
                               episode_value(z.episodes[e], metric, window, 0));
              }
            }
            if (d.empty() || d.front().empty()) continue;
            Rng rng = Rng::stream(
                s.seed, "sweep-paired/" + s.layouts[l].name + "/" + s.methods[m] + "/" + metric + "/" + window, i);
            const Interval iv = paired_bootstrap(d, s.output.bootstrap_resamples, rng);
            out += std::to_string(i) + ',' + field + ',' + s.layouts[l].name + ',' + s.methods[m] + ',' + metric + ',' +
                   window + ',' + std::to_string(r.seeds.size()) + ',' + format_fixed(iv.mean) + ',' +
                   format_fixed(iv.lo) + ',' + format_fixed(iv.hi) + '\n';
          }
        }
      }
    }
  }
  return out;
}

}  // namespace amm
