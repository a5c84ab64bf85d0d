#include "sim/layout.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "core/atomic_file.h"
#include "core/def_check.h"
#include "core/text.h"

namespace amm {

const char* layout_type_name(LayoutType t) {
  switch (t) {
    case LayoutType::Circular: return "circular";
    case LayoutType::Road: return "road";
    case LayoutType::Rectangular: return "rectangular";
    case LayoutType::File: return "file";
  }
  return "?";
}

namespace {

void add(PoleMap& m, Vec2 p) { m.poles.push_back({static_cast<float>(p.x), static_cast<float>(p.y)}); }

// The point at arc length s along the rectangle's perimeter, counter-clockwise from lo.
Vec2 perimeter_point(Vec2 lo, Vec2 hi, double s) {
  const double w = hi.x - lo.x, h = hi.y - lo.y;
  if (s < w) return {lo.x + s, lo.y};
  s -= w;
  if (s < h) return {hi.x, lo.y + s};
  s -= h;
  if (s < w) return {hi.x - s, hi.y};
  s -= w;
  return {lo.x, hi.y - s};
}

void check_point(Vec2 p, const char* what_x, const char* what_y) {
  check_closed(p.x, -kMaxPoleCoordinate, kMaxPoleCoordinate, what_x);
  check_closed(p.y, -kMaxPoleCoordinate, kMaxPoleCoordinate, what_y);
}

}  // namespace

double LayoutDef::expected_poles() const {
  switch (type) {
    case LayoutType::Circular: return count;
    case LayoutType::Road: return 2 * (road_end_x - road_start.x) / spacing + 1;
    case LayoutType::Rectangular: return 2 * 2 * ((rect_max.x - rect_min.x) + (rect_max.y - rect_min.y)) / spacing + 1;
    case LayoutType::File: return 0;
  }
  return 0;
}

void LayoutDef::validate() const {
  check_positive(pole_radius, 100, "layout.pole_radius");
  switch (type) {
    case LayoutType::Circular:
      check_point(center, "layout.center.x", "layout.center.y");
      check_positive(radius, 1e5, "layout.radius");
      check_closed(count, 1, 1e6, "layout.count");
      // The extent, not only each key: every pole within the coordinate limit.
      if (!(std::fabs(center.x) + radius <= kMaxPoleCoordinate && std::fabs(center.y) + radius <= kMaxPoleCoordinate))
        fail_def("layout.radius", "center +- radius must lie within |v| <= 100000 m");
      break;
    case LayoutType::Road:
      check_point(road_start, "layout.start.x", "layout.start.y");
      check_closed(road_end_x, -kMaxPoleCoordinate, kMaxPoleCoordinate, "layout.end_x");
      check_positive(spacing, 1e5, "layout.spacing");
      if (!(road_end_x > road_start.x)) fail_def("layout.end_x", "must be greater than start.x");
      break;
    case LayoutType::Rectangular:
      check_point(rect_min, "layout.min.x", "layout.min.y");
      check_point(rect_max, "layout.max.x", "layout.max.y");
      check_positive(spacing, 1e5, "layout.spacing");
      if (!(rect_max.x > rect_min.x && rect_max.y > rect_min.y))
        fail_def("layout.max", "must be greater than min in both x and y");
      break;
    case LayoutType::File:
      if (file.empty()) fail_def("layout.path", "must not be empty for a file layout");
      return;
    default: fail_def("layout.type", "is not a layout type");
  }
  if (!(expected_poles() <= kMaxPrototypePoles)) {
    fail_def("layout", "would have more than 10^7 poles (kMaxPrototypePoles; increase spacing or shorten it)");
  }
}

PoleMap make_prototype(const LayoutDef& def, Rng& rng) {
  def.validate();
  PoleMap m;
  switch (def.type) {
    case LayoutType::Circular:
      m.poles.reserve(static_cast<std::size_t>(def.count));
      for (int i = 0; i < def.count; ++i) {
        const double a = (i + rng.uniform()) * 2.0 * M_PI / def.count;
        add(m, {def.center.x + def.radius * std::cos(a), def.center.y + def.radius * std::sin(a)});
      }
      break;
    case LayoutType::Road:
      for (double x = def.road_start.x; x <= def.road_end_x; x += rng.uniform() * def.spacing) {
        add(m, {x, def.road_start.y});
      }
      break;
    case LayoutType::Rectangular: {
      const double perimeter = 2.0 * ((def.rect_max.x - def.rect_min.x) + (def.rect_max.y - def.rect_min.y));
      for (double s = 0; s < perimeter; s += rng.uniform() * def.spacing) {
        add(m, perimeter_point(def.rect_min, def.rect_max, s));
      }
      break;
    }
    case LayoutType::File: m = read_pole_csv(def.file); break;
  }
  return m;
}

PoleMap read_pole_csv(const std::string& path) { return parse_pole_csv(read_file(path, kMaxPoleCsvBytes), path); }

PoleMap parse_pole_csv(const std::string& text_in, const std::string& name) {
  // A leading UTF-8 byte order mark (spreadsheets write one) is skipped, as the YAML
  // reader skips it (docs/RELIABILITY.md); columns count from after it.
  std::string_view text = text_in;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  PoleMap m;
  int line_no = 0;
  bool first = true;
  std::size_t ix = 0, iy = 1;  // columns of x and y
  const auto at = [&](std::size_t col) {
    return one_line(name, 400) + ":" + std::to_string(line_no) + ":" + std::to_string(col + 1) + ": ";
  };
  for (std::string_view raw : split(text, '\n')) {
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    const std::size_t indent = static_cast<std::size_t>(line.data() - raw.data());
    const auto fields = split(line, ',');
    // Column (0-based, in the raw line) where field k starts.
    const auto column = [&](std::size_t k) {
      std::size_t c = indent;
      for (std::size_t i = 0; i < k && i < fields.size(); ++i) c += fields[i].size() + 1;
      return c;
    };
    const bool header = first && std::none_of(fields.begin(), fields.end(),
                                              [](std::string_view f) { return parse_double(f).has_value(); });
    first = false;
    if (header) {
      std::optional<std::size_t> hx, hy;
      for (std::size_t k = 0; k < fields.size(); ++k) {
        std::string f(trim(fields[k]));
        if (f.size() >= 2 && f.front() == '"' && f.back() == '"') f = f.substr(1, f.size() - 2);
        std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return std::tolower(c); });
        auto& slot = f == "x" ? hx : f == "y" ? hy : hx;
        if (f != "x" && f != "y") continue;
        if (slot) throw LayoutError(at(column(k)) + "column '" + f + "' is named twice in the header");
        slot = k;
      }
      if (!hx || !hy)
        throw LayoutError(at(indent) + "the header must name the columns x and y (e.g. 'x,y' or 'pole,x,y'), got '" +
                          one_line(line, 80) + "'");
      ix = *hx;
      iy = *hy;
      continue;
    }
    const std::size_t need = std::max(ix, iy) + 1;
    if (fields.size() < need) {
      throw LayoutError(at(indent) + "expected " + std::to_string(need) + " fields (" +
                        (need == 2
                             ? std::string("x,y")
                             : "x in column " + std::to_string(ix + 1) + ", y in column " + std::to_string(iy + 1)) +
                        "), got '" + one_line(line, 80) + "'");
    }
    double v[2];
    const std::size_t cols[2] = {ix, iy};
    for (int a = 0; a < 2; ++a) {
      const auto d = parse_double(fields[cols[a]]);
      if (!d)
        throw LayoutError(at(column(cols[a])) + "expected a number for " + (a == 0 ? "x" : "y") + ", got '" +
                          one_line(trim(fields[cols[a]]), 80) + "'");
      if (std::fabs(*d) > kMaxPoleCoordinate)
        throw LayoutError(at(column(cols[a])) + "coordinate " + one_line(trim(fields[cols[a]]), 40) +
                          " out of range (|v| <= 100000 m: poles are stored as floats, which carry that to 4 mm)");
      v[a] = *d;
    }
    if (m.size() >= kMaxFilePoles)
      throw LayoutError(at(indent) + "more than " + std::to_string(kMaxFilePoles) + " poles");
    add(m, {v[0], v[1]});
  }
  if (m.empty()) throw LayoutError(one_line(name, 400) + ": no poles (expected 'x,y' lines)");
  return m;
}

}  // namespace amm
