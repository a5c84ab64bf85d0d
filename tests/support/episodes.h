// Shared episode settings of the tests.
#pragma once

#include "agent/episode.h"
#include "agent/ics.h"

namespace amm::test {

// The default episode setup with `steps` steps and the ICS in `mode`.
inline EpisodeSetup episode_setup(int steps, IcsMode mode) {
  EpisodeSetup setup;
  setup.episode.steps = steps;
  setup.perception.ics.mode = mode;
  return setup;
}

}  // namespace amm::test
