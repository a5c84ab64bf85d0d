// libFuzzer target for the scenario loader (config/scenario.h).
//
// Input: scenario text, optionally followed by NUL-separated --set overrides. The loader
// must either return a scenario or throw ScenarioError with a one-line message located
// at the text ("fuzz.yaml:") or at an override ("--set "); anything else escaping, a
// crash or a sanitizer report is a bug. A loaded scenario must survive to_yaml() and
// load back to the same text.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "config/scenario.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t nul = input.find('\0', start);
    parts.push_back(input.substr(start, nul == std::string::npos ? std::string::npos : nul - start));
    if (nul == std::string::npos) break;
    start = nul + 1;
  }
  const std::string text = parts.front();
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());

  amm::Scenario s;
  try {
    s = amm::load_scenario_text(text, "fuzz.yaml", overrides);
  } catch (const amm::ScenarioError& e) {
    amm::fuzz::check_error_line("scenario", e.what(), {"fuzz.yaml:", "--set "});
    return 0;
  }
  // Outside the try: a resolved scenario that does not load back is a bug.
  const std::string yaml = amm::to_yaml(s);
  const amm::Scenario back = amm::load_scenario_text(yaml, "fuzz.yaml");
  if (amm::to_yaml(back) != yaml) amm::fuzz::bug("scenario", "to_yaml round trip changed the scenario", yaml);
  return 0;
}
