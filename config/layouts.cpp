#include "config/layouts.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include "config/fields.h"
#include "config/limits.h"
#include "config/schema.h"

namespace amm::scenario_detail {

namespace fs = std::filesystem;

namespace {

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
      // Each key may be in range and the circle still reach past the limit: its extent
      // (road and rectangular: their keys are their extent) must be within it too.
      if (!(std::fabs(d.center.x) + d.radius <= kMaxCoordinate && std::fabs(d.center.y) + d.radius <= kMaxCoordinate))
        m.fail(blame({m.loc("center"), m.loc("radius")}),
               "the circle " + yaml_point(d.center) + " +- " + format_number(d.radius) +
                   " reaches past |v| <= " + format_number(kMaxCoordinate) + " m, the coordinate limit (" +
                   in_quotes(m.path("center")) + " and " + in_quotes(m.path("radius")) + ")");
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
    case LayoutType::File: out.size_loc = m.loc("path"); break;
  }

  // The increment rule (r * spacing, r ~ U[0,1)) places on average 2 / spacing poles per
  // metre; a CSV has at most one pole per kMinBytesPerCsvPole bytes.
  if (d.type == LayoutType::File) {
    std::error_code ec;
    const auto bytes = fs::file_size(d.file, ec);
    out.expected_poles = ec ? 1 : std::max(1.0, static_cast<double>(bytes) / kMinBytesPerCsvPole);
  } else {
    out.expected_poles = d.expected_poles();
  }
  if (d.type != LayoutType::File && !(out.expected_poles <= kMaxPrototypePoles))
    m.fail(out.size_loc, "layout " + in_quotes(d.name) + " would have about " +
                             format_number(std::round(out.expected_poles)) + " poles; the limit is " +
                             format_number(kMaxPrototypePoles) + " (increase spacing or shorten the layout)");
}

}  // namespace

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

}  // namespace amm::scenario_detail
