#include "figures/episode_viewer.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config/scenario.h"
#include "core/text.h"
#include "experiment/experiment.h"

using namespace amm;

namespace {

// Test episode 1 of the built-in quick scenario's road layout (the reference policy
// forward: no training), as `amm render` records it.
const EpisodeRecord& road_record() {
  static const EpisodeRecord record = [] {
    const Scenario s = builtin_scenario({"episode.steps=12"});
    return record_test_episode(s, s.layouts[1], "forward", 1, RunOptions{2, "", ""});
  }();
  return record;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The number after "key": in a JSON object's text, from `from` on.
double field(const std::string& json, const std::string& key, std::size_t& from) {
  const std::size_t at = json.find("\"" + key + "\":", from);
  EXPECT_NE(at, std::string::npos) << key;
  from = at + key.size() + 3;
  return std::stod(json.substr(from, 32));
}

}  // namespace

// The page's data are the trace's rows: per step the same pose, detected count, new
// poles and localized flag (both come from one record).
TEST(EpisodeViewer, DataAreTheTracesRows) {
  const EpisodeRecord& r = road_record();
  const std::string json = episode_viewer_json(r, EpisodeViewerDef{});
  const std::string csv = episode_trace_csv(r);  // kept: the rows are views into it
  const std::vector<std::string_view> rows = split(csv, '\n');
  std::size_t from = json.find("\"steps\":[");
  ASSERT_NE(from, std::string::npos);
  int steps = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].empty()) continue;
    const std::vector<std::string_view> f = split(rows[i], ',');
    EXPECT_NEAR(field(json, "x", from), std::stod(std::string(f[1])), 1e-3) << "step " << steps;
    EXPECT_NEAR(field(json, "y", from), std::stod(std::string(f[2])), 1e-3) << "step " << steps;
    EXPECT_NEAR(rad2deg(field(json, "th", from)), std::stod(std::string(f[3])), 1e-3) << "step " << steps;
    EXPECT_EQ(field(json, "detected", from), std::stod(std::string(f[7]))) << "step " << steps;
    EXPECT_EQ(field(json, "new_poles", from), std::stod(std::string(f[6]))) << "step " << steps;
    EXPECT_EQ(field(json, "localized", from), std::stod(std::string(f[8]))) << "step " << steps;
    ++steps;
  }
  EXPECT_EQ(steps, 13);
  EXPECT_EQ(count(json, "\"hit\":"), 13u);
  EXPECT_EQ(count(json, "\"hyp\":"), 13u);
}

// The local map the page draws, in the world: with exact odometry every landmark lies
// near a pole of the environment (the estimates of one-hit runs and the running means are
// off by up to 0.17 m here), and the map grows with the poles detected.
TEST(EpisodeViewer, RecordsTheLocalMapInTheWorld) {
  const EpisodeRecord& r = road_record();
  ASSERT_EQ(r.local_map.size(), r.history.poses.size());
  for (std::size_t t = 0; t < r.local_map.size(); ++t) {
    EXPECT_GT(r.local_map[t].size(), 0u) << t;
    if (t) {
      EXPECT_GE(r.local_map[t].size(), r.local_map[t - 1].size());
    }
    for (const Vec2& l : r.local_map[t]) {
      double best = 1e9;
      for (const Vec2& p : r.history.poles) best = std::min(best, (p - l).norm());
      EXPECT_LT(best, 0.25) << "step " << t << " landmark " << l.x << "," << l.y;
    }
  }
}

// One self-contained page: inline script and data, a policy that loads nothing, no
// address to fetch; a name with markup cannot end the data or the title early.
TEST(EpisodeViewer, PageIsSelfContainedAndEscaped) {
  EpisodeRecord r = road_record();
  r.layout = "road</script><script>alert(1)</script>";
  const std::string html = episode_viewer_html(r, EpisodeViewerDef{"a <b>title</b> {{DATA}}", "FORWARD", 10, 1});
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("Content-Security-Policy\" content=\"default-src 'none'"), std::string::npos);
  EXPECT_EQ(count(html, "</script>"), 2u);  // the data's and the viewer's, nothing from the name
  EXPECT_EQ(count(html, "<script"), 2u);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_NE(html.find("road\\u003c/script>"), std::string::npos);
  EXPECT_NE(html.find("<title>amm episode: a &lt;b&gt;title&lt;/b&gt; {{DATA}}</title>"), std::string::npos);
  EXPECT_EQ(count(html, "{{DATA}}"), 2u);  // the title's own text, twice; the data placeholder is filled
  for (const char* id : {"id=\"step\"", "id=\"play\"", "id=\"c-detected\"", "id=\"c-localized\"",
                         "id=\"c-localized-steps\"", "id=\"view\""}) {
    EXPECT_NE(html.find(id), std::string::npos) << id;
  }
}
