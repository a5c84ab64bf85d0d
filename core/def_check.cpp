#include "core/def_check.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/text.h"

namespace amm {

namespace {

[[noreturn]] void fail(const char* what, const std::string& rule, double v) {
  throw InputError(std::string(what) + " must be " + rule + ", got " + format_number(v));
}

}  // namespace

void check_closed(double v, double lo, double hi, const char* what) {
  if (!(v >= lo && v <= hi)) fail(what, "in [" + format_number(lo) + ", " + format_number(hi) + "]", v);
}

void check_positive(double v, const char* what) {
  if (!(v > 0 && std::isfinite(v))) fail(what, "positive and finite", v);
}

void check_positive(double v, double hi, const char* what) {
  if (!(v > 0 && v <= hi)) fail(what, "in (0, " + format_number(hi) + "]", v);
}

void check_at_least(double v, double lo, const char* what) {
  if (!(v >= lo && std::isfinite(v))) fail(what, "at least " + format_number(lo) + " and finite", v);
}

void fail_def(const char* what, const char* rule) { throw InputError(std::string(what) + " " + rule); }

}  // namespace amm
