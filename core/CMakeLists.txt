amm_module(core
  rng.cpp
  parallel.cpp
  progress.cpp
  cancel.cpp
  atomic_file.cpp
  text.cpp
  binary_io.cpp
  statistics.cpp
  run_metrics.cpp
  cpu.cpp
  def_check.cpp)
target_link_libraries(amm_core PUBLIC Threads::Threads)
