// libFuzzer target for the test-stage reader (experiment/stages.h decode_stage()).
//
// Input: a selector byte, then a stage body. Bit 0 of the selector set: the body is the
// whole file as read (its header checked as written); clear: the harness puts the right
// header in front ("# amm test stage v4 hash=... body=<checksum>"), so the fuzzer gets past
// the envelope to the records. Bits 1-2 pick the method the stage must hold (random,
// lmd_code, a transfer lmd_code@road, forward). The expectation is a scenario's: 3 test
// episodes of 5 steps, poles 40, 41 and 42, at most 400 training steps, 24 actions.
// decode_stage must return "" or a message, never crash or throw; a stage it accepts
// must hold what the expectation allows (3 episodes, 6 steps each, detected counts rising
// and at most the episode's poles, flags 0/1, errors in range or NaN), and must encode to
// bytes that decode to the same run.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/binary_io.h"
#include "experiment/stages.h"
#include "tests/fuzz/fuzz_checks.h"

namespace {

constexpr std::uint64_t kHash = 0x0123456789abcdefULL;

std::string hex(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<std::size_t>(i)] = digits[v & 15];
  return s;
}

bool same(const amm::MethodRun& a, const amm::MethodRun& b) {
  if (a.episodes.size() != b.episodes.size() || a.model_items != b.model_items || a.model_bytes != b.model_bytes ||
      a.train_steps != b.train_steps)
    return false;
  const auto same_errors = [](const std::vector<float>& x, const std::vector<float>& y) {
    if (x.size() != y.size()) return false;
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!(x[i] == y[i] || (std::isnan(x[i]) && std::isnan(y[i])))) return false;
    return true;
  };
  for (std::size_t k = 0; k < a.episodes.size(); ++k) {
    const amm::EpisodeOutcome &x = a.episodes[k], &y = b.episodes[k];
    if (x.poles != y.poles || x.detected != y.detected || x.localized != y.localized ||
        !same_errors(x.position_error, y.position_error) || !same_errors(x.heading_error, y.heading_error) ||
        !same_errors(x.own_error, y.own_error))
      return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const methods[] = {"random", "lmd_code", "lmd_code@road", "forward"};
  const bool raw = data[0] & 1;
  const std::string method = methods[(data[0] >> 1) & 3];
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::string text =
      raw ? body : "# amm test stage v4 hash=" + hex(kHash) + " body=" + hex(amm::fnv1a64(body)) + "\n" + body;
  amm::runner_detail::StageExpectation expect;
  expect.episodes = 3;
  expect.steps = 5;
  expect.poles = {40, 41, 42};
  expect.max_train_steps = 400;
  expect.max_model_bytes_per_item = 4096 + 64 * 10;
  expect.actions = 24;
  amm::MethodRun run;
  run.method = method;
  const std::string why = amm::runner_detail::decode_stage(text, kHash, expect, run);
  if (!why.empty()) {
    if (why.find('\n') != std::string::npos) amm::fuzz::bug("stage", "the reason is not one line", why);
    return 0;
  }
  if (run.episodes.size() != 3) amm::fuzz::bug("stage", "an accepted stage without 3 episodes", text.substr(0, 200));
  for (std::size_t k = 0; k < run.episodes.size(); ++k) {
    const amm::EpisodeOutcome& o = run.episodes[k];
    if (o.poles != expect.poles[k]) amm::fuzz::bug("stage", "pole count not the expectation's", "");
    if (o.detected.size() != 6 || o.localized.size() != 6 || o.position_error.size() != 6 ||
        o.heading_error.size() != 6 || o.own_error.size() != 6)
      amm::fuzz::bug("stage", "an episode without 6 steps", "");
    for (std::size_t t = 0; t < o.detected.size(); ++t) {
      if (o.detected[t] < (t ? o.detected[t - 1] : 0) || o.detected[t] > o.poles)
        amm::fuzz::bug("stage", "detected counts not rising within the poles", "");
      if (o.localized[t] > 1) amm::fuzz::bug("stage", "a localized flag other than 0/1", "");
      if (o.heading_error[t] > 180) amm::fuzz::bug("stage", "a heading error above 180", "");
    }
  }
  if (method == "random" || method == "forward") {
    if (run.model_items || run.model_bytes || run.train_steps)
      amm::fuzz::bug("stage", "an unlearned method with a model", "");
  }
  if (run.train_steps > expect.max_train_steps) amm::fuzz::bug("stage", "more training steps than planned", "");
  amm::MethodRun again;
  again.method = method;
  const std::string back =
      amm::runner_detail::decode_stage(amm::runner_detail::encode_stage(kHash, run), kHash, expect, again);
  if (!back.empty()) amm::fuzz::bug("stage", "an accepted stage encodes to one that is refused", back);
  if (!same(run, again)) amm::fuzz::bug("stage", "an accepted stage encodes to another run", "");
  return 0;
}
