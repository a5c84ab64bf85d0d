#include "config/schema.h"

#include <cstdint>
#include <type_traits>

#include "config/limits.h"

namespace amm::scenario_detail {

const Fields<LayoutDef>& layout_common_fields() {  // besides `type`
  static const Fields<LayoutDef> f = {
      {"name", &LayoutDef::name},
      {"pole_radius", &LayoutDef::pole_radius, Range::positive(kMaxPoleRadius)},
  };
  return f;
}

const std::vector<LayoutTypeInfo>& layout_types() {
  static const std::vector<LayoutTypeInfo> types = {
      {LayoutType::Circular,
       "circular",
       {{"center", &LayoutDef::center, kCoordinate},
        {"radius", &LayoutDef::radius, Range::positive(kMaxLength)},
        {"count", &LayoutDef::count, Range::closed(1, kMaxCircularCount)}}},
      {LayoutType::Road,
       "road",
       {{"start", &LayoutDef::road_start, kCoordinate},
        {"end_x", &LayoutDef::road_end_x, kCoordinate},
        {"spacing", &LayoutDef::spacing, Range::positive(kMaxLength)}}},
      {LayoutType::Rectangular,
       "rectangular",
       {{"min", &LayoutDef::rect_min, kCoordinate},
        {"max", &LayoutDef::rect_max, kCoordinate},
        {"spacing", &LayoutDef::spacing, Range::positive(kMaxLength)}}},
      {LayoutType::File, "file", {{"path", &LayoutDef::file}}},  // resolved by the loader
  };
  return types;
}

const Fields<DomainShiftDef>& domain_shift_fields() {
  static const Fields<DomainShiftDef> f = {
      {"train_environments", &DomainShiftDef::train_environments, Range::closed(1, 100000)},
      {"test_environments", &DomainShiftDef::test_environments, Range::closed(1, 100000)},
      {"train_change_fraction", &DomainShiftDef::train_change_fraction, kUnit},
      {"test_change_fraction", &DomainShiftDef::test_change_fraction, kUnit},
      {"appearance_probability", &DomainShiftDef::appearance_probability, kUnit},
  };
  return f;
}

const Fields<RobotDef>& robot_fields() {  // and the sections orf, odometry
  static const Fields<RobotDef> f = {{"radius", &RobotDef::radius, Range::positive(kMaxPoleRadius)}};
  return f;
}

const Fields<RangeFinderDef>& orf_fields() {
  static const Fields<RangeFinderDef> f = {
      {"rays", &RangeFinderDef::rays, Range::closed(1, 36000)},
      {"resolution_deg", &RangeFinderDef::resolution_deg, Range{0, 360, true, false}},
      {"max_range", &RangeFinderDef::max_range, Range::positive(kMaxRange)},
      {"range_noise", &RangeFinderDef::range_noise, Range::closed(0, kMaxRange)},
      {"dropout", &RangeFinderDef::dropout, Range::half_open(0, 1)},
  };
  return f;
}

const Fields<OdometryDef>& odometry_fields() {
  static const Fields<OdometryDef> f = {
      {"translation_noise", &OdometryDef::translation_noise, Range::closed(0, 10)},
      {"rotation_noise_deg", &OdometryDef::rotation_noise_deg, Range::closed(0, 360)},
  };
  return f;
}

const Fields<EpisodeDef>& episode_fields() {
  static const Fields<EpisodeDef> f = {
      {"steps", &EpisodeDef::steps, Range::closed(1, 100000)},
      {"start_attempts", &EpisodeDef::start_attempts, Range::closed(1, 100000000)},
      {"start_min_poles", &EpisodeDef::start_min_poles, Range::closed(1, 1000)},
  };
  return f;
}

// Perception: not keys are the local map's pole radius (the layout's) and odometry model
// (robot.odometry), the ICS range (the ORF's) and the ICS mode (the method's); make_episode_setup() (episode/episode.h)
// fills them in.
const Fields<LocalMapDef>& local_map_fields() {
  static const Fields<LocalMapDef> f = {
      {"merge_radius", &LocalMapDef::merge_radius, Range::closed(0.001, 100)},
      {"cluster_gap", &LocalMapDef::cluster_gap, Range::positive(100)},
      {"free_resolution", &LocalMapDef::free_resolution, Range::closed(0.01, 10)},
      {"registration",
       choice(&LocalMapDef::registration, {Registration::None, Registration::ScanToMap}, registration_name)},
      {"registration_sigma", &LocalMapDef::registration_sigma, Range::closed(0.001, 10)},
  };
  return f;
}

const Fields<IcsDef>& ics_fields() {
  static const Fields<IcsDef> f = {
      {"axis_step_deg", &IcsDef::axis_step_deg, Range::closed(0.01, 180)},
      {"bin_size", &IcsDef::bin_size, Range::closed(0.01, 100)},
      {"origin_snap", &IcsDef::origin_snap, Range::closed(0, 100)},
      {"entropy_tolerance", &IcsDef::entropy_tolerance, Range::closed(0, 100)},
      {"bin_phases", &IcsDef::bin_phases, Range::closed(1, 16)},
      {"refine_axis", &IcsDef::refine_axis},
      {"sign", choice(&IcsDef::sign, {IcsSign::Heading, IcsSign::SparseSide}, ics_sign_name)},
      // Added after the pins: at its default (the paper's rule) not in the hashed text.
      {"axis_rule", choice(&IcsDef::axis_rule, {IcsAxisRule::Entropy, IcsAxisRule::Robust}, ics_axis_rule_name),
       Range::any(), false},
  };
  return f;
}

const Fields<DescriptorDef>& descriptor_fields() {
  static const Fields<DescriptorDef> f = {
      {"grid", &DescriptorDef::grid, Range::closed(1, 32)},
      {"cell", &DescriptorDef::cell, Range::positive(100)},
      {"projection_rows", &DescriptorDef::projection_rows, Range::closed(1, 1024)},
      {"fold", &DescriptorDef::fold, Range::closed(1, 32)},
      {"seed", &DescriptorDef::seed},
  };
  return f;
}

const Fields<PlaceClassesDef>& vpr_fields() {
  static const Fields<PlaceClassesDef> f = {
      {"classes", &PlaceClassesDef::classes, Range::closed(1, 1000000)},
      {"iterations", &PlaceClassesDef::iterations, Range::closed(0, 10000)},
      {"engine", choice(&PlaceClassesDef::engine, {PlaceEngine::KMajority, PlaceEngine::Faiss}, place_engine_name)},
      {"init", choice(&PlaceClassesDef::init, {PlaceInit::KMeansPlusPlus, PlaceInit::Random}, place_init_name)},
      {"max_descriptors", &PlaceClassesDef::max_descriptors, Range::closed(1, 10000000)},
  };
  return f;
}

const Fields<RrfDef>& rrf_fields() {
  static const Fields<RrfDef> f = {{"top", &RrfDef::top, Range::closed(1, kMaxRrfRank)}};
  return f;
}

const Fields<NnqlDef>& nnql_fields() {
  static const Fields<NnqlDef> f = {
      {"alpha", &NnqlDef::alpha, kUnit},
      {"gamma", &NnqlDef::gamma, kUnit},
      {"rho", &NnqlDef::rho, Range::closed(0, 64)},
      {"rho_insert", &NnqlDef::rho_insert, Range::closed(0, 64)},
      {"q0", &NnqlDef::q0, Range::closed(-1e9, 1e9)},
      {"epsilon_slope", &NnqlDef::epsilon_slope, Range::closed(0, 1e9)},
      {"epsilon_offset", &NnqlDef::epsilon_offset, Range{0, 1e9, true, false}},
      {"epochs", &NnqlDef::epochs, Range::closed(1, 1000)},
      {"target",
       choice(&NnqlDef::target, {NnqlTarget::Td, NnqlTarget::MonteCarlo, NnqlTarget::NStep}, nnql_target_name)},
      // Added after the pins: at their defaults (the paper's reward) not in the hashed text.
      {"reward",
       choice(&NnqlDef::reward, {NnqlReward::Detected, NnqlReward::Localization, NnqlReward::Mixed}, nnql_reward_name),
       Range::any(), false},
      {"localization_weight", &NnqlDef::localization_weight, Range::closed(0, 1e6), false},
      {"ground",
       choice(&NnqlDef::ground, {NnqlGround::None, NnqlGround::Ahead, NnqlGround::AheadBehind, NnqlGround::Axis},
              nnql_ground_name),
       Range::any(), false},
      {"ground_range", &NnqlDef::ground_range, Range::closed(1, 1000), false},
      {"n_steps", &NnqlDef::n_steps, Range::closed(1, 1000), false},
      {"fast_index", &NnqlDef::fast_index},
      {"unseen",
       choice(&NnqlDef::unseen, {NnqlUnseen::Q0, NnqlUnseen::ActionMean, NnqlUnseen::KnownFirst}, nnql_unseen_name)},
  };
  return f;
}

const Fields<LocalizationDef>& localization_fields() {  // and the section ransac
  static const Fields<LocalizationDef> f = {
      {"success_radius", &LocalizationDef::success_radius, Range::positive(1000)},
      {"dummy_maps", &LocalizationDef::dummy_maps, Range::closed(0, 100)},
      {"local_radius", &LocalizationDef::local_radius, Range::closed(0, 100000)},
      {"tracking", &LocalizationDef::tracking},
      {"rival_bound", &LocalizationDef::rival_bound},
      {"mode",
       choice(&LocalizationDef::mode, {LocalizationMode::Global, LocalizationMode::Track}, localization_mode_name)},
      {"track_window_scans", &LocalizationDef::track_window_scans, Range::closed(1, 100000)},
      {"track_min_inliers", &LocalizationDef::track_min_inliers, Range::closed(2, 1000000)},
      {"track_min_score", &LocalizationDef::track_min_score, kUnit},
      {"track_evidence_steps", &LocalizationDef::track_evidence_steps, Range::closed(1, 100000)},
      {"track_lost_after", &LocalizationDef::track_lost_after, Range::closed(1, 100000)}};
  return f;
}

const Fields<RansacDef>& ransac_fields() {
  static_assert(std::is_same_v<std::size_t, std::uint64_t>, "max_pairs is read as a 64-bit integer");
  static const Fields<RansacDef> f = {
      {"inlier_radius", &RansacDef::inlier_radius, Range::closed(0.001, 100)},
      {"max_pair_length", &RansacDef::max_pair_length, Range::positive(10000)},
      {"min_pair_length", &RansacDef::min_pair_length, Range::positive(10000)},
      {"pair_tolerance", &RansacDef::pair_tolerance, Range::closed(0, 100)},
      {"max_pairs", &RansacDef::max_pairs, Range::closed(1, 1e9)},
      {"max_iterations", &RansacDef::max_iterations, Range::closed(1, 10000000)},
      {"stop_score", &RansacDef::stop_score, kUnit},
      {"confidence", &RansacDef::confidence, Range::open(0, 1)},
      {"refine_iterations", &RansacDef::refine_iterations, Range::closed(0, 100)},
      {"max_hypotheses", &RansacDef::max_hypotheses, Range::closed(1, 1000)},
      {"min_score", &RansacDef::min_score, kUnit},
      {"relative_score", &RansacDef::relative_score, kUnit},
      {"score_slack", &RansacDef::score_slack, Range::closed(0, 1000)},
      {"merge_distance", &RansacDef::merge_distance, Range::closed(0, 100000)},
      {"merge_angle_deg", &RansacDef::merge_angle_deg, Range::closed(0, 180)},
  };
  return f;
}

const Fields<ReferenceDef>& reference_fields() {
  static const Fields<ReferenceDef> f = {
      {"horizon", &ReferenceDef::horizon, Range::closed(1, ReferenceDef::kMaxHorizon)},
  };
  return f;
}

const Fields<OutputDef>& output_fields() {
  static const Fields<OutputDef> f = {
      {"dir", &OutputDef::dir},
      {"episodes", &OutputDef::episodes, Range::closed(0, 1000)},
      {"bootstrap_resamples", &OutputDef::bootstrap_resamples, Range::closed(100, 1000000)},
      {"early_steps", &OutputDef::early_steps, Range::closed(0, 100000)},
  };
  return f;
}

const std::vector<std::string> kTopKeys = {"name",    "seed",    "seeds",        "layouts",   "domain_shift", "robot",
                                           "episode", "actions", "local_map",    "ics",       "descriptor",   "vpr",
                                           "rrf",     "nnql",    "localization", "reference", "methods",      "output"};

const LayoutTypeInfo& type_info(LayoutType t) {
  for (const auto& i : layout_types())
    if (i.type == t) return i;
  return layout_types().front();
}

}  // namespace amm::scenario_detail
