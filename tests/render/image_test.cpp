// render/image.h: PNG files.
#include "render/image.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.h"
#include "render/canvas.h"
#include "tests/support/render_support.h"

namespace amm {
namespace {

using namespace amm::test;

TEST(RenderImage, PngIsWrittenAtomicallyAndReadsBack) {
  TempDir dir;
  Image img(30, 20, colors::white);
  img.set(3, 4, colors::red);
  const std::string path = (dir.path / "x.png").string();
  write_png(img, path);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"x.png"});  // no temporary left
  const Image back = read_image(path);
  ASSERT_EQ(back.width, 30);
  ASSERT_EQ(back.height, 20);
  EXPECT_EQ(back.bgr, img.bgr);  // PNG is lossless
  EXPECT_THROW(write_png(img, (dir.path / "missing" / "x.png").string()), IoError);
  EXPECT_THROW(write_png(Image{}, (dir.path / "empty.png").string()), RenderError);
  EXPECT_THROW(read_image((dir.path / "none.png").string()), RenderError);
  EXPECT_EQ(dir.files(), std::vector<std::string>{"x.png"});
}

}  // namespace
}  // namespace amm
