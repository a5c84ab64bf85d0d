amm_test(config_test SOURCES errors_test.cpp file_layout_test.cpp overrides_test.cpp reader_test.cpp scenario_test.cpp
  to_yaml_test.cpp
  LIBS amm::config)
