// What a run's episodes add up to: per-step curves, their intervals over replicates and
// the paired comparisons (docs/DESIGN.md, "Statistics").
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "config/method.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "core/statistics.h"
#include "experiment/experiment.h"

namespace amm {

namespace {

// Per step t: scale * (the sum over episodes of what add() puts in out[t]) / episodes.
template <class AddEpisode>
std::vector<double> mean_over_episodes(const std::vector<EpisodeOutcome>& episodes, double scale, AddEpisode add) {
  std::vector<double> out;
  if (episodes.empty()) return out;
  out.assign(episodes.front().detected.size(), 0.0);
  for (const EpisodeOutcome& o : episodes) add(o, out);
  for (double& v : out) v = scale * v / static_cast<double>(episodes.size());
  return out;
}

}  // namespace

std::vector<double> MethodRun::detected_pct() const {
  return mean_over_episodes(episodes, 1.0, [](const EpisodeOutcome& o, std::vector<double>& out) {
    for (std::size_t t = 0; t < out.size(); ++t) out[t] += o.detected_pct(t);
  });
}

std::vector<double> MethodRun::localization_pct() const {
  return mean_over_episodes(episodes, 100.0, [](const EpisodeOutcome& o, std::vector<double>& out) {
    for (std::size_t t = 0; t < out.size(); ++t) out[t] += o.localized[t];
  });
}

std::vector<double> MethodRun::localized_ever_pct() const {
  return mean_over_episodes(episodes, 100.0, [](const EpisodeOutcome& o, std::vector<double>& out) {
    bool ever = false;
    for (std::size_t t = 0; t < out.size(); ++t) {
      ever = ever || o.localized[t];
      out[t] += ever;
    }
  });
}

namespace {

// The nearest-rank p-quantile of v (sorted in place); NaN for none.
double nearest_rank(std::vector<double>& v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(p * static_cast<double>(v.size()));
  const std::size_t i = rank < 1 ? 0 : static_cast<std::size_t>(rank) - 1;
  return v[std::min(i, v.size() - 1)];
}

}  // namespace

LocalizationQuality localization_quality(const Scenario& s, const ExperimentResult& r, std::size_t l, std::size_t m) {
  LocalizationQuality q;
  std::vector<double> error, heading, own_final, first;
  long episodes = 0, never = 0, losses = 0, held = 0, held_of = 0;
  constexpr std::size_t kHold = 10;
  for (std::size_t k = 0; k < r.seeds.size(); ++k) {
    for (const EpisodeOutcome& o : run_at(s, r, k, l, m).episodes) {
      ++episodes;
      const std::size_t steps = o.localized.size();
      int first_t = -1;
      for (std::size_t t = 0; t < steps; ++t) {
        if (!o.localized[t]) {
          if (t > 0 && o.localized[t - 1]) ++losses;
          continue;
        }
        if (first_t < 0) first_t = static_cast<int>(t);
        if (t < o.position_error.size()) error.push_back(o.position_error[t]);
        if (t < o.heading_error.size()) heading.push_back(o.heading_error[t]);
        if (t + kHold < steps) {
          ++held_of;
          held += o.localized[t + kHold];
        }
      }
      if (first_t < 0) {
        ++never;
      } else {
        first.push_back(first_t);
      }
      if (!o.own_error.empty()) own_final.push_back(o.own_error.back());
    }
  }
  if (episodes == 0) return q;
  q.error_median_m = nearest_rank(error, 0.5);
  q.error_p95_m = nearest_rank(error, 0.95);
  q.heading_median_deg = nearest_rank(heading, 0.5);
  q.heading_p95_deg = nearest_rank(heading, 0.95);
  if (!first.empty()) q.first_localized_step_mean = mean_of(first);
  q.never_localized_pct = 100.0 * static_cast<double>(never) / static_cast<double>(episodes);
  q.losses_per_episode = static_cast<double>(losses) / static_cast<double>(episodes);
  if (held_of > 0) q.held_10_pct = 100.0 * static_cast<double>(held) / static_cast<double>(held_of);
  q.own_error_median_final_m = nearest_rank(own_final, 0.5);
  q.own_error_p95_final_m = nearest_rank(own_final, 0.95);
  return q;
}

std::vector<std::string> comparison_baselines(const Scenario& s) {
  std::vector<std::string> out;
  if (std::find(s.methods.begin(), s.methods.end(), "random") != s.methods.end()) out.push_back("random");
  for (const std::string& b : s.output.baselines) {
    if (std::find(out.begin(), out.end(), b) == out.end()) out.push_back(b);
  }
  return out;
}

namespace {

// One curve's statistics, replicate by replicate: its three series (detected,
// localization, localized ever; steps 0..T each) and the means over steps of the first
// two, bootstrapped together (core/statistics.h, replicate_bootstrap) from the curve's own
// stream, and split back into the curve.
void curve_intervals(const Scenario& s, const std::vector<std::vector<double>>& det,
                     const std::vector<std::vector<double>>& loc, const std::vector<std::vector<double>>& ever,
                     MethodCurve& c) {
  if (det.empty()) return;
  const std::size_t steps = det.front().size();
  std::vector<std::vector<double>> values(det.size());
  for (std::size_t k = 0; k < det.size(); ++k) {
    std::vector<double>& v = values[k];
    v.reserve(3 * steps + 2);
    for (const auto* series : {&det, &loc, &ever}) v.insert(v.end(), (*series)[k].begin(), (*series)[k].end());
    v.push_back(mean_of(det[k]));
    v.push_back(mean_of(loc[k]));
  }
  Rng rng = Rng::stream(s.seed, "bootstrap-curves/" + c.layout + "/" + c.method, 0);
  const std::vector<Interval> iv = replicate_bootstrap(values, s.output.bootstrap_resamples, rng);
  std::size_t j = 0;
  const auto take = [&](std::vector<double>& mean, std::vector<double>& lo, std::vector<double>& hi) {
    mean.clear();
    lo.clear();
    hi.clear();
    for (std::size_t t = 0; t < steps; ++t, ++j) {
      mean.push_back(iv[j].mean);
      lo.push_back(iv[j].lo);
      hi.push_back(iv[j].hi);
    }
  };
  take(c.detected_pct, c.detected_lo, c.detected_hi);
  take(c.localization_pct, c.localization_lo, c.localization_hi);
  take(c.localized_ever_pct, c.localized_ever_lo, c.localized_ever_hi);
  c.detected_mean = iv[j];
  c.localization_mean = iv[j + 1];
}

}  // namespace

double episode_value(const EpisodeOutcome& o, const std::string& metric, const std::string& window, int early_steps) {
  const std::size_t n = o.detected.size();
  const auto at = [&](std::size_t t) { return metric == "detected" ? o.detected_pct(t) : 100.0 * o.localized[t]; };
  if (window == "final") return at(n - 1);
  const std::size_t last = window == "early" ? std::min(n, static_cast<std::size_t>(early_steps) + 1) : n;
  double sum = 0;
  for (std::size_t t = 0; t < last; ++t) sum += at(t);
  return sum / static_cast<double>(last);
}

void aggregate(const Scenario& s, ExperimentResult& r, int threads) {
  const std::size_t seeds = r.seeds.size(), layouts = s.layouts.size(), methods = s.methods.size();
  if (r.runs.size() != seeds * layouts * methods) throw std::logic_error("aggregate: runs do not match the scenario");
  r.curves.assign(layouts * methods, MethodCurve{});
  // Each curve bootstraps from its own stream (any thread count, same bytes).
  parallel_for(layouts * methods, threads, [&](std::size_t i) {
    const std::size_t l = i / methods, m = i % methods;
    MethodCurve& c = r.curves[i];
    c.layout = s.layouts[l].name;
    c.method = s.methods[m];
    c.replicates = seeds;
    std::vector<std::vector<double>> det, loc, ever;
    c.seconds.reused = true;
    for (std::size_t k = 0; k < seeds; ++k) {
      const MethodRun& run = run_at(s, r, k, l, m);
      det.push_back(run.detected_pct());
      loc.push_back(run.localization_pct());
      ever.push_back(run.localized_ever_pct());
      c.seconds.explore += run.seconds.explore;
      c.seconds.cluster += run.seconds.cluster;
      c.seconds.train += run.seconds.train;
      c.seconds.test += run.seconds.test;
      c.seconds.test_layout += run.seconds.test_layout;
      c.seconds.reused = c.seconds.reused && run.seconds.reused;
    }
    curve_intervals(s, det, loc, ever, c);
    const MethodRun& first = run_at(s, r, 0, l, m);
    c.model_items = first.model_items;
    c.model_bytes = first.model_bytes;
    c.train_steps = first.train_steps;
  });

  // Paired comparisons, each from its own bootstrap stream (any thread count, same bytes).
  r.comparisons.clear();
  std::vector<std::array<std::size_t, 2>> pairs;  // (layout, method) x baseline index
  const std::vector<std::string> baselines = comparison_baselines(s);
  const auto index_of = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(s.methods.begin(), s.methods.end(), name) - s.methods.begin());
  };
  // (method, baseline) pairs: every method against each baseline, then every transfer
  // NAME@LAYOUT against NAME trained in-domain (when NAME is a method and no baseline).
  std::vector<std::array<std::size_t, 2>> against;
  for (const std::string& b : baselines) {
    for (std::size_t m = 0; m < methods; ++m) {
      if (m != index_of(b)) against.push_back({m, index_of(b)});
    }
  }
  for (std::size_t m = 0; m < methods; ++m) {
    const std::string& base = split_method(s.methods[m]).base;
    if (base == s.methods[m] || index_of(base) == methods) continue;
    if (std::find(baselines.begin(), baselines.end(), base) == baselines.end()) against.push_back({m, index_of(base)});
  }
  for (std::size_t l = 0; l < layouts; ++l) {
    for (const auto& [m, bi] : against) {
      const std::string& b = s.methods[bi];
      {
        for (const char* metric : {"detected", "localization"}) {
          for (const char* window : {"final", "mean", "early"}) {
            if (std::string(window) == "early" && s.output.early_steps <= 0) continue;
            Comparison c;
            c.layout = s.layouts[l].name;
            c.method = s.methods[m];
            c.baseline = b;
            c.metric = metric;
            c.window = window;
            r.comparisons.push_back(c);
            pairs.push_back({l * methods + m, l * methods + bi});
          }
        }
      }
    }
  }
  parallel_for(r.comparisons.size(), threads, [&](std::size_t i) {
    Comparison& c = r.comparisons[i];
    const std::size_t l = pairs[i][0] / methods, m = pairs[i][0] % methods, b = pairs[i][1] % methods;
    std::vector<std::vector<double>> d(seeds);
    for (std::size_t k = 0; k < seeds; ++k) {
      const MethodRun& a = run_at(s, r, k, l, m);
      const MethodRun& z = run_at(s, r, k, l, b);
      for (std::size_t e = 0; e < a.episodes.size(); ++e) {
        d[k].push_back(episode_value(a.episodes[e], c.metric, c.window, s.output.early_steps) -
                       episode_value(z.episodes[e], c.metric, c.window, s.output.early_steps));
      }
    }
    if (d.front().empty()) return;
    Rng rng = Rng::stream(
        s.seed, "bootstrap/" + c.layout + "/" + c.method + "/" + c.baseline + "/" + c.metric + "/" + c.window, 0);
    const Interval iv = paired_bootstrap(d, s.output.bootstrap_resamples, rng);
    c.diff = iv.mean;
    c.lo = iv.lo;
    c.hi = iv.hi;
  });
}

}  // namespace amm
