// Google Benchmark: off-screen rendering on OSMesa/llvmpipe (docs/PERFORMANCE.md,
// "Rendering"). A synthetic circular-layout episode (100 poles on R = 40 m around
// (500, 500), 100 steps of 10-20 m moves near the circle, 360 analytic rays a step,
// a few pose hypotheses a step) stands in for a real one, so this measures the renderer
// alone.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/rng.h"
#include "render/canvas.h"
#include "render/episode_figure.h"
#include "render/figure_file.h"
#include "render/image.h"
#include "render/result_figure.h"
#include "render/video.h"

using namespace amm;

namespace {

EpisodeHistory synthetic_episode(int steps) {
  Rng rng(11);
  EpisodeHistory in;
  for (int i = 0; i < 100; ++i) {
    const double a = (i + rng.uniform()) * 2 * M_PI / 100;
    in.poles.push_back({500 + 40 * std::cos(a), 500 + 40 * std::sin(a)});
  }
  Pose2 pose{{540, 500}, M_PI / 2};
  const double moves[] = {-20, -10, 0, 10, 20};
  for (int t = 0; t <= steps; ++t) {
    if (t > 0) {
      for (int tries = 0; tries < 1000; ++tries) {
        const double dx = moves[rng.below(5)], dy = moves[rng.below(5)];
        if (dx == 0 && dy == 0) continue;
        const Vec2 q{pose.p.x + dx, pose.p.y + dy};
        if (std::fabs((q - Vec2{500, 500}).norm() - 40) < 12) {
          pose = {q, std::atan2(dy, dx)};
          break;
        }
      }
    }
    in.poses.push_back(pose);
    std::vector<int> det;
    std::vector<Vec2> rays;
    for (int k = 0; k < 360; ++k) {
      const Vec2 d{std::cos(deg2rad(k)), std::sin(deg2rad(k))};
      double best = 10;
      int hit = -1;
      for (int i = 0; i < 100; ++i) {
        const Vec2 c = in.poles[static_cast<std::size_t>(i)] - pose.p;
        const double b = c.dot(d), h2 = c.norm2() - b * b;
        if (b <= 0 || h2 > 0.01) continue;
        const double s = b - std::sqrt(0.01 - h2);
        if (s < best) {
          best = s;
          hit = i;
        }
      }
      rays.push_back(pose.p + d * best);
      if (hit >= 0 && (det.empty() || det.back() != hit)) det.push_back(hit);
    }
    in.detected.push_back(det);
    in.rays.push_back(rays);
    std::vector<ScoredPose> hyps;
    for (int h = 0; h < 5; ++h) {
      const double a = rng.uniform(0, 2 * M_PI);
      hyps.push_back({{{500 + 40 * std::cos(a), 500 + 40 * std::sin(a)}, rng.uniform(-M_PI, M_PI)}, rng.uniform()});
    }
    hyps.push_back({pose, 0.9});
    in.hypotheses.push_back(hyps);
  }
  return in;
}

// One 1024 x 1024 frame: draw, read back, text. range(0): rays off/on; range(1):
// anti-aliasing (0 none, 1 2x2 supersampling = the default, 2 4x multisampling).
void BM_EpisodeFrame1024(benchmark::State& state) {
  const EpisodeHistory in = synthetic_episode(100);
  CanvasDef cd;
  cd.width = cd.height = 1024;
  cd.antialias = static_cast<AntiAlias>(state.range(1));
  auto canvas = make_canvas(cd);
  EpisodeFigureDef def;
  def.frame_size = 1024;
  def.show_rays = state.range(0) != 0;
  int t = 0;
  for (auto _ : state) {
    Image img = render_episode_frame(*canvas, in, t, def);
    benchmark::DoNotOptimize(img.bgr.data());
    t = (t + 1) % static_cast<int>(in.poses.size());
  }
  state.SetLabel(canvas->backend_name());
}
BENCHMARK(BM_EpisodeFrame1024)
    ->ArgNames({"rays", "aa"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond);

// The same frame encoded as PNG bytes (what writing a figure adds).
void BM_EpisodeFrame1024Png(benchmark::State& state) {
  const EpisodeHistory in = synthetic_episode(100);
  auto canvas = make_canvas({1024, 1024});
  EpisodeFigureDef def;
  def.frame_size = 1024;
  const Image img = render_episode_frame(*canvas, in, 31, def);
  for (auto _ : state) {
    std::string png = encode_png(img);
    benchmark::DoNotOptimize(png.data());
  }
}
BENCHMARK(BM_EpisodeFrame1024Png)->Unit(benchmark::kMillisecond);

// Times draw(canvas) again and again on one canvas made before the loop.
template <class Draw>
void time_figure(benchmark::State& state, const CanvasDef& size, Draw draw) {
  auto canvas = make_canvas(size);
  for (auto _ : state) {
    Image img = draw(canvas.get());
    benchmark::DoNotOptimize(img.bgr.data());
  }
}

// The Fig. 3 grid: 9 frames of 400 px.
void BM_EpisodeFigure(benchmark::State& state) {
  const EpisodeHistory in = synthetic_episode(100);
  time_figure(state, {1200, 1200}, [&](Canvas* canvas) { return render_episode_figure(in, {}, canvas); });
}
BENCHMARK(BM_EpisodeFigure)->Unit(benchmark::kMillisecond);

// A 100-step (101-frame) episode video; range(0): frame size in px.
void BM_Video100(benchmark::State& state) {
  const EpisodeHistory in = synthetic_episode(100);
  auto canvas = make_canvas({64, 64});
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("amm_render_bench_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  VideoDef def;
  def.frame_size = static_cast<int>(state.range(0));
  def.frame.show_rays = true;
  std::string codec;
  for (auto _ : state) {
    const VideoResult r = write_episode_video((dir / "bench.mp4").string(), in, def, canvas.get());
    codec = r.fourcc;
  }
  std::filesystem::remove_all(dir);
  state.SetLabel("codec " + codec);
}
BENCHMARK(BM_Video100)->Arg(720)->Arg(1024)->Unit(benchmark::kSecond)->Iterations(2);

// The Fig. 5 figure's input: 3 columns of synthetic poles and curves (with bands).
ResultFigureInput synthetic_result() {
  ResultFigureInput in;
  Rng rng(3);
  for (int c = 0; c < 3; ++c) {
    ResultColumn col;
    col.title = c == 0 ? "CIRCULAR" : (c == 1 ? "ROAD" : "RECTANGULAR");
    for (auto* v : {&col.map, &col.target, &col.dummy1, &col.dummy2})
      for (int i = 0; i < 800; ++i) v->push_back({rng.uniform(400, 600), rng.uniform(400, 600)});
    for (int m = 0; m < 4; ++m) {
      MethodSeries s;
      s.name = "method " + std::to_string(m);
      for (int t = 0; t <= 100; ++t) {
        s.values.push_back((20 + 15 * m) * (1 - std::exp(-t / 25.0)));
        s.lo.push_back(s.values.back() - 4);
        s.hi.push_back(s.values.back() + 4);
      }
      col.detected.push_back(s);
      col.localized.push_back(s);
    }
    in.columns.push_back(col);
  }
  return in;
}

// The Fig. 5 figure as an image (OSMesa).
void BM_ResultFigure(benchmark::State& state) {
  const ResultFigureInput in = synthetic_result();
  time_figure(state, {64, 64}, [&](Canvas* canvas) { return render_result_figure(in, {}, canvas); });
}
BENCHMARK(BM_ResultFigure)->Unit(benchmark::kMillisecond);

// The Fig. 5 figure drawn on the cairo canvas and encoded; range(0): 0 SVG, 1 PDF.
void BM_ResultFigureVector(benchmark::State& state) {
  const ResultFigureInput in = synthetic_result();
  const FigureFormat f = state.range(0) == 0 ? FigureFormat::svg : FigureFormat::pdf;
  auto canvas = make_figure_canvas(f);
  std::size_t bytes = 0;
  for (auto _ : state) {
    draw_result_figure(*canvas, in, {});
    const std::string file = canvas->encode(f);
    bytes = file.size();
    benchmark::DoNotOptimize(file.data());
  }
  state.SetLabel(std::string(figure_format_name(f)) + ", " + std::to_string(bytes / 1024) + " KiB");
}
BENCHMARK(BM_ResultFigureVector)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Context set-up: what a figure costs when no canvas is passed in.
void BM_CanvasCreate(benchmark::State& state) {
  for (auto _ : state) {
    auto canvas = make_canvas({1024, 1024});
    benchmark::DoNotOptimize(canvas.get());
  }
}
BENCHMARK(BM_CanvasCreate)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
