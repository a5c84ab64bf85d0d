#include "eval/experiment.h"

#include <chrono>
#include <filesystem>
#include <sstream>

#include "core/atomic_file.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/text.h"

namespace amm {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

std::uint64_t layout_seed(const Scenario& s, const LayoutDef& layout) {
  return Rng::stream(s.seed, "layout/" + layout.name, 0).next_u64();
}

EnvironmentSet make_environment_set(const Scenario& s, const LayoutDef& layout) {
  const std::uint64_t seed = layout_seed(s, layout);
  Rng rng = Rng::stream(seed, "prototype", 0);
  return EnvironmentSet(make_prototype(layout, rng), s.domain_shift, seed, s.robot.orf.max_range);
}

std::unique_ptr<Planner> make_planner(const std::string& method) {
  if (method == "random") return std::make_unique<RandomPlanner>();
  throw ScenarioError("unknown method '" + method + "'");
}

ExperimentResult run_experiment(const Scenario& s, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  ExperimentResult result;
  for (const LayoutDef& layout : s.layouts) {
    const EnvironmentSet envs = make_environment_set(s, layout);
    const std::uint64_t seed = layout_seed(s, layout);
    const EpisodeSetup setup = s.episode_setup(layout);
    const int n = s.domain_shift.test_environments;
    for (const std::string& method : s.methods) {
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<EpisodeTrace> traces(static_cast<std::size_t>(n));
      ProgressBar bar(layout.name + "/" + method + " test", static_cast<std::size_t>(n));
      parallel_for(static_cast<std::size_t>(n), options.threads, [&](std::size_t k) {
        const Environment env = envs.test(static_cast<int>(k));
        auto planner = make_planner(method);
        Rng start_rng = Rng::stream(seed, "test-start", k);
        Rng rng = Rng::stream(seed, "test-episode/" + method, k);
        traces[k] = run_episode(env.map, setup, *planner, start_rng, rng);
      }, &bar);
      bar.finish();

      MethodCurve curve{layout.name, method, {}, {}, 0};
      curve.detected_pct.assign(static_cast<std::size_t>(s.episode.steps) + 1, 0.0);
      for (const EpisodeTrace& tr : traces) {
        for (std::size_t t = 0; t < curve.detected_pct.size(); ++t) {
          curve.detected_pct[t] += tr.detected_pct(static_cast<int>(t));
        }
      }
      for (double& v : curve.detected_pct) v /= n;
      curve.test_seconds = seconds_since(t0);
      result.curves.push_back(std::move(curve));
    }
  }
  result.total_seconds = seconds_since(t_start);
  return result;
}

std::string curves_csv(const ExperimentResult& r) {
  std::ostringstream out;
  out << "layout,method,step,detected_pct,localization_pct\n";
  for (const MethodCurve& c : r.curves) {
    for (std::size_t t = 0; t < c.detected_pct.size(); ++t) {
      out << c.layout << ',' << c.method << ',' << t << ',' << format_fixed(c.detected_pct[t]) << ',';
      if (t < c.localization_pct.size()) out << format_fixed(c.localization_pct[t]);
      out << '\n';
    }
  }
  return out.str();
}

std::string summary_json(const Scenario& s, const ExperimentResult& r) {
  std::ostringstream out;
  out << "{\n  \"scenario\": \"" << json_escape(s.name) << "\",\n  \"seed\": " << s.seed
      << ",\n  \"steps\": " << s.episode.steps << ",\n  \"test_environments\": " << s.domain_shift.test_environments
      << ",\n  \"results\": [";
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const MethodCurve& c = r.curves[i];
    double mean = 0;
    for (double v : c.detected_pct) mean += v;
    mean /= static_cast<double>(c.detected_pct.size());
    out << (i ? "," : "") << "\n    {\"layout\": \"" << json_escape(c.layout) << "\", \"method\": \""
        << json_escape(c.method) << "\", \"detected_pct_final\": " << format_fixed(c.detected_pct.back())
        << ", \"detected_pct_mean\": " << format_fixed(mean)
        << ", \"localization_pct_final\": null, \"localization_pct_mean\": null"
        << ", \"seconds\": {\"test\": " << format_fixed(c.test_seconds, 3) << "}}";
  }
  out << "\n  ],\n  \"seconds_total\": " << format_fixed(r.total_seconds, 3) << "\n}\n";
  return out.str();
}

void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
  write_file_atomic(dir + "/scenario.yaml", to_yaml(s));
  write_file_atomic(dir + "/curves.csv", curves_csv(r));
  write_file_atomic(dir + "/summary.json", summary_json(s, r));
}

}  // namespace amm
