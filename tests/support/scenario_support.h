// Shared helpers of the scenario loader tests: the message a text raises, field-by-field
// comparison of scenarios, the round trip through to_yaml(), the shipped scenario files,
// a temporary folder.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/scenario.h"

namespace amm::test {

namespace fs = std::filesystem;

inline const fs::path kSource = AMM_SOURCE_DIR;

// The drift of fig5_drift.yaml: odometry 2 %/m and 1 degree per move, range noise 0.02 m,
// ray dropout 0.05, the local map registered scan to map, the drift localizer.
inline void add_drift(Scenario& s) {
  s.robot.odometry.translation_noise = 0.02;
  s.robot.odometry.rotation_noise_deg = 1.0;
  s.robot.orf.range_noise = 0.02;
  s.robot.orf.dropout = 0.05;
  s.perception.local_map.registration = Registration::ScanToMap;
  s.localization.mode = LocalizationMode::Track;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message of the ScenarioError the text raises, or "(no error)".
inline std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {},
                            const std::string& origin = "t.yaml") {
  try {
    load_scenario_text(text, origin, overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

inline std::string file_error_of(const std::string& path) {
  try {
    load_scenario_file(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

inline void expect_same_layout(const LayoutDef& a, const LayoutDef& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.center, b.center);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.road_start, b.road_start);
  EXPECT_EQ(a.road_end_x, b.road_end_x);
  EXPECT_EQ(a.rect_min, b.rect_min);
  EXPECT_EQ(a.rect_max, b.rect_max);
  EXPECT_EQ(a.spacing, b.spacing);
  EXPECT_EQ(a.file, b.file);
  EXPECT_EQ(a.pole_radius, b.pole_radius);
}

// Field by field, doubles compared exactly.
inline void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  ASSERT_EQ(a.layouts.size(), b.layouts.size());
  for (std::size_t i = 0; i < a.layouts.size(); ++i) {
    SCOPED_TRACE("layout " + std::to_string(i));
    expect_same_layout(a.layouts[i], b.layouts[i]);
  }
  EXPECT_EQ(a.domain_shift.train_environments, b.domain_shift.train_environments);
  EXPECT_EQ(a.domain_shift.test_environments, b.domain_shift.test_environments);
  EXPECT_EQ(a.domain_shift.train_change_fraction, b.domain_shift.train_change_fraction);
  EXPECT_EQ(a.domain_shift.test_change_fraction, b.domain_shift.test_change_fraction);
  EXPECT_EQ(a.domain_shift.appearance_probability, b.domain_shift.appearance_probability);
  EXPECT_EQ(a.robot.radius, b.robot.radius);
  EXPECT_EQ(a.robot.orf.rays, b.robot.orf.rays);
  EXPECT_EQ(a.robot.orf.resolution_deg, b.robot.orf.resolution_deg);
  EXPECT_EQ(a.robot.orf.max_range, b.robot.orf.max_range);
  EXPECT_EQ(a.robot.orf.range_noise, b.robot.orf.range_noise);
  EXPECT_EQ(a.robot.orf.dropout, b.robot.orf.dropout);
  EXPECT_EQ(a.robot.odometry.translation_noise, b.robot.odometry.translation_noise);
  EXPECT_EQ(a.robot.odometry.rotation_noise_deg, b.robot.odometry.rotation_noise_deg);
  EXPECT_EQ(a.episode.steps, b.episode.steps);
  EXPECT_EQ(a.episode.start_attempts, b.episode.start_attempts);
  EXPECT_EQ(a.actions.translation_steps, b.actions.translation_steps);
  EXPECT_EQ(a.actions.rotations_deg, b.actions.rotations_deg);
  const PerceptionDef &pa = a.perception, &pb = b.perception;
  EXPECT_EQ(pa.local_map.merge_radius, pb.local_map.merge_radius);
  EXPECT_EQ(pa.local_map.cluster_gap, pb.local_map.cluster_gap);
  EXPECT_EQ(pa.local_map.free_resolution, pb.local_map.free_resolution);
  EXPECT_EQ(pa.local_map.pole_radius, pb.local_map.pole_radius);
  EXPECT_EQ(pa.ics.mode, pb.ics.mode);
  EXPECT_EQ(pa.ics.axis_step_deg, pb.ics.axis_step_deg);
  EXPECT_EQ(pa.ics.bin_size, pb.ics.bin_size);
  EXPECT_EQ(pa.ics.origin_snap, pb.ics.origin_snap);
  EXPECT_EQ(pa.ics.range, pb.ics.range);
  EXPECT_EQ(pa.ics.entropy_tolerance, pb.ics.entropy_tolerance);
  EXPECT_EQ(pa.ics.bin_phases, pb.ics.bin_phases);
  EXPECT_EQ(pa.ics.refine_axis, pb.ics.refine_axis);
  EXPECT_EQ(pa.ics.sign, pb.ics.sign);
  EXPECT_EQ(pa.descriptor.grid, pb.descriptor.grid);
  EXPECT_EQ(pa.descriptor.cell, pb.descriptor.cell);
  EXPECT_EQ(pa.descriptor.projection_rows, pb.descriptor.projection_rows);
  EXPECT_EQ(pa.descriptor.fold, pb.descriptor.fold);
  EXPECT_EQ(pa.descriptor.seed, pb.descriptor.seed);
  EXPECT_EQ(a.vpr.classes, b.vpr.classes);
  EXPECT_EQ(a.vpr.iterations, b.vpr.iterations);
  EXPECT_EQ(a.vpr.engine, b.vpr.engine);
  EXPECT_EQ(a.vpr.init, b.vpr.init);
  EXPECT_EQ(a.vpr.max_descriptors, b.vpr.max_descriptors);
  EXPECT_EQ(a.rrf.top, b.rrf.top);
  EXPECT_EQ(a.nnql.alpha, b.nnql.alpha);
  EXPECT_EQ(a.nnql.gamma, b.nnql.gamma);
  EXPECT_EQ(a.nnql.rho, b.nnql.rho);
  EXPECT_EQ(a.nnql.rho_insert, b.nnql.rho_insert);
  EXPECT_EQ(a.nnql.q0, b.nnql.q0);
  EXPECT_EQ(a.nnql.epsilon_slope, b.nnql.epsilon_slope);
  EXPECT_EQ(a.nnql.epsilon_offset, b.nnql.epsilon_offset);
  EXPECT_EQ(a.nnql.epochs, b.nnql.epochs);
  EXPECT_EQ(a.nnql.fast_index, b.nnql.fast_index);
  EXPECT_EQ(a.nnql.target, b.nnql.target);
  EXPECT_EQ(a.nnql.unseen, b.nnql.unseen);
  const RansacDef &ra = a.localization.ransac, &rb = b.localization.ransac;
  EXPECT_EQ(a.localization.success_radius, b.localization.success_radius);
  EXPECT_EQ(a.localization.tracking, b.localization.tracking);
  EXPECT_EQ(ra.inlier_radius, rb.inlier_radius);
  EXPECT_EQ(ra.max_pair_length, rb.max_pair_length);
  EXPECT_EQ(ra.min_pair_length, rb.min_pair_length);
  EXPECT_EQ(ra.pair_tolerance, rb.pair_tolerance);
  EXPECT_EQ(ra.max_pairs, rb.max_pairs);
  EXPECT_EQ(ra.max_iterations, rb.max_iterations);
  EXPECT_EQ(ra.stop_score, rb.stop_score);
  EXPECT_EQ(ra.confidence, rb.confidence);
  EXPECT_EQ(ra.score_slack, rb.score_slack);
  EXPECT_EQ(ra.refine_iterations, rb.refine_iterations);
  EXPECT_EQ(ra.max_hypotheses, rb.max_hypotheses);
  EXPECT_EQ(ra.min_score, rb.min_score);
  EXPECT_EQ(ra.relative_score, rb.relative_score);
  EXPECT_EQ(ra.merge_distance, rb.merge_distance);
  EXPECT_EQ(ra.merge_angle_deg, rb.merge_angle_deg);
  EXPECT_EQ(a.methods, b.methods);
  EXPECT_EQ(a.output.dir, b.output.dir);
  EXPECT_EQ(a.output.episodes, b.output.episodes);
}

inline void expect_round_trip(const Scenario& s) {
  const std::string y = to_yaml(s);
  SCOPED_TRACE(y);
  const Scenario back = load_scenario_text(y, "roundtrip.yaml");
  expect_same(s, back);
  EXPECT_EQ(to_yaml(back), y);
}

inline std::vector<fs::path> scenario_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kSource / "scenarios"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// A fresh temporary folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("amm_scenario_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

}  // namespace amm::test
