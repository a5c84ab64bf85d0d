// render/figure_file.h: the format rule, and every figure in every format opens (PNG
// decodes, SVG parses as XML, PDF has a page) and shows the same picture.
#include "render/figure_file.h"

#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/tree.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "render/episode_figure.h"
#include "render/result_figure.h"
#include "tests/support/render_support.h"

namespace amm {
namespace {

using namespace amm::test;

TEST(RenderFigureFile, FormatComesFromTheOptionOrTheExtension) {
  EXPECT_EQ(figure_format("a/fig.png"), FigureFormat::png);
  EXPECT_EQ(figure_format("fig.SVG"), FigureFormat::svg);
  EXPECT_EQ(figure_format("fig.pdf"), FigureFormat::pdf);
  EXPECT_EQ(figure_format("fig.pdf", "pdf"), FigureFormat::pdf);
  EXPECT_EQ(figure_format("fig", "svg"), FigureFormat::svg);         // no extension: the option
  EXPECT_EQ(figure_format("fig.figure", "pdf"), FigureFormat::pdf);  // an unknown one: the option
  EXPECT_THROW(figure_format("fig.png", "svg"), FigureFormatError);  // contradiction
  EXPECT_THROW(figure_format("fig.svg", "png"), FigureFormatError);
  EXPECT_THROW(figure_format("fig.png", "jpeg"), FigureFormatError);  // unknown format
  EXPECT_THROW(figure_format("fig.png", "PNG"), FigureFormatError);   // lower case only
  EXPECT_THROW(figure_format("fig"), FigureFormatError);              // neither
  EXPECT_THROW(figure_format("fig.jpg"), FigureFormatError);
  try {
    figure_format("out/ep.png", "pdf");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out/ep.png"), std::string::npos) << e.what();
  }
  EXPECT_STREQ(figure_format_name(FigureFormat::svg), "svg");
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What a command prints on stdout (exit status in *code).
std::string output_of(const std::string& cmd, int* code) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  *code = ::pclose(p);
  return out;
}

// Writes what `draw` draws in every format and checks each file opens as its format says
// and, read back by an independent reader (librsvg, poppler), shows the cairo raster.
template <class Draw>
void check_every_format(const fs::path& dir, const std::string& stem, Draw draw) {
  auto cairo = make_figure_canvas(FigureFormat::svg);
  draw(*cairo);
  const Image reference = cairo->render();  // the cairo raster of the same drawing
  for (FigureFormat f : {FigureFormat::png, FigureFormat::svg, FigureFormat::pdf}) {
    const fs::path path = dir / (stem + "." + figure_format_name(f));
    auto canvas = make_figure_canvas(f);
    draw(*canvas);
    const int w = canvas->width(), h = canvas->height();
    EXPECT_EQ(w, reference.width);
    EXPECT_EQ(h, reference.height);
    write_figure(*canvas, f, path.string());
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    const std::string bytes = slurp(path);
    Image seen;
    int code = 0;
    if (f == FigureFormat::png) {
      // PNG: decodes (OpenCV), to the figure's size; drawn by OSMesa, so compared loosely.
      seen = read_image(path.string());
      ASSERT_EQ(seen.width, w);
      ASSERT_EQ(seen.height, h);
      EXPECT_GT(agreement(seen, reference, 60), 0.95) << path;
      continue;
    }
    if (f == FigureFormat::svg) {
      // SVG: well-formed XML, an <svg> root of the figure's size in pixels.
      xmlDocPtr doc = xmlReadMemory(bytes.data(), static_cast<int>(bytes.size()), "figure.svg", nullptr,
                                    XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING | XML_PARSE_HUGE);
      ASSERT_NE(doc, nullptr) << path << " is not well-formed XML";
      xmlNodePtr root = xmlDocGetRootElement(doc);
      ASSERT_NE(root, nullptr);
      EXPECT_STREQ(reinterpret_cast<const char*>(root->name), "svg");
      xmlChar* width = xmlGetProp(root, reinterpret_cast<const xmlChar*>("width"));
      ASSERT_NE(width, nullptr);
      EXPECT_EQ(std::string(reinterpret_cast<const char*>(width)), std::to_string(w) + "px");
      xmlFree(width);
      xmlFreeDoc(doc);
      EXPECT_EQ(bytes.find("<image"), std::string::npos) << "vector, not an embedded raster";
      const fs::path png = dir / (stem + ".svg.png");
      output_of("rsvg-convert '" + path.string() + "' -o '" + png.string() + "'", &code);
      ASSERT_EQ(code, 0) << "rsvg-convert (librsvg2-bin, scripts/setup.sh) could not read " << path;
      seen = read_image(png.string());
    } else {
      // PDF: a PDF with one page of the figure's size in points (1 px = 1 pt).
      EXPECT_EQ(bytes.rfind("%PDF-", 0), 0u);
      const std::string info = output_of("pdfinfo '" + path.string() + "'", &code);
      ASSERT_EQ(code, 0) << "pdfinfo (poppler-utils, scripts/setup.sh) could not read " << path << ": " << info;
      EXPECT_NE(info.find("Pages:           1\n"), std::string::npos) << info;
      EXPECT_NE(info.find("Page size:       " + std::to_string(w) + " x " + std::to_string(h) + " pts"),
                std::string::npos)
          << info;
      const fs::path png = dir / (stem + ".pdf");
      output_of("pdftoppm -png -r 72 -singlefile '" + path.string() + "' '" + png.string() + "'", &code);
      ASSERT_EQ(code, 0);
      seen = read_image(png.string() + ".png");
    }
    ASSERT_EQ(seen.width, w) << path;
    ASSERT_EQ(seen.height, h) << path;
    EXPECT_GT(agreement(seen, reference, 60), 0.97) << path;
  }
}

ResultFigureInput small_result() {
  ResultFigureInput in;
  ResultColumn col;
  col.title = "ROAD";
  col.view = {{400, 400}, {600, 600}};
  for (int i = 0; i <= 200; i += 3) col.map.push_back({400.0 + i, 500});
  col.target = col.map;
  col.target.push_back({450, 530});
  col.dummy1 = {{470, 520}};
  col.dummy2 = {{520, 470}};
  col.geometry = {{0, 500}, {1000, 500}};
  col.geometry_hide_m = 0.05;
  col.geometry_label = "Road line";
  MethodSeries a{"RANDOM", {}, std::nullopt, {}, {}, false}, b{"FORWARD (reference)", {}, std::nullopt, {}, {}, true};
  for (int t = 0; t <= 100; ++t) {
    a.values.push_back(40 * (1 - std::exp(-t / 30.0)));
    a.lo.push_back(a.values.back() - 5);
    a.hi.push_back(a.values.back() + 5);
    b.values.push_back(60 * (1 - std::exp(-t / 20.0)));
  }
  col.detected = {a, b};
  col.localized = {a, b};
  in.columns = {col, col};
  in.columns[1].title = "CIRCULAR";
  return in;
}

TEST(RenderFigureFile, EveryFormatOfBothFiguresOpens) {
  TempDir dir;
  const ResultFigureInput result = small_result();
  ResultFigureDef rdef;
  rdef.title = "test: mean of 3 seeds";
  rdef.caption = "LMD: local map descriptor; RRT: reciprocal rank transfer.";
  check_every_format(dir.path, "fig5", [&](Canvas& c) { draw_result_figure(c, result, rdef); });
  EpisodeHistory ep = line_episode(12);
  ep.hypotheses[9] = {{{{503, 497}, 0.3}, 0.95}, {{{490, 505}, 2.0}, 0.6}};
  ep.estimated = ep.poses;
  for (Pose2& p : ep.estimated) p.p.y += 1.5;
  ep.dummy_poles = {{495, 510}};
  EpisodeFigureDef edef;
  edef.steps = {1, 4, 9};
  edef.frame_size = 300;
  edef.caption = "line episode, test only";
  check_every_format(dir.path, "episode", [&](Canvas& c) { draw_episode_figure(c, ep, edef); });
  // Nothing but the figures and their read-backs; no temporary file left.
  for (const std::string& f : dir.files()) EXPECT_EQ(f.find(".tmp-"), std::string::npos) << f;
}

TEST(RenderFigureFile, FigureSizeDoesNotDependOnTheBackEnd) {
  const ResultFigureInput result = small_result();
  const ResultFigureDef def;
  auto gl = make_figure_canvas(FigureFormat::png);
  auto vec = make_figure_canvas(FigureFormat::pdf);
  draw_result_figure(*gl, result, def);
  draw_result_figure(*vec, result, def);
  const PixelPoint size = result_figure_size(result, def);
  EXPECT_EQ(gl->width(), static_cast<int>(size.x));
  EXPECT_EQ(vec->width(), gl->width());
  EXPECT_EQ(vec->height(), gl->height());
}

}  // namespace
}  // namespace amm
