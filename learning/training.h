// The two training stages: exploration episodes that collect descriptors
// for the place classes, then Q-learning, one episode per training environment.
//
// Promise: collect_descriptors() runs its episodes on `threads` threads into fixed
// slots (environment order), so its output does not depend on the thread count;
// train_q() is one fixed-order sequence of episodes, so the learned memory is a pure
// function of its inputs. Streams: (seed, "explore-start"/"explore", k) and
// (seed, "train-start"/"train", epoch * N + k), per source.
#pragma once

#include <cstdint>
#include <vector>

#include "episode/episode.h"
#include "learning/nnql.h"
#include "sim/environment.h"

namespace amm {

class ProgressBar;

// The LMD code of every step (0..T) of one random-policy episode per training
// environment, with the setup's perception (its ICS mode decides the codes).
std::vector<std::uint64_t> collect_descriptors(const EnvironmentSet& envs, const EpisodeSetup& setup,
                                               std::uint64_t seed, int threads, ProgressBar* progress = nullptr);

// The reward training learns from when it is not the episode's own (the new poles):
// begin() is called before every training episode (environment k, episode `index`) and
// returns that episode's observer (sees every step first) and reward; both stay valid
// until the next begin(). experiment/training_reward.h has the localizing one.
class TrainingReward {
 public:
  struct ForEpisode {
    EpisodeObserver* observer = nullptr;
    StepReward* reward = nullptr;
  };
  virtual ~TrainingReward() = default;
  virtual ForEpisode begin(int k, std::uint64_t index) = 0;
};

struct TrainingStats {
  long episodes = 0;
  long steps = 0;
  double seconds = 0;
};

// One layout's training environments as Q-learning plays them: its setup, the seed of
// its streams and its reward (null: the episodes' own, the paper's).
struct TrainingSource {
  const EnvironmentSet* envs = nullptr;
  EpisodeSetup setup;
  std::uint64_t seed = 0;
  TrainingReward* reward = nullptr;
};

// Q-learning over one or more sources with the same number N of training environments
// (a cross-layout model has several): for each epoch e and environment k, one episode of
// each source in order. Episode i = (e N + k) L + l (L sources) sets the exploration
// schedule; source l's episode draws (seed_l, "train-start"/"train", e N + k), so each
// source's episodes start where a model of that source alone starts them, and with one
// source this is the single-source call below.
TrainingStats train_q(NnqlPlanner& planner, const std::vector<TrainingSource>& sources, int epochs,
                      ProgressBar* progress = nullptr);
// `reward`: null for the episodes' own reward (the paper's).
TrainingStats train_q(NnqlPlanner& planner, const EnvironmentSet& envs, const EpisodeSetup& setup, std::uint64_t seed,
                      int epochs, ProgressBar* progress = nullptr, TrainingReward* reward = nullptr);

}  // namespace amm
