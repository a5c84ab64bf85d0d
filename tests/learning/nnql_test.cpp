#include "learning/nnql.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"

using namespace amm;

namespace {

// A chain 0 - 1 - 2 - 3 - 4: action 0 moves right, 1 moves left (left of 0 stays);
// reaching 4 gives reward 1 and ends the episode. States are far-apart codes, rho = 0:
// NNQL is tabular Q-learning here, so the values are known by hand:
// Q(i, right) = gamma^(3 - i), Q(i, left) = gamma * Q(max(i - 1, 0), right).
struct Chain {
  std::vector<std::uint64_t> codes;
  explicit Chain(Rng& rng) {
    while (codes.size() < 5) {
      const std::uint64_t c = rng.next_u64();
      bool far = true;
      for (auto o : codes) far &= std::popcount(o ^ c) > 8;
      if (far) codes.push_back(c);
    }
  }
};

void run_chain_episode(NnqlPlanner& p, const Chain& chain, Rng& rng) {
  std::vector<std::uint8_t> exec{1, 1};
  p.begin_episode();
  int s = 0;
  for (int t = 1; t <= 50; ++t) {
    PlanContext ctx;
    ctx.step = t;
    ctx.executable = &exec;
    ctx.executable_count = 2;
    ctx.code = chain.codes[static_cast<std::size_t>(s)];
    const int a = p.choose(ctx, rng);
    s = a == 0 ? s + 1 : std::max(0, s - 1);
    const double r = s == 4 ? 1.0 : 0.0;
    p.observe(a, r);
    if (s == 4) break;
  }
  p.end_episode();
}

}  // namespace

