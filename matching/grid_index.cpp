#include "matching/grid_index.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace amm {

GridIndex::GridIndex(const std::vector<Vec2>& points, double cell, double reach)
    : cell_(cell), inv_(1.0 / cell), reach_(reach) {
  if (!(cell > 0) || !(reach >= 0) || !(reach <= cell)) throw std::invalid_argument("GridIndex: bad cell or reach");
  Box box{{0, 0}, {0, 0}};
  if (!points.empty()) box = {points[0], points[0]};
  for (const Vec2& p : points) {
    box.lo = {std::min(box.lo.x, p.x), std::min(box.lo.y, p.y)};
    box.hi = {std::max(box.hi.x, p.x), std::max(box.hi.y, p.y)};
  }
  origin_ = {box.lo.x - 2 * cell, box.lo.y - 2 * cell};
  // Two empty cells beyond the box on every side.
  const double nx = std::floor((box.hi.x - origin_.x) * inv_) + 3, ny = std::floor((box.hi.y - origin_.y) * inv_) + 3;
  const double filings = static_cast<double>(points.size()) * (reach > 0 ? 4 : 1);
  dense_ = nx * ny <= std::max(65536.0, 4 * filings);
  std::uint64_t buckets = 0;
  if (dense_) {
    width_ = static_cast<std::int64_t>(nx);
    max_x_ = nx - 1;
    max_y_ = ny - 1;
    buckets = static_cast<std::uint64_t>(nx * ny);
  } else {
    max_x_ = max_y_ = 0x1.0p52;
    buckets = std::bit_ceil<std::uint64_t>(std::max<std::uint64_t>(16, 2 * static_cast<std::uint64_t>(filings)));
    shift_ = 64 - std::countr_zero(buckets);
  }
  // (bucket, id) of every filing: a point goes to each cell within `reach` of it (the
  // range is widened by far more than the rounding of cell bounds, so no cell it
  // touches is left out; an extra cell costs nothing, a query checks distances).
  std::vector<std::pair<std::uint64_t, std::uint32_t>> filed;
  filed.reserve(static_cast<std::size_t>(filings));
  const double magnitude = std::max({std::fabs(box.lo.x), std::fabs(box.lo.y), std::fabs(box.hi.x), std::fabs(box.hi.y), 1.0});
  const double grow = reach > 0 ? reach + 1e-9 * (1 + reach) + 1e-12 * magnitude : 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 p = points[i];
    const std::int64_t own_x = cell_x(p.x), own_y = cell_y(p.y);
    const std::int64_t x0 = cell_x(p.x - grow), x1 = cell_x(p.x + grow);
    const std::int64_t y0 = cell_y(p.y - grow), y1 = cell_y(p.y + grow);
    for (std::int64_t cy = y0; cy <= y1; ++cy) {
      for (std::int64_t cx = x0; cx <= x1; ++cx) {
        // Its own cell (as cell_x/cell_y compute it, whatever the rounding), and the
        // cells whose nearest point to p lies within reach.
        if (cx != own_x || cy != own_y) {
          const double lx = origin_.x + static_cast<double>(cx) * cell_;
          const double ly = origin_.y + static_cast<double>(cy) * cell_;
          const double qx = std::clamp(p.x, lx, lx + cell_), qy = std::clamp(p.y, ly, ly + cell_);
          if ((Vec2{qx, qy} - p).norm2() > grow * grow) continue;
        }
        filed.emplace_back(bucket(cx, cy), static_cast<std::uint32_t>(i));
      }
    }
  }
  // A bucket's points in ascending id order (collisions between hashed cells are
  // harmless: a query checks distances, and for_each_within checks the cell).
  std::sort(filed.begin(), filed.end());
  filed.erase(std::unique(filed.begin(), filed.end()), filed.end());
  start_.assign(buckets + 1, 0);
  for (const auto& f : filed) ++start_[f.first + 1];
  for (std::uint64_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  pts_.resize(filed.size());
  ids_.resize(filed.size());
  for (std::size_t k = 0; k < filed.size(); ++k) {
    pts_[k] = points[filed[k].second];
    ids_[k] = filed[k].second;
  }
}

int GridIndex::nearest(Vec2 p, double radius, double* d2) const {
  double best = radius * radius;
  int id = -1;
  const std::uint64_t b = bucket(cell_x(p.x), cell_y(p.y));
  for (std::uint32_t k = start_[b], e = start_[b + 1]; k < e; ++k) {
    const double d = (pts_[k] - p).norm2();
    const int i = static_cast<int>(ids_[k]);
    if (d < best || (d == best && (id < 0 || i < id))) {
      best = d;
      id = i;
    }
  }
  if (id >= 0 && d2) *d2 = best;
  return id;
}

}  // namespace amm
