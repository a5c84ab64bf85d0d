# libxml2 parses the SVG files (figure_file_test.cpp); rsvg-convert and pdftoppm/pdfinfo
# (librsvg2-bin, poppler-utils) read the SVG and PDF files back.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
amm_test(render_test SOURCES axes_test.cpp canvas_test.cpp cairo_canvas_test.cpp episode_figure_test.cpp
  figure_file_test.cpp image_test.cpp result_figure_test.cpp sweep_figure_test.cpp video_test.cpp
  LIBS amm::render PkgConfig::LIBXML2)
