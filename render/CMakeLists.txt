# Off-screen figures and videos (docs/RENDERING.md): OSMesa (software GL) and cairo (SVG,
# PDF) behind the Canvas interface, text and image/video files through OpenCV. Neither
# GL, cairo nor OpenCV headers appear in this module's public headers, so all stay PRIVATE.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)

amm_module(render
  color.cpp
  image.cpp
  canvas.cpp
  canvas_factory.cpp
  osmesa_canvas.cpp
  cairo_canvas.cpp
  figure_file.cpp
  axes.cpp
  episode_figure.cpp
  result_figure.cpp
  sweep_figure.cpp
  video.cpp)
# render draws from its own plain input structs (render/episode_figure.h,
# render/result_figure.h) and needs only core; the bridge from the runner's records to
# them is figures/experiment_figures.cpp.
target_link_libraries(amm_render PUBLIC amm::core
  PRIVATE PkgConfig::OSMESA PkgConfig::CAIRO opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(amm_render PRIVATE ${OpenCV_INCLUDE_DIRS})
