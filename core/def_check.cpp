#include "core/def_check.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"

namespace amm {

namespace {

// The shortest text that reads back as v.
std::string number(double v) {
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

[[noreturn]] void fail(const char* what, const std::string& rule, double v) {
  throw InputError(std::string(what) + " must be " + rule + ", got " + number(v));
}

}  // namespace

void check_closed(double v, double lo, double hi, const char* what) {
  if (!(v >= lo && v <= hi)) fail(what, "in [" + number(lo) + ", " + number(hi) + "]", v);
}

void check_positive(double v, const char* what) {
  if (!(v > 0 && std::isfinite(v))) fail(what, "positive and finite", v);
}

void check_positive(double v, double hi, const char* what) {
  if (!(v > 0 && v <= hi)) fail(what, "in (0, " + number(hi) + "]", v);
}

void check_at_least(double v, double lo, const char* what) {
  if (!(v >= lo && std::isfinite(v))) fail(what, "at least " + number(lo) + " and finite", v);
}

void fail_def(const char* what, const char* rule) { throw InputError(std::string(what) + " " + rule); }

}  // namespace amm
