// The resolved scenario as YAML: every value explicit, written through the same field
// tables the loader reads (eval/scenario/schema.h), so it loads back equal.
#include "eval/scenario.h"

#include "eval/scenario/fields.h"
#include "eval/scenario/schema.h"
#include "eval/scenario/text.h"

namespace amm {

using namespace scenario_detail;

std::string to_yaml(const Scenario& s) {
  std::string y = "# Resolved scenario: every value explicit (docs/SCENARIOS.md).\n";
  y += "name: " + yaml_string(s.name) + "\n";
  y += "seed: " + std::to_string(s.seed) + "\n";
  y += "seeds: " + std::to_string(s.seeds) + "\n";
  y += "layouts:\n";
  for (const LayoutDef& l : s.layouts) {
    y += std::string("  - type: ") + type_info(l.type).name + "\n";
    write_fields(y, "    ", l, layout_common_fields());
    write_fields(y, "    ", l, type_info(l.type).fields);
  }
  const auto section = [&y](const char* name) { y += std::string(name) + ":\n"; };
  section("domain_shift");
  write_fields(y, "  ", s.domain_shift, domain_shift_fields());
  section("robot");
  write_fields(y, "  ", s.robot, robot_fields());
  y += "  orf:\n";
  write_fields(y, "    ", s.robot.orf, orf_fields());
  y += "  odometry:\n";
  write_fields(y, "    ", s.robot.odometry, odometry_fields());
  section("episode");
  write_fields(y, "  ", s.episode, episode_fields());
  section("actions");
  const auto num = [](double v) { return format_number(v); };
  y += "  translation_steps: " + yaml_list(s.actions.translation_steps, num) + "\n";
  y += "  rotations_deg: " + yaml_list(s.actions.rotations_deg, num) + "\n";
  section("local_map");
  write_fields(y, "  ", s.perception.local_map, local_map_fields());
  section("ics");
  write_fields(y, "  ", s.perception.ics, ics_fields());
  section("descriptor");
  write_fields(y, "  ", s.perception.descriptor, descriptor_fields());
  section("vpr");
  write_fields(y, "  ", s.vpr, vpr_fields());
  section("rrf");
  write_fields(y, "  ", s.rrf, rrf_fields());
  section("nnql");
  write_fields(y, "  ", s.nnql, nnql_fields());
  section("localization");
  write_fields(y, "  ", s.localization, localization_fields());
  y += "  ransac:\n";
  write_fields(y, "    ", s.localization.ransac, ransac_fields());
  y += "methods: " + yaml_list(s.methods, [](const std::string& m) { return yaml_string(m); }) + "\n";
  section("output");
  write_fields(y, "  ", s.output, output_fields());
  y += "  baselines: " + yaml_list(s.output.baselines, [](const std::string& m) { return yaml_string(m); }) + "\n";
  return y;
}

}  // namespace amm
