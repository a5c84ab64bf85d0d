#include "figures/sweep_figures.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "config/method.h"
#include "core/text.h"
#include "figures/experiment_figures.h"
#include "render/figure_file.h"

namespace amm {

namespace {

struct Axis {
  std::vector<double> x;
  std::vector<std::string> labels;
  std::string name;
};

constexpr double kLogAxisGap = 0.05;  // of the span: closer neighbours make the axis logarithmic

// The x axis the overrides imply (the header's rule).
Axis sweep_axis(const std::vector<std::vector<std::string>>& overrides) {
  Axis a;
  std::vector<std::string> keys;  // point 0's; every point must set the same
  bool numeric = !overrides.empty();
  for (std::size_t i = 0; i < overrides.size() && numeric; ++i) {
    std::optional<double> value;
    std::vector<std::string> point_keys;
    if (overrides[i].empty()) numeric = false;
    for (const std::string& o : overrides[i]) {
      const std::size_t eq = o.find('=');
      const auto v = eq == std::string::npos ? std::nullopt : parse_double(o.substr(eq + 1));
      if (!v || !std::isfinite(*v) || (value && *value != *v)) {
        numeric = false;
        break;
      }
      value = v;
      point_keys.push_back(o.substr(0, eq));
    }
    if (i == 0) keys = point_keys;
    if (!numeric || point_keys != keys) {
      numeric = false;
      break;
    }
    if (!a.x.empty() && *value <= a.x.back()) {
      numeric = false;
      break;
    }
    a.x.push_back(*value);
    a.labels.push_back(format_number(*value));
  }
  if (numeric) {
    for (std::size_t k = 0; k < keys.size(); ++k) a.name += (k ? " = " : "") + keys[k];
    // Values crowded at one end (10, 50, 200, 1000): a logarithmic axis, so no two tick
    // labels run into each other.
    double gap = INFINITY;
    for (std::size_t i = 1; i < a.x.size(); ++i) gap = std::min(gap, a.x[i] - a.x[i - 1]);
    if (a.x.size() > 2 && a.x.front() > 0 && gap < kLogAxisGap * (a.x.back() - a.x.front())) {
      for (double& x : a.x) x = std::log10(x);
      a.name += " (log scale)";
    }
    return a;
  }
  // The points in order, each labelled by its overrides' values (a grid point: "1, 0")
  // when every point sets the same keys, else by its number.
  a = Axis{};
  std::vector<std::string> first_keys;
  bool same_keys = true;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    std::vector<std::string> point_keys;
    std::string values;
    for (const std::string& o : overrides[i]) {
      const std::size_t eq = o.find('=');
      point_keys.push_back(o.substr(0, eq));
      values += (values.empty() ? "" : ", ") + (eq == std::string::npos ? o : o.substr(eq + 1));
    }
    if (i == 0) first_keys = point_keys;
    same_keys = same_keys && point_keys == first_keys && !point_keys.empty();
    a.x.push_back(static_cast<double>(i));
    a.labels.push_back(values);
  }
  if (same_keys) {
    for (std::size_t k = 0; k < first_keys.size(); ++k) a.name += (k ? ", " : "") + first_keys[k];
  } else {
    for (std::size_t i = 0; i < a.labels.size(); ++i) a.labels[i] = "point " + std::to_string(i);
    a.name = "sweep point";
  }
  return a;
}

}  // namespace

SweepFigureInput sweep_figure_input(const std::vector<std::vector<std::string>>& overrides,
                                    const std::vector<ExperimentResult>& results) {
  const Axis axis = sweep_axis(overrides);
  SweepFigureInput in;
  in.x = axis.x;
  in.x_labels = axis.labels;
  std::vector<std::string> layouts, methods;
  for (const ExperimentResult& r : results)
    for (const MethodCurve& c : r.curves) {
      if (std::find(layouts.begin(), layouts.end(), c.layout) == layouts.end()) layouts.push_back(c.layout);
      if (std::find(methods.begin(), methods.end(), c.method) == methods.end()) methods.push_back(c.method);
    }
  const std::size_t n = results.size();
  for (const std::string& layout : layouts) {
    SweepColumn col;
    col.title = upper_case(layout);
    for (const std::string& method : methods) {
      SweepSeries top, bottom;
      top.name = bottom.name = method_display(method);
      top.dashed = bottom.dashed = method_spec(method).reference;
      top.values.assign(n, NAN);
      bottom.values.assign(n, NAN);
      bool bars = true;
      for (std::size_t i = 0; i < n; ++i) bars = bars && results[i].seeds.size() > 1;
      if (bars) {
        top.lo = top.hi = bottom.lo = bottom.hi = std::vector<double>(n, NAN);
      }
      bool any = false;
      for (std::size_t i = 0; i < n; ++i) {
        for (const MethodCurve& c : results[i].curves) {
          if (c.layout != layout || c.method != method || c.detected_pct.empty()) continue;
          any = true;
          top.values[i] = c.detected_pct.back();
          bottom.values[i] = c.localization_pct.back();
          if (bars) {
            top.lo[i] = c.detected_lo.back();
            top.hi[i] = c.detected_hi.back();
            bottom.lo[i] = c.localization_lo.back();
            bottom.hi[i] = c.localization_hi.back();
          }
        }
      }
      if (!any) continue;
      col.top.push_back(std::move(top));
      col.bottom.push_back(std::move(bottom));
    }
    in.columns.push_back(std::move(col));
  }
  return in;
}

SweepFigureDef sweep_figure_def(const std::string& name, const std::vector<std::vector<std::string>>& overrides,
                                const std::vector<ExperimentResult>& results) {
  SweepFigureDef def;
  def.x_label = sweep_axis(overrides).name;
  // Wide enough for the x axis name (estimated as wrap_text() does, 0.9 cap heights a
  // character at the axis label's 12 px, plus the panel's margins).
  def.column_width = std::max(def.column_width, static_cast<int>(0.9 * 12.1 * def.x_label.size()) + 110);
  std::size_t seeds = results.empty() ? 0 : results.front().seeds.size();
  for (const ExperimentResult& r : results) seeds = std::min(seeds, r.seeds.size());
  const std::string bars = seeds > 1 ? "Bars: 95 % bootstrap intervals over the replicates. " : "n = 1, no interval. ";
  def.title = "sweep " + name + ": " + std::to_string(overrides.size()) + " x " + std::to_string(seeds) +
              (seeds == 1 ? " seed" : " seeds");
  def.caption = bars +
                "Each point is a whole run of the base scenario with the overrides shown on the x axis. Top: "
                "landmarks detected by the last step, bottom: steps localized at the last step (position error "
                "within localization.success_radius), mean over replicates. Reference policies dashed, hollow "
                "markers. " +
                std::string(kFigureNames);
  return def;
}

std::vector<std::string> write_sweep_figures(const std::string& dir, const std::string& name,
                                             const std::vector<std::vector<std::string>>& overrides,
                                             const std::vector<ExperimentResult>& results) {
  const SweepFigureInput in = sweep_figure_input(overrides, results);
  const SweepFigureDef def = sweep_figure_def(name, overrides, results);
  std::vector<std::string> out;
  for (FigureFormat f : {FigureFormat::png, FigureFormat::svg}) {
    const std::unique_ptr<Canvas> canvas = make_figure_canvas(f);
    draw_sweep_figure(*canvas, in, def);
    const std::string path = dir + "/sweep." + figure_format_name(f);
    write_figure(*canvas, f, path);
    out.push_back(path);
  }
  return out;
}

}  // namespace amm
