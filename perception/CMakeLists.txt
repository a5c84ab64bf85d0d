# perception/: what the agent makes of its scans: the local map, the ICS (domain-invariant
# coordinate system) and the LMD (local map descriptor). Knows matching/ (scan registration), sim/ and core/.
amm_module(perception
  local_map.cpp
  ics.cpp
  descriptor.cpp
  perception.cpp
  known_ground.cpp)
target_link_libraries(amm_perception PUBLIC amm::matching amm::sim amm::core)
