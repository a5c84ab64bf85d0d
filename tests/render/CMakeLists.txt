amm_test(render_test SOURCES axes_test.cpp canvas_test.cpp episode_figure_test.cpp image_test.cpp result_figure_test.cpp video_test.cpp
  LIBS amm::render)
