amm_test(perception_test SOURCES perception_test.cpp registration_test.cpp ics_shift.cpp ics_shift_test.cpp
  known_ground_test.cpp
  LIBS amm::perception)

# The ICS axis error under a local domain shift, both axis rules (docs/EXPERIMENTS.md).
add_executable(ics_shift_table ics_shift_table.cpp ics_shift.cpp)
target_link_libraries(ics_shift_table PRIVATE amm::perception)
target_include_directories(ics_shift_table PRIVATE ${PROJECT_SOURCE_DIR})