TEST(Nnql, ChainConvergesToHandValues) {
  Rng rng(1);
  const Chain chain(rng);
  NnqlDef def;
  def.rho = 0;
  def.alpha = 0.2;
  def.epsilon_slope = 0.0;  // constant epsilon = 1 / (0 + 2) = 0.5: explore both actions
  def.epsilon_offset = 2.0;
  NnqlPlanner p("chain", def, StateKind::Code, 2, nullptr);
  for (int e = 0; e < 3000; ++e) {
    p.set_training(true, e);
    run_chain_episode(p, chain, rng);
  }
  const double g = def.gamma;
  for (int i = 0; i < 4; ++i) {
    const NnqlState s = p.state_of(chain.codes[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(p.q_value(s, 0), std::pow(g, 3 - i), 1e-3) << "state " << i;
    EXPECT_NEAR(p.q_value(s, 1), g * std::pow(g, 3 - std::max(i - 1, 0)), 1e-3) << "state " << i;
  }
  // One memory item per (state, action) seen: rho_insert = 0 stores no duplicates.
  EXPECT_EQ(p.memory().action(0).size(), 4u);
  EXPECT_EQ(p.memory().action(1).size(), 4u);
  // The greedy test policy walks right.
  p.set_training(false);
  std::vector<std::uint8_t> exec{1, 1};
  for (int i = 0; i < 4; ++i) {
    PlanContext ctx;
    ctx.executable = &exec;
    ctx.executable_count = 2;
    ctx.code = chain.codes[static_cast<std::size_t>(i)];
    EXPECT_EQ(p.choose(ctx, rng), 0);
  }
}

TEST(Nnql, NeighbourhoodMeanAndQ0) {
  NnqlDef def;
  def.q0 = -7;
  NnqlPlanner p("codes", def, StateKind::Code, 1, nullptr);
  NnqlState a{0b0000, {}}, b{0b0011, {}}, far{~0ULL, {}};
  p.memory().action(0).insert(a, 1.0);
  p.memory().action(0).insert(b, 3.0);
  EXPECT_DOUBLE_EQ(p.q_value(a, 0), 2.0);             // both within Hamming 2
  EXPECT_DOUBLE_EQ(p.q_value({0b0111, {}}, 0), 3.0);  // only b within 2
  EXPECT_DOUBLE_EQ(p.q_value(far, 0), -7.0);
}

TEST(Nnql, UpdateMovesNeighboursAndInsertsNewStates) {
  NnqlDef def;
  def.alpha = 0.5;
  NnqlPlanner p("codes", def, StateKind::Code, 1, nullptr);
  p.set_training(true, 0);
  std::vector<std::uint8_t> exec{1};
  Rng rng(3);
  PlanContext ctx;
  ctx.executable = &exec;
  ctx.executable_count = 1;
  p.begin_episode();
  ctx.code = 0;
  p.choose(ctx, rng);
  p.observe(0, 4.0);
  p.end_episode();  // y = r = 4: a new item q = 4
  ASSERT_EQ(p.memory().action(0).size(), 1u);
  EXPECT_DOUBLE_EQ(p.memory().action(0).q[0], 4.0);
  p.begin_episode();
  ctx.code = 1;  // within rho = 2 of code 0: moves it, and is inserted (not a duplicate)
  p.choose(ctx, rng);
  p.observe(0, 0.0);
  p.end_episode();
  ASSERT_EQ(p.memory().action(0).size(), 2u);
  EXPECT_DOUBLE_EQ(p.memory().action(0).q[0], 2.0);  // 4 + 0.5 * (0 - 4)
  EXPECT_DOUBLE_EQ(p.memory().action(0).q[1], 0.0);
}

TEST(Nnql, BruteForceAndFastMemoriesTrainTheSame) {
  Rng data(9);
  std::vector<std::uint64_t> bases;
  bases.reserve(30);
  for (int i = 0; i < 30; ++i) bases.push_back(data.next_u64());
  auto train = [&](bool fast) {
    NnqlDef def;
    def.fast_index = fast;
    NnqlPlanner p("codes", def, StateKind::Code, 4, nullptr);
    Rng rng(4), world(5);
    std::vector<std::uint8_t> exec{1, 1, 0, 1};
    for (int e = 0; e < 200; ++e) {
      p.set_training(true, e);
      p.begin_episode();
      for (int t = 0; t < 20; ++t) {
        PlanContext ctx;
        ctx.executable = &exec;
        ctx.executable_count = 3;
        ctx.code = bases[world.below(bases.size())] ^ (1ULL << world.below(64));
        const int a = p.choose(ctx, rng);
        p.observe(a, static_cast<double>(world.below(3)));
      }
      p.end_episode();
    }
    std::vector<double> all;
    for (int a = 0; a < 4; ++a) all.insert(all.end(), p.memory().action(a).q.begin(), p.memory().action(a).q.end());
    return all;
  };
  const auto fast = train(true), slow = train(false);
  EXPECT_EQ(fast, slow);
  EXPECT_GT(fast.size(), 100u);
}

// Three actions on 64-bit code states, rho = 2 and q0 = 0.5, memories empty.
NnqlPlanner three_action_planner() {
  NnqlDef def;
  def.rho = 2;
  def.q0 = 0.5;
  return NnqlPlanner("t", def, StateKind::Code, 3, nullptr);
}

// A test decision at `code` among the actions `exec` marks.
PlanContext decision_at(std::uint64_t code, const std::vector<std::uint8_t>& exec) {
  PlanContext ctx;
  ctx.step = 1;
  ctx.executable = &exec;
  ctx.executable_count = static_cast<int>(std::count(exec.begin(), exec.end(), 1));
  ctx.code = code;
  return ctx;
}

TEST(Nnql, UnseenActionsBackOffToTheActionMeanOnlyWhenAsked) {
  NnqlPlanner trained = three_action_planner();
  // Action 0: items q = 1 and 3 far from the query; action 1: one item q = 7 near it;
  // action 2: empty.
  const std::uint64_t query = 0x0123456789abcdefULL;
  trained.memory().action(0).insert(trained.state_of(~query), 1.0);
  trained.memory().action(0).insert(trained.state_of(~query ^ 0xff), 3.0);
  trained.memory().action(1).insert(trained.state_of(query ^ 1), 7.0);
  const NnqlState s = trained.state_of(query);
  const auto paper = trained.test_copy();
  EXPECT_EQ(paper->q_value(s, 0), 0.5);  // no neighbour: q0
  EXPECT_EQ(paper->q_value(s, 1), 7.0);
  EXPECT_EQ(paper->q_value(s, 2), 0.5);
  const auto backoff = trained.test_copy(NnqlUnseen::ActionMean);
  EXPECT_EQ(backoff->q_value(s, 0), 2.0);  // the mean of action 0's items
  EXPECT_EQ(backoff->q_value(s, 1), 7.0);  // neighbours still decide when there are any
  EXPECT_EQ(backoff->q_value(s, 2), 0.5);  // an empty memory has no mean: q0
  // It chooses by those values: action 1 (7) over 0 (2) over 2 (0.5); without action 1,
  // action 0, where the paper's rule ties 0 and 2.
  const std::vector<std::uint8_t> exec{1, 0, 1};
  PlanContext ctx = decision_at(query, exec);
  Rng rng(3);
  EXPECT_EQ(backoff->choose(ctx, rng), 0);
  // Training never uses the back-off (exploration keeps q0).
  trained.set_training(true, 0);
  EXPECT_EQ(trained.q_value(s, 0), 0.5);
  EXPECT_STREQ(nnql_unseen_name(NnqlUnseen::ActionMean), "action_mean");
}

// known_first: an action with neighbours of s beats every action without, however
// high the latter's action mean; only when no executable action has neighbours do the
// action means decide.
TEST(Nnql, KnownFirstPrefersActionsWithNeighbours) {
  NnqlPlanner trained = three_action_planner();
  const std::uint64_t query = 0x0123456789abcdefULL;
  trained.memory().action(0).insert(trained.state_of(~query), 10.0);  // far: mean 11
  trained.memory().action(0).insert(trained.state_of(~query ^ 0xff), 12.0);
  trained.memory().action(1).insert(trained.state_of(query ^ 1), 7.0);  // a neighbour
  const std::vector<std::uint8_t> all{1, 1, 1}, unseen_only{1, 0, 1};
  PlanContext ctx = decision_at(query, all);
  Rng rng(3);
  EXPECT_EQ(trained.test_copy(NnqlUnseen::ActionMean)->choose(ctx, rng), 0);  // 11 > 7
  const auto known = trained.test_copy(NnqlUnseen::KnownFirst);
  EXPECT_EQ(known->choose(ctx, rng), 1);
  bool seen = true;
  EXPECT_EQ(known->q_value(trained.state_of(query), 0, &seen), 11.0);  // still the mean
  EXPECT_FALSE(seen);
  EXPECT_EQ(known->q_value(trained.state_of(query), 1, &seen), 7.0);
  EXPECT_TRUE(seen);
  // Without action 1, the means decide: action 0 (11) over the empty action 2 (q0).
  ctx = decision_at(query, unseen_only);
  EXPECT_EQ(known->choose(ctx, rng), 0);
  // Order does not matter: a seen action listed last still wins.
  NnqlPlanner last = three_action_planner();
  last.memory().action(0).insert(last.state_of(~query), 10.0);
  last.memory().action(2).insert(last.state_of(query ^ 2), 1.0);
  ctx = decision_at(query, all);
  EXPECT_EQ(last.test_copy(NnqlUnseen::KnownFirst)->choose(ctx, rng), 2);
  EXPECT_STREQ(nnql_unseen_name(NnqlUnseen::KnownFirst), "known_first");
}

// nnql.target: with `td` each step's item holds r + gamma * max Q(s'); with
// `monte_carlo` the discounted return from that step to the episode's end, written when
// the episode ends. Three far-apart states, one executable action, rewards 1, 2, 4.
TEST(Nnql, MonteCarloTargetIsTheDiscountedReturn) {
  const auto train = [](NnqlTarget target) {
    NnqlDef def;
    def.rho = 2;
    def.gamma = 0.5;
    def.target = target;
    NnqlPlanner p("t", def, StateKind::Code, 2, nullptr);
    p.set_training(true, 1000000);  // epsilon ~ 0: greedy, and one action is executable
    const std::vector<std::uint8_t> only0{1, 0};
    const std::uint64_t codes[3] = {0, ~0ULL, 0x00000000ffffffffULL};
    const double rewards[3] = {1, 2, 4};
    Rng rng(1);
    p.begin_episode();
    for (int t = 0; t < 3; ++t) {
      PlanContext ctx = decision_at(codes[t], only0);
      EXPECT_EQ(p.choose(ctx, rng), 0);
      p.observe(0, rewards[t]);
      if (target == NnqlTarget::MonteCarlo) {
        EXPECT_EQ(p.memory().action(0).q.size(), 0u);  // nothing before the end
      }
    }
    p.end_episode();
    return p.memory().action(0).q;
  };
  // td: every s' is new (Q = q0 = 0), so the items hold the rewards.
  EXPECT_EQ(train(NnqlTarget::Td), (std::vector<double>{1, 2, 4}));
  // monte_carlo: G2 = 4, G1 = 2 + 0.5 * 4, G0 = 1 + 0.5 * 4.
  EXPECT_EQ(train(NnqlTarget::MonteCarlo), (std::vector<double>{3, 4, 4}));
  EXPECT_STREQ(nnql_target_name(NnqlTarget::Td), "td");
  EXPECT_STREQ(nnql_target_name(NnqlTarget::MonteCarlo), "monte_carlo");
  NnqlDef bad;
  bad.target = static_cast<NnqlTarget>(7);
  EXPECT_THROW(bad.validate(), InputError);
}

// n_step by hand (n = 2, gamma = 0.5, rewards 1, 2, 4, every s' new so max Q = 0): at the
// decision in s2, s0 gets 1 + 0.5 * 2 + 0.25 * 0 = 2; at the end s1 gets 2 + 0.5 * 4 = 4 and
// s2 gets 4 (no bootstrap).
TEST(Nnql, NStepTargetByHand) {
  NnqlDef def;
  def.rho = 2;
  def.gamma = 0.5;
  def.target = NnqlTarget::NStep;
  def.n_steps = 2;
  NnqlPlanner p("t", def, StateKind::Code, 2, nullptr);
  p.set_training(true, 1000000);
  const std::vector<std::uint8_t> only0{1, 0};
  const std::uint64_t codes[3] = {0, ~0ULL, 0x00000000ffffffffULL};
  const double rewards[3] = {1, 2, 4};
  const std::size_t items_before[3] = {0, 0, 1};  // s0's update waits for s2
  Rng rng(1);
  p.begin_episode();
  for (int t = 0; t < 3; ++t) {
    PlanContext ctx = decision_at(codes[t], only0);
    EXPECT_EQ(p.choose(ctx, rng), 0);
    EXPECT_EQ(p.memory().action(0).q.size(), items_before[t]) << "step " << t;
    p.observe(0, rewards[t]);
  }
  p.end_episode();
  EXPECT_EQ(p.memory().action(0).q, (std::vector<double>{2, 4, 4}));
  EXPECT_STREQ(nnql_target_name(NnqlTarget::NStep), "n_step");
  NnqlDef bad = def;
  bad.n_steps = 0;
  EXPECT_THROW(bad.validate(), InputError);
}

namespace {

// Trains on a random walk over codes a few bits apart (Hamming rho = 2: many neighbours,
// many repeats); returns the choices and leaves the planner trained.
std::vector<int> train_walk(NnqlPlanner& p, int episodes, int steps) {
  std::vector<int> choices;
  Rng rng(11);
  std::vector<std::uint8_t> exec{1, 1, 1, 1};
  for (int e = 0; e < episodes; ++e) {
    p.set_training(true, e);
    p.begin_episode();
    std::uint64_t code = 0xf0f0f0f0f0f0f0f0ULL;
    for (int t = 1; t <= steps; ++t) {
      PlanContext ctx;
      ctx.step = t;
      ctx.executable = &exec;
      ctx.executable_count = 4;
      ctx.code = code;
      const int a = p.choose(ctx, rng);
      choices.push_back(a);
      code ^= 1ULL << ((static_cast<std::uint64_t>(a) * 7 + rng.below(3)) % 12);  // 12 bits in play
      p.observe(a, static_cast<double>((code >> a) & 1));
    }
    p.end_episode();
  }
  return choices;
}

void expect_same_memory(const NnqlPlanner& a, const NnqlPlanner& b, const char* what) {
  ASSERT_EQ(a.memory().actions(), b.memory().actions());
  for (int k = 0; k < a.memory().actions(); ++k) {
    ASSERT_EQ(a.memory().action(k).size(), b.memory().action(k).size()) << what << " action " << k;
    EXPECT_EQ(a.memory().action(k).q, b.memory().action(k).q) << what << " action " << k;  // bit for bit
  }
}

}  // namespace

// n_step with n = 1 is td, and with n at least the episode's steps it is monte_carlo:
// the same choices and the same memory, bit for bit; other n differ from both.
TEST(Nnql, NStepEqualsTdAtOneAndMonteCarloPastTheEpisode) {
  const auto trained = [](NnqlTarget target, int n, std::vector<int>& choices) {
    NnqlDef def;
    def.rho = 2;
    def.target = target;
    def.n_steps = n;
    NnqlPlanner p("walk", def, StateKind::Code, 4, nullptr);
    choices = train_walk(p, 150, 30);
    return p;
  };
  std::vector<int> td, n1, mc, n30, n40, n5;
  const NnqlPlanner p_td = trained(NnqlTarget::Td, 1, td), p_n1 = trained(NnqlTarget::NStep, 1, n1);
  EXPECT_EQ(td, n1);
  expect_same_memory(p_td, p_n1, "n = 1");
  const NnqlPlanner p_mc = trained(NnqlTarget::MonteCarlo, 1, mc), p_n30 = trained(NnqlTarget::NStep, 30, n30),
                    p_n40 = trained(NnqlTarget::NStep, 40, n40);
  EXPECT_EQ(mc, n30);
  EXPECT_EQ(mc, n40);
  expect_same_memory(p_mc, p_n30, "n = 30");
  expect_same_memory(p_mc, p_n40, "n = 40");
  const NnqlPlanner p_n5 = trained(NnqlTarget::NStep, 5, n5);
  EXPECT_NE(n5, td);
  EXPECT_NE(n5, mc);
  EXPECT_GT(p_n5.memory().items(), 20u);
}

// The neighbour-list cache changes no byte of training: the same choices, the same
// memory and the same q values as asking the index every time. States are a random walk
// over codes a few bits apart (Hamming rho = 2: many neighbours, many repeats).
TEST(Nnql, TrainingWithTheNeighbourCacheEqualsWithout) {
  NnqlDef def;
  def.rho = 2;
  auto train = [&](bool cached, std::vector<int>& choices) {
    NnqlPlanner p("walk", def, StateKind::Code, 4, nullptr);
    NeighbourCacheDef cache;
    cache.enabled = cached;
    cache.rescan_after = 16;
    p.set_neighbour_cache(cache);
    choices = train_walk(p, 200, 30);
    if (cached) {
      EXPECT_GT(p.neighbour_cache().hits(), 1000);
      EXPECT_GT(p.neighbour_cache().bytes(), 0u);
    }
    p.set_training(false);  // a trained model keeps no training lists
    EXPECT_EQ(p.neighbour_cache().bytes(), 0u);
    return p;
  };
  std::vector<int> with, without;
  NnqlPlanner a = train(true, with);
  NnqlPlanner b = train(false, without);
  EXPECT_EQ(with, without);
  expect_same_memory(a, b, "cache");
  EXPECT_GT(a.memory().items(), 20u);
}

// explain(): per executable action, Q(s, a) and the neighbours of s in engine a, the
// values choose() weighs; asking it first changes nothing choose() returns.
TEST(Nnql, ExplainShowsQValuesAndNeighbourCounts) {
  NnqlPlanner trained = three_action_planner();
  const std::uint64_t query = 0x0123456789abcdefULL;
  trained.memory().action(0).insert(trained.state_of(query ^ 1), 2.0);  // two neighbours
  trained.memory().action(0).insert(trained.state_of(query ^ 2), 4.0);
  trained.memory().action(1).insert(trained.state_of(~query), 9.0);  // far: none
  const std::vector<std::uint8_t> exec{1, 1, 0};
  const PlanContext ctx = decision_at(query, exec);
  const auto planner = trained.test_copy();
  std::vector<ActionScore> scores;
  ASSERT_TRUE(planner->explain(ctx, scores));
  ASSERT_EQ(scores.size(), 2u);  // action 2 is not executable
  EXPECT_EQ(scores[0].action, 0);
  EXPECT_EQ(scores[0].value, 3.0);
  EXPECT_EQ(scores[0].support, 2);
  EXPECT_EQ(scores[1].action, 1);
  EXPECT_EQ(scores[1].value, 0.5);  // q0
  EXPECT_EQ(scores[1].support, 0);
  const NnqlState s = trained.state_of(query);
  EXPECT_EQ(planner->neighbour_count(s, 0), 2);
  Rng a(5), b(5);
  const auto plain = trained.test_copy();
  EXPECT_EQ(planner->choose(ctx, a), plain->choose(ctx, b));
  EXPECT_EQ(a.next_u64(), b.next_u64());
}
