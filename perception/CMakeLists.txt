# perception/: what the agent makes of its scans: the local map, the ICS (instance-specific
# coordinate system) and the LMD (local map descriptor). Knows sim/ and core/ only.
amm_module(perception
  local_map.cpp
  ics.cpp
  descriptor.cpp
  perception.cpp)
target_link_libraries(amm_perception PUBLIC amm::sim amm::core)
