// The resolved scenario as YAML: every value explicit, written through the same field
// tables the loader reads (config/schema.h), so it loads back equal.
#include "config/fields.h"
#include "config/scenario.h"
#include "config/schema.h"
#include "config/text.h"

namespace amm {

using namespace scenario_detail;

namespace {

std::string yaml_text(const Scenario& s, bool hashed) {
  std::string y = "# Resolved scenario: every value explicit (docs/SCENARIOS.md).\n";
  y += "name: " + yaml_string(s.name) + "\n";
  y += "seed: " + std::to_string(s.seed) + "\n";
  y += "seeds: " + std::to_string(s.seeds) + "\n";
  y += "layouts:\n";
  for (const LayoutDef& l : s.layouts) {
    y += std::string("  - type: ") + type_info(l.type).name + "\n";
    write_fields(y, "    ", l, layout_common_fields(), hashed);
    write_fields(y, "    ", l, type_info(l.type).fields, hashed);
  }
  // A top-level section, or a subsection of the previous one, written through its table.
  const auto section = [&y, hashed](const char* name, const auto& def, const auto& fields) {
    y += std::string(name) + ":\n";
    write_fields(y, "  ", def, fields, hashed);
  };
  const auto subsection = [&y, hashed](const char* name, const auto& def, const auto& fields) {
    y += std::string("  ") + name + ":\n";
    write_fields(y, "    ", def, fields, hashed);
  };
  const auto num = [](double v) { return format_number(v); };
  const auto str = [](const std::string& v) { return yaml_string(v); };
  section("domain_shift", s.domain_shift, domain_shift_fields());
  section("robot", s.robot, robot_fields());
  subsection("orf", s.robot.orf, orf_fields());
  subsection("odometry", s.robot.odometry, odometry_fields());
  section("episode", s.episode, episode_fields());
  y += "actions:\n";
  y += "  translation_steps: " + yaml_list(s.actions.translation_steps, num) + "\n";
  y += "  rotations_deg: " + yaml_list(s.actions.rotations_deg, num) + "\n";
  section("local_map", s.perception.local_map, local_map_fields());
  section("ics", s.perception.ics, ics_fields());
  section("descriptor", s.perception.descriptor, descriptor_fields());
  section("vpr", s.vpr, vpr_fields());
  section("rrf", s.rrf, rrf_fields());
  section("nnql", s.nnql, nnql_fields());
  section("localization", s.localization, localization_fields());
  subsection("ransac", s.localization.ransac, ransac_fields());
  section("reference", s.reference, reference_fields());
  y += "methods: " + yaml_list(s.methods, str) + "\n";
  section("output", s.output, output_fields());
  y += "  baselines: " + yaml_list(s.output.baselines, str) + "\n";
  return y;
}

}  // namespace

std::string to_yaml(const Scenario& s) { return yaml_text(s, false); }

std::string hashed_yaml(const Scenario& s) { return yaml_text(s, true); }

}  // namespace amm
