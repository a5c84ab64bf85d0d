// libFuzzer target for the model loader (learning/model.h deserialize_model()).
//
// Input: a model file. So that the fuzzer gets past the envelope, an input whose first
// byte is odd is "sealed" first: its last 8 bytes are replaced by the right checksum
// (the scenario hash is the file's own). The loader must either return a model or
// throw ModelError naming the file ("model file fuzz.ammmodel: ..."); anything else
// escaping, a crash or a sanitizer report is a bug. A loaded model must save to the
// same bytes, and a model loaded with the expectation of a 24-action lmd_code scenario
// must have 24 action memories that answer queries.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/binary_io.h"
#include "learning/model.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool seal = data[0] & 1;
  std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (seal && bytes.size() >= 28) {
    const std::uint64_t sum = amm::fnv1a64(std::string_view(bytes).substr(0, bytes.size() - 8));
    for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = static_cast<char>((sum >> (8 * i)) & 0xff);
  }
  const std::uint64_t hash = bytes.size() >= 20 ? amm::load_le(bytes, 12, 8) : 0;
  amm::ModelExpectation expect;
  expect.method = "lmd_code";
  expect.kind = amm::StateKind::Code;
  expect.ics = amm::IcsMode::AxisOrigin;
  expect.actions = 24;
  const amm::ModelExpectation* const expectations[] = {nullptr, &expect};
  for (const amm::ModelExpectation* e : expectations) {
    amm::NnqlModel model;
    try {
      model = amm::deserialize_model(bytes, "fuzz.ammmodel", hash, e);
    } catch (const amm::ModelError& err) {
      amm::fuzz::check_error_line("model", err.what(), {"model file fuzz.ammmodel: "});
      continue;
    }
    // Outside the try: a loaded model must save to the same bytes.
    if (amm::serialize_model(model, hash) != bytes) amm::fuzz::bug("model", "a loaded model saves to other bytes", "");
    if (e) {
      const amm::QMemory& mem = model.planner->memory();
      if (mem.actions() != expect.actions)
        amm::fuzz::bug("model", "the expectation's action count was not enforced", "");
      std::vector<std::int32_t> ids;
      for (int a = 0; a < mem.actions(); ++a) {
        mem.action(a).neighbours(amm::NnqlState{}, model.planner->def().rho, ids);
        for (const std::int32_t id : ids)
          if (id < 0 || static_cast<std::size_t>(id) >= mem.action(a).size())
            amm::fuzz::bug("model", "a neighbour id out of range", "");
      }
    }
  }
  return 0;
}
