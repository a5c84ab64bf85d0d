#include "config/parse.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "config/fields.h"
#include "config/layouts.h"
#include "config/limits.h"
#include "config/method.h"
#include "config/overrides.h"
#include "config/schema.h"
#include "matching/ransac_def.h"

namespace amm::scenario_detail {

Scenario parse_scenario(const Node& root, const Reader& r, const std::string& default_name) {
  Scenario s;
  s.name = default_name;
  const MapReader top(r, &root, root.loc, "", kTopKeys);

  if (top.get("name", s.name)) check_name(r, top.loc("name"), "name", s.name);
  top.get("seed", s.seed);
  top.get("seeds", s.seeds, Range::closed(1, kMaxSeeds));

  // layouts
  top.need("layouts", " (a list of layouts, e.g. [circular])");
  const Node& layouts = *top.list("layouts", 1, kMaxLayouts);
  std::vector<LayoutRead> read_layouts;
  for (std::size_t i = 0; i < layouts.items.size(); ++i) {
    read_layouts.push_back(read_layout(r, layouts.items[i], child("layouts", i)));
    const LayoutRead& l = read_layouts.back();
    for (std::size_t j = 0; j < i; ++j)
      if (read_layouts[j].def.name == l.def.name)
        r.src.fail(l.name_loc, "duplicate layout name " + in_quotes(l.def.name) + " (also " +
                                   in_quotes(child("layouts", j)) + "); give each layout a distinct 'name'");
    s.layouts.push_back(l.def);
  }

  // domain_shift
  const MapReader ds = top.section("domain_shift", keys_of(domain_shift_fields()));
  read_fields(ds, s.domain_shift, domain_shift_fields());
  const DomainShiftDef& d = s.domain_shift;
  for (const LayoutRead& l : read_layouts) {
    // Upper estimate: every operation an appearance.
    const double per_env = l.expected_poles * (1 + d.train_change_fraction) * (1 + d.test_change_fraction);
    const double total = per_env * (static_cast<double>(d.train_environments) + d.test_environments);
    if (total > kMaxTotalPoles)
      r.src.fail(blame({l.size_loc, ds.loc("train_environments"), ds.loc("test_environments")}),
                 "layout " + in_quotes(l.def.name) + " with " + std::to_string(d.train_environments) +
                     " training and " + std::to_string(d.test_environments) +
                     " test environments would generate about " + format_number(std::round(total)) +
                     " poles in total; the limit is " + format_number(kMaxTotalPoles) +
                     " (use fewer environments or a smaller layout)");
  }

  // robot
  const MapReader robot = top.section("robot", keys_of(robot_fields(), {"orf", "odometry"}));
  read_fields(robot, s.robot, robot_fields());
  const MapReader orf = robot.section("orf", keys_of(orf_fields()));
  read_fields(orf, s.robot.orf, orf_fields());
  const RangeFinderDef& o = s.robot.orf;
  if (o.rays * o.resolution_deg > 360 + 1e-9)
    orf.fail(blame({orf.loc("rays"), orf.loc("resolution_deg")}),
             "rays * resolution_deg must be at most 360 degrees (the rays would overlap), got " +
                 std::to_string(o.rays) + " * " + format_number(o.resolution_deg) + " = " +
                 format_number(o.rays * o.resolution_deg));
  const MapReader odo = robot.section("odometry", keys_of(odometry_fields()));
  read_fields(odo, s.robot.odometry, odometry_fields());

  // episode
  const MapReader ep = top.section("episode", keys_of(episode_fields()));
  read_fields(ep, s.episode, episode_fields());

  // actions (lists, so not a field table)
  const MapReader act = top.section("actions", {"translation_steps", "rotations_deg"});
  act.list("translation_steps", 1, kMaxTranslationSteps);
  act.list("rotations_deg", 1, kMaxRotations);
  act.get("translation_steps", s.actions.translation_steps, Range::positive(kMaxRange));
  act.get("rotations_deg", s.actions.rotations_deg, Range::open(-360, 360));
  check_distinct(act, "translation_steps", s.actions.translation_steps, std::equal_to<>());
  check_distinct(act, "rotations_deg", s.actions.rotations_deg,
                 [](double a, double b) { return std::remainder(a - b, 360.0) == 0; });
  const double n_steps = static_cast<double>(s.actions.translation_steps.size());
  const double actions =
      ((2 * n_steps + 1) * (2 * n_steps + 1) - 1) * static_cast<double>(s.actions.rotations_deg.size());
  if (actions > kMaxActions)
    act.fail(
        blame({act.loc("translation_steps"), act.loc("rotations_deg")}),
        "the action set would have " + format_number(actions) + " actions; the limit is " + format_number(kMaxActions));

  // methods
  if (const Node* methods = top.list("methods", 1, kMaxMethods)) {
    s.methods = read<std::vector<std::string>>(r, *methods, "methods");
    const auto& known = method_names();
    for (std::size_t i = 0; i < s.methods.size(); ++i) {
      const MethodName name = split_method(s.methods[i]);
      if (s.methods[i].find('@') != std::string::npos) {  // a transfer: NAME@LAYOUT or NAME@A+B
        std::vector<std::string> names;
        names.reserve(read_layouts.size());
        for (const LayoutRead& l : read_layouts) names.push_back(l.def.name);
        const std::string error = transfer_error(s.methods[i], names);
        if (!error.empty())
          r.src.fail(methods->items[i].loc,
                     "transfer " + in_quotes(s.methods[i]) + " in " + in_quotes(child("methods", i)) + ": " + error);
        continue;
      }
      if (std::find(known.begin(), known.end(), s.methods[i]) == known.end()) {
        const auto near = closest_match(s.methods[i], known);
        r.src.fail(methods->items[i].loc,
                   "unknown method " + in_quotes(s.methods[i]) + " in " + in_quotes(child("methods", i)) +
                       (near ? "; did you mean '" + *near + "'?" : "; known methods: " + join(known)));
      }
    }
    check_distinct(top, "methods", s.methods, std::equal_to<>());
  }

  // perception
  const MapReader lm = top.section("local_map", keys_of(local_map_fields()));
  read_fields(lm, s.perception.local_map, local_map_fields());
  // Every valid ray of every scan marks one free-space cell per free_resolution of its
  // length: the product sets the memory and time of each step.
  const double free_samples = o.rays * std::ceil(o.max_range / s.perception.local_map.free_resolution);
  if (free_samples > kMaxFreeSamplesPerScan)
    r.src.fail(blame({orf.loc("rays"), orf.loc("max_range"), lm.loc("free_resolution")}),
               "a scan would mark " + format_number(free_samples) +
                   " free-space cells (robot.orf.rays * robot.orf.max_range / local_map.free_resolution); the "
                   "limit is " +
                   format_number(kMaxFreeSamplesPerScan) +
                   " (fewer rays, a shorter range or a coarser free_resolution)");
  const MapReader ics = top.section("ics", keys_of(ics_fields()));
  read_fields(ics, s.perception.ics, ics_fields());
  const MapReader desc = top.section("descriptor", keys_of(descriptor_fields()));
  const DescriptorDef& e = s.perception.descriptor;
  read_fields(desc, s.perception.descriptor, descriptor_fields());
  if (e.fold > e.projection_rows)
    desc.fail(blame({desc.loc("fold"), desc.loc("projection_rows")}),
              "'descriptor.fold' (" + std::to_string(e.fold) + ") must not exceed 'descriptor.projection_rows' (" +
                  std::to_string(e.projection_rows) + "): the extra code bits would always be 0");

  // vpr, rrf, nnql
  const MapReader vpr = top.section("vpr", keys_of(vpr_fields()));
  read_fields(vpr, s.vpr, vpr_fields());
  const MapReader rrf = top.section("rrf", keys_of(rrf_fields()));
  read_fields(rrf, s.rrf, rrf_fields());
  const MapReader nn = top.section("nnql", keys_of(nnql_fields()));
  read_fields(nn, s.nnql, nnql_fields());
  const bool learned =
      std::any_of(s.methods.begin(), s.methods.end(), [](const std::string& m) { return method_spec(m).learned; });
  const double training_steps =
      static_cast<double>(s.domain_shift.train_environments) * s.episode.steps * s.nnql.epochs;
  if (learned && training_steps > kMaxTrainingSteps)
    nn.fail(blame({nn.loc("epochs"), top.loc("domain_shift"), top.loc("episode"), top.loc("methods")}),
            "training would take " + format_number(training_steps) +
                " steps (domain_shift.train_environments * episode.steps * nnql.epochs), each of which may add a "
                "memory item; the limit is " +
                format_number(kMaxTrainingSteps));
  // Every episode step of the run: exploration (RRF methods), training and tests.
  double run_steps = 0;
  for (const std::string& m : s.methods) {
    const MethodSpec& spec = method_spec(m);
    run_steps += static_cast<double>(s.domain_shift.test_environments);
    if (spec.learned) run_steps += static_cast<double>(s.domain_shift.train_environments) * s.nnql.epochs;
    if (spec.learned && spec.state == StateKind::Rrf) run_steps += s.domain_shift.train_environments;
  }
  // Every replicate repeats all of it.
  run_steps *=
      static_cast<double>(s.episode.steps + 1) * static_cast<double>(s.layouts.size()) * static_cast<double>(s.seeds);
  const Loc run_blame = blame({ep.loc("steps"), ds.loc("train_environments"), ds.loc("test_environments"),
                               nn.loc("epochs"), top.loc("methods"), top.loc("layouts"), top.loc("seeds")});
  if (run_steps > kMaxRunSteps)
    r.src.fail(run_blame, "the run would take " + format_number(run_steps) +
                              " episode steps (seeds * layouts * (episode.steps + 1) * episodes of every method: "
                              "domain_shift.test_environments, and for learned methods "
                              "domain_shift.train_environments * (nnql.epochs + 1)); the limit is " +
                              format_number(kMaxRunSteps));
  if (run_steps * free_samples > kMaxRunFreeSamples)
    r.src.fail(run_blame, "the run would mark " + format_number(run_steps * free_samples) +
                              " free-space cells (episode steps * robot.orf.rays * robot.orf.max_range / "
                              "local_map.free_resolution); the limit is " +
                              format_number(kMaxRunFreeSamples));

  // localization
  const MapReader loc = top.section("localization", keys_of(localization_fields(), {"ransac"}));
  read_fields(loc, s.localization, localization_fields());
  const MapReader rs = loc.section("ransac", keys_of(ransac_fields()));
  read_fields(rs, s.localization.ransac, ransac_fields());
  // The dummy maps are other training environments: at most train_environments - 1. A
  // value asked for is refused above that; the default is lowered to what there is.
  const int available_maps = s.domain_shift.train_environments - 1;
  if (loc.find("dummy_maps")) {
    if (s.localization.dummy_maps > available_maps)
      r.src.fail(blame({loc.loc("dummy_maps"), ds.loc("train_environments")}),
                 "'localization.dummy_maps' (" + std::to_string(s.localization.dummy_maps) +
                     ") must not exceed domain_shift.train_environments - 1 (" + std::to_string(available_maps) +
                     "): the dummy maps are the other training environments");
  } else {
    s.localization.dummy_maps = std::min(s.localization.dummy_maps, available_maps);
  }
  const RansacDef& a = s.localization.ransac;
  if (a.min_pair_length > a.max_pair_length)
    rs.fail(blame({rs.loc("min_pair_length"), rs.loc("max_pair_length")}),
            "'localization.ransac.min_pair_length' (" + format_number(a.min_pair_length) +
                ") must not exceed 'localization.ransac.max_pair_length' (" + format_number(a.max_pair_length) + ")");
  if (a.pair_tolerance > a.inlier_radius)
    rs.fail(blame({rs.loc("pair_tolerance"), rs.loc("inlier_radius")}),
            "'localization.ransac.pair_tolerance' (" + format_number(a.pair_tolerance) +
                ") must not exceed 'localization.ransac.inlier_radius' (" + format_number(a.inlier_radius) +
                "), so a sampled pair is always an inlier of its own hypothesis");
  try {
    validate(a);  // the localizer's own rules, should they grow beyond the ones above
  } catch (const std::exception& ex) {
    rs.fail(rs.loc(), std::string("invalid 'localization.ransac': ") + ex.what());
  }

  // reference
  const MapReader ref = top.section("reference", keys_of(reference_fields()));
  read_fields(ref, s.reference, reference_fields());

  // output
  const MapReader out = top.section("output", keys_of(output_fields(), {"baselines"}));
  read_fields(out, s.output, output_fields());
  if (s.output.early_steps > s.episode.steps)
    out.fail(blame({out.loc("early_steps"), ep.loc("steps")}),
             "'output.early_steps' (" + std::to_string(s.output.early_steps) + ") must not exceed episode.steps (" +
                 std::to_string(s.episode.steps) + "): the window 'early' is steps 0..early_steps");
  if (const Node* base = out.list("baselines", 0, kMaxMethods)) {
    s.output.baselines = read<std::vector<std::string>>(r, *base, "output.baselines");
    for (std::size_t i = 0; i < s.output.baselines.size(); ++i) {
      if (std::find(s.methods.begin(), s.methods.end(), s.output.baselines[i]) == s.methods.end()) {
        r.src.fail(base->items[i].loc, "baseline " + in_quotes(s.output.baselines[i]) + " in " +
                                           in_quotes(child("output.baselines", i)) +
                                           " is not one of the scenario's methods: " + join(s.methods));
      }
    }
    check_distinct(out, "baselines", s.output.baselines, std::equal_to<>());
  }
  return s;
}

Scenario load(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides,
              const std::string& default_name, const std::filesystem::path& base_dir) {
  const Source src(origin, overrides);
  Node root = parse_yaml(text, src, -1, "");
  for (std::size_t i = 0; i < overrides.size(); ++i) apply_override(root, overrides[i], static_cast<int>(i), src);
  if (root.kind == Node::Kind::Null) {
    // An empty document is an empty map (which then lacks 'layouts').
    const Loc loc = root.loc;
    root = Node{};
    root.kind = Node::Kind::Map;
    root.loc = loc;
  }
  const Reader r{src, base_dir};
  return parse_scenario(root, r, default_name);
}

std::string name_from_path(const std::string& path) {
  std::string stem = std::filesystem::path(path).stem().string();
  for (char& c : stem)
    if (!is_name_char(c)) c = '_';
  if (stem.size() > kMaxNameLength) stem.resize(kMaxNameLength);
  if (stem.empty() || stem == "." || stem == "..") stem = "scenario";
  return stem;
}

}  // namespace amm::scenario_detail
