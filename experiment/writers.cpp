// The run's outputs: curves.csv, curves_by_seed.csv, comparisons.csv, summary.json,
// the results table and scenario.yaml.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "config/method.h"
#include "core/atomic_file.h"
#include "core/statistics.h"
#include "core/text.h"
#include "experiment/experiment.h"

namespace amm {

namespace fs = std::filesystem;

std::string episode_trace_csv(const EpisodeRecord& record) {
  std::string out =
      "step,x,y,heading_deg,move_x,move_y,new_poles,detected,localized,"
      "est_x,est_y,est_heading_deg,est_map,frame_x,frame_y,frame_heading_deg,action";
  for (int a = 0; a < record.actions; ++a) out += ",q_" + std::to_string(a);
  for (int a = 0; a < record.actions; ++a) out += ",n_" + std::to_string(a);
  out += '\n';
  std::vector<std::string> q, n;  // one step's cells
  const Pose2 start = record.steps.empty() ? Pose2{} : record.steps.front().pose;
  for (std::size_t t = 0; t < record.steps.size(); ++t) {
    const EpisodeStep& step = record.steps[t];
    const Pose2& p = step.pose;
    const Vec2 move = t == 0 ? Vec2{0, 0} : p.p - record.steps[t - 1].pose.p;
    out += std::to_string(t) + ',' + format_fixed(p.p.x) + ',' + format_fixed(p.p.y) + ',' +
           format_fixed(rad2deg(wrap_angle(p.theta))) + ',' + format_fixed(move.x) + ',' + format_fixed(move.y) + ',' +
           std::to_string(step.reward) + ',' + std::to_string(step.detected) + ',' +
           (t < record.localized.size() ? std::to_string(record.localized[t]) : std::string()) + ',';
    const int map = t < record.estimate_maps.size() ? record.estimate_maps[t] : -1;
    if (map >= 0) {
      const Pose2& e = record.estimates[t];
      out += format_fixed(e.p.x) + ',' + format_fixed(e.p.y) + ',' + format_fixed(rad2deg(wrap_angle(e.theta))) + ',';
    } else {
      out += ",,,";
    }
    out += (t < record.estimate_maps.size() ? std::to_string(map) : std::string()) + ',';
    // The local-map frame is the odometry frame, whose origin is the start pose.
    const Pose2 own = start.compose(step.local);
    out += format_fixed(own.p.x) + ',' + format_fixed(own.p.y) + ',' + format_fixed(rad2deg(wrap_angle(own.theta))) +
           ',' + std::to_string(step.action);
    q.assign(static_cast<std::size_t>(record.actions), std::string());
    n.assign(static_cast<std::size_t>(record.actions), std::string());
    if (t < record.scores.size()) {
      for (const ActionScore& sc : record.scores[t]) {
        if (sc.action < 0 || sc.action >= record.actions) continue;
        q[static_cast<std::size_t>(sc.action)] = format_fixed(sc.value);
        if (sc.support >= 0) n[static_cast<std::size_t>(sc.action)] = std::to_string(sc.support);
      }
    }
    for (const std::string& cell : q) out += ',' + cell;
    for (const std::string& cell : n) out += ',' + cell;
    out += '\n';
  }
  return out;
}

std::string curves_csv(const ExperimentResult& r) {
  std::string out =
      "layout,method,step,detected_pct,localization_pct,detected_lo,detected_hi,localization_lo,localization_hi\n";
  for (const MethodCurve& c : r.curves) {
    for (std::size_t t = 0; t < c.detected_pct.size(); ++t) {
      out += c.layout + ',' + c.method + ',' + std::to_string(t) + ',' + format_fixed(c.detected_pct[t]) + ',' +
             format_fixed(c.localization_pct[t]) + ',' + format_fixed(c.detected_lo[t]) + ',' +
             format_fixed(c.detected_hi[t]) + ',' + format_fixed(c.localization_lo[t]) + ',' +
             format_fixed(c.localization_hi[t]) + '\n';
    }
  }
  return out;
}

std::string curves_by_seed_csv(const ExperimentResult& r) {
  std::string out = "seed,layout,method,step,detected_pct,localization_pct,localized_ever_pct\n";
  for (const MethodRun& run : r.runs) {
    const std::vector<double> det = run.detected_pct(), loc = run.localization_pct(), ever = run.localized_ever_pct();
    for (std::size_t t = 0; t < det.size(); ++t) {
      out += std::to_string(run.seed) + ',' + run.layout + ',' + run.method + ',' + std::to_string(t) + ',' +
             format_fixed(det[t]) + ',' + format_fixed(loc[t]) + ',' + format_fixed(ever[t]) + '\n';
    }
  }
  return out;
}

std::string comparisons_csv(const ExperimentResult& r) {
  std::string out = "layout,method,baseline,metric,window,diff,lo,hi\n";
  for (const Comparison& c : r.comparisons) {
    out += c.layout + ',' + c.method + ',' + c.baseline + ',' + c.metric + ',' + c.window + ',' + format_fixed(c.diff) +
           ',' + format_fixed(c.lo) + ',' + format_fixed(c.hi) + '\n';
  }
  return out;
}

namespace {

std::string json_interval(const char* key, double mean, double lo, double hi) {
  return std::string("\"") + key + "\": " + format_fixed(mean) + ", \"" + key + "_lo\": " + format_fixed(lo) + ", \"" +
         key + "_hi\": " + format_fixed(hi);
}

}  // namespace

namespace {

std::string json_number(double v, int digits = 4) { return std::isnan(v) ? "null" : format_fixed(v, digits); }

std::string quality_json(const LocalizationQuality& q) {
  return "\"localization_quality\": {\"error_median_m\": " + json_number(q.error_median_m) +
         ", \"error_p95_m\": " + json_number(q.error_p95_m) +
         ", \"heading_median_deg\": " + json_number(q.heading_median_deg) +
         ", \"heading_p95_deg\": " + json_number(q.heading_p95_deg) +
         ", \"first_localized_step_mean\": " + json_number(q.first_localized_step_mean) +
         ", \"never_localized_pct\": " + json_number(q.never_localized_pct) +
         ", \"losses_per_episode\": " + json_number(q.losses_per_episode) +
         ", \"held_10_pct\": " + json_number(q.held_10_pct) +
         ", \"own_error_median_final_m\": " + json_number(q.own_error_median_final_m) +
         ", \"own_error_p95_final_m\": " + json_number(q.own_error_p95_final_m) + "}";
}

}  // namespace

std::string summary_json(const Scenario& s, const ExperimentResult& r, bool with_seconds) {
  std::ostringstream out;
  out << "{\n  \"scenario\": \"" << json_escape(s.name) << "\",\n  \"seed\": " << s.seed << ",\n  \"seeds\": [";
  for (std::size_t k = 0; k < r.seeds.size(); ++k) out << (k ? ", " : "") << r.seeds[k];
  out << "],\n  \"steps\": " << s.episode.steps << ",\n  \"train_environments\": " << s.domain_shift.train_environments
      << ",\n  \"test_environments\": " << s.domain_shift.test_environments
      << ",\n  \"confidence\": 0.95,\n  \"results\": [";
  const std::size_t methods = s.methods.size();
  for (std::size_t i = 0; i < r.curves.size(); ++i) {
    const MethodCurve& c = r.curves[i];
    const std::size_t l = i / methods, m = i % methods;
    const Interval& dm = c.detected_mean;
    const Interval& lm = c.localization_mean;
    out << (i ? "," : "") << "\n    {\"layout\": \"" << json_escape(c.layout) << "\", \"method\": \""
        << json_escape(c.method) << "\", \"reference\": " << (method_spec(c.method).reference ? "true" : "false")
        << ", "
        << json_interval("detected_pct_final", c.detected_pct.back(), c.detected_lo.back(), c.detected_hi.back())
        << ", " << json_interval("detected_pct_mean", dm.mean, dm.lo, dm.hi) << ", "
        << json_interval("localization_pct_final", c.localization_pct.back(), c.localization_lo.back(),
                         c.localization_hi.back())
        << ", " << json_interval("localization_pct_mean", lm.mean, lm.lo, lm.hi) << ", "
        << json_interval("localized_ever_pct_final", c.localized_ever_pct.back(), c.localized_ever_lo.back(),
                         c.localized_ever_hi.back())
        << ", " << quality_json(localization_quality(s, r, l, m)) << ", \"model_items\": " << c.model_items
        << ", \"model_bytes\": " << c.model_bytes << ", \"train_steps\": " << c.train_steps;
    if (with_seconds) {
      out << ", \"seconds\": {\"explore\": " << format_fixed(c.seconds.explore, 3)
          << ", \"cluster\": " << format_fixed(c.seconds.cluster, 3)
          << ", \"train\": " << format_fixed(c.seconds.train, 3) << ", \"test\": " << format_fixed(c.seconds.test, 3)
          << ", \"test_layout\": " << format_fixed(c.seconds.test_layout, 3)
          << ", \"reused\": " << (c.seconds.reused ? "true" : "false") << "}";
    }
    out << "}";
  }
  out << "\n  ],\n  \"comparisons\": [";
  for (std::size_t i = 0; i < r.comparisons.size(); ++i) {
    const Comparison& c = r.comparisons[i];
    out << (i ? "," : "") << "\n    {\"layout\": \"" << json_escape(c.layout) << "\", \"method\": \""
        << json_escape(c.method) << "\", \"baseline\": \"" << json_escape(c.baseline) << "\", \"metric\": \""
        << c.metric << "\", \"window\": \"" << c.window << "\", \"diff\": " << format_fixed(c.diff)
        << ", \"lo\": " << format_fixed(c.lo) << ", \"hi\": " << format_fixed(c.hi) << "}";
  }
  out << "\n  ]";
  if (with_seconds) {
    const RunTiming& tm = r.timing;
    // One line with seconds_total (what tools that drop the wall times drop).
    out << ",\n  \"seconds_total\": " << format_fixed(r.total_seconds, 3)
        << ", \"timing\": {\"environments\": " << format_fixed(tm.environments, 3)
        << ", \"stages_read\": " << format_fixed(tm.stages_read, 3) << ", \"models\": " << format_fixed(tm.models, 3)
        << ", \"models_trained\": " << tm.models_trained << ", \"models_loaded\": " << tm.models_loaded
        << ", \"aggregate\": " << format_fixed(tm.aggregate, 3) << ", \"figures\": " << format_fixed(tm.figures, 3)
        << ", \"layouts\": [";
    for (std::size_t l = 0; l < tm.layouts.size(); ++l) {
      const RunTiming::Layout& lt = tm.layouts[l];
      out << (l ? ", " : "") << "{\"layout\": \"" << json_escape(lt.name)
          << "\", \"explore\": " << format_fixed(lt.explore, 3) << ", \"cluster\": " << format_fixed(lt.cluster, 3)
          << ", \"train\": " << format_fixed(lt.train, 3) << ", \"test\": " << format_fixed(lt.test, 3)
          << ", \"stages_run\": " << lt.stages_run << ", \"stages_reused\": " << lt.stages_reused << "}";
    }
    out << "]}";
  }
  out << "\n}\n";
  return out.str();
}

namespace {

// "mean [lo, hi]", or with one replicate "mean (n = 1, no interval)": a single seed has
// no spread to estimate.
std::string table_cell(double mean, double lo, double hi, std::size_t replicates) {
  char buf[64];
  if (replicates < 2) {
    std::snprintf(buf, sizeof buf, "%6.2f (n = 1, no interval)", mean);
  } else {
    std::snprintf(buf, sizeof buf, "%6.2f [%6.2f, %6.2f]", mean, lo, hi);
  }
  return buf;
}

}  // namespace

std::string results_table(const ExperimentResult& r) {
  std::string out;
  char buf[256];
  const bool one = r.seeds.size() < 2;
  std::snprintf(buf, sizeof buf, "  %-12s %-20s %-28s %s\n", "layout", "method",
                one ? "detected % (t=T)" : "detected % (t=T) [95% CI]",
                one ? "localized % (t=T)" : "localized % (t=T) [95% CI]");
  out += buf;
  for (const MethodCurve& c : r.curves) {
    std::snprintf(
        buf, sizeof buf, "  %-12s %-20s %-28s %s\n", c.layout.c_str(), c.method.c_str(),
        table_cell(c.detected_pct.back(), c.detected_lo.back(), c.detected_hi.back(), c.replicates).c_str(),
        table_cell(c.localization_pct.back(), c.localization_lo.back(), c.localization_hi.back(), c.replicates)
            .c_str());
    out += buf;
  }
  bool header = false;
  for (const Comparison& c : r.comparisons) {
    if (c.window != "final") continue;
    if (!header) {
      out += one ? "  paired differences at t=T, method - baseline [95% bootstrap CI over episodes only: one seed, no "
                   "training noise] (* excludes 0):\n"
                 : "  paired differences at t=T, method - baseline [95% bootstrap CI] (* excludes 0):\n";
      header = true;
    }
    const bool sig = c.lo > 0 || c.hi < 0;
    std::snprintf(buf, sizeof buf, "  %-12s %-20s - %-14s %-12s %+7.2f [%+7.2f, %+7.2f]%s\n", c.layout.c_str(),
                  c.method.c_str(), c.baseline.c_str(), c.metric.c_str(), c.diff, c.lo, c.hi, sig ? " *" : "");
    out += buf;
  }
  return out;
}

std::string timing_table(const Scenario& s, const ExperimentResult& r) {
  const RunTiming& tm = r.timing;
  std::string out;
  char buf[512];
  const auto line = [&](const char* part, double seconds, const std::string& note) {
    std::snprintf(buf, sizeof buf, "  %-22s %9.1f s%s%s\n", part, seconds, note.empty() ? "" : "  ", note.c_str());
    out += buf;
  };
  int run = 0, reused = 0;
  for (const RunTiming::Layout& lt : tm.layouts) {
    run += lt.stages_run;
    reused += lt.stages_reused;
  }
  std::snprintf(buf, sizeof buf, "where the time went (%.1f s wall):\n", r.total_seconds + tm.figures);
  out += buf;
  line("environments", tm.environments, "");
  line("finished stages read", tm.stages_read, std::to_string(reused) + " reused");
  line("models", tm.models,
       std::to_string(tm.models_trained) + " trained, " + std::to_string(tm.models_loaded) + " loaded" +
           (tm.models_trained > 1 ? " (side by side: the model seconds below add up to more)" : ""));
  for (const RunTiming::Layout& lt : tm.layouts) {
    if (lt.explore + lt.cluster + lt.train == 0) continue;
    char note[160];
    std::snprintf(note, sizeof note, "model seconds: explore %.1f, place classes %.1f, Q-learning %.1f", lt.explore,
                  lt.cluster, lt.train);
    line(("  " + lt.name).c_str(), lt.explore + lt.cluster + lt.train, note);
  }
  double test = 0;
  for (const RunTiming::Layout& lt : tm.layouts) test += lt.test;
  line("test stages", test, std::to_string(run) + " run (a method on a layout in a replicate)");
  const std::size_t methods = s.methods.size();
  for (std::size_t l = 0; l < tm.layouts.size(); ++l) {
    const RunTiming::Layout& lt = tm.layouts[l];
    if (lt.stages_run == 0) continue;
    std::string note = "episode seconds:";
    for (std::size_t m = 0; m < methods && l * methods + m < r.curves.size(); ++m) {
      const MethodCurve& c = r.curves[l * methods + m];
      if (c.seconds.test == 0) continue;
      std::snprintf(buf, sizeof buf, " %s %.1f", c.method.c_str(), c.seconds.test);
      note += buf;
    }
    line(("  " + lt.name).c_str(), lt.test, note);
  }
  line("aggregate", tm.aggregate, "");
  if (tm.figures > 0) line("figures and videos", tm.figures, "");
  return out;
}

void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create " + dir + ": " + ec.message());
  write_file_atomic(dir + "/scenario.yaml", to_yaml(s));
  write_file_atomic(dir + "/curves.csv", curves_csv(r));
  write_file_atomic(dir + "/curves_by_seed.csv", curves_by_seed_csv(r));
  write_file_atomic(dir + "/comparisons.csv", comparisons_csv(r));
  write_file_atomic(dir + "/summary.json", summary_json(s, r));
}

}  // namespace amm
