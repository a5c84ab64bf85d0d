#include "sim/layout.h"

#include <cmath>
#include <string_view>

#include "core/atomic_file.h"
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

}  // namespace

PoleMap make_prototype(const LayoutDef& def, Rng& rng) {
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
    case LayoutType::File:
      m = read_pole_csv(def.file);
      break;
  }
  return m;
}

PoleMap read_pole_csv(const std::string& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const IoError& e) {
    throw LayoutError(e.what());
  }
  return parse_pole_csv(text, path);
}

PoleMap parse_pole_csv(const std::string& text, const std::string& name) {
  PoleMap m;
  int line_no = 0;
  bool first_data_or_header = true;
  for (std::string_view line : split(text, '\n')) {
    ++line_no;
    line = trim(line);
    if (line.empty() || line.front() == '#') continue;
    const auto fields = split(line, ',');
    const bool first = first_data_or_header;
    first_data_or_header = false;
    if (fields.size() < 2) {
      throw LayoutError(name + ":" + std::to_string(line_no) + ": expected 'x,y', got '" + std::string(line) + "'");
    }
    const auto x = parse_double(fields[0]);
    const auto y = parse_double(fields[1]);
    if (!x || !y) {
      if (first && !parse_double(fields[0]) && !parse_double(fields[1])) continue;  // a header line
      throw LayoutError(name + ":" + std::to_string(line_no) + ": expected two numbers 'x,y', got '" +
                        std::string(line) + "'");
    }
    if (std::fabs(*x) > 1e7 || std::fabs(*y) > 1e7) {
      throw LayoutError(name + ":" + std::to_string(line_no) + ": coordinate out of range (|v| <= 1e7 m)");
    }
    add(m, {*x, *y});
  }
  if (m.empty()) throw LayoutError(name + ": no poles (expected 'x,y' lines)");
  return m;
}

}  // namespace amm
