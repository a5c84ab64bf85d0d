#include "learning/model.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/atomic_file.h"

using namespace amm;

namespace {

NnqlModel small_model(StateKind kind) {
  NnqlModel m;
  m.method = kind == StateKind::Rrf ? "lmd_rrt_axis_origin" : "lmd_code";
  m.ics = IcsMode::AxisOrigin;
  if (kind == StateKind::Rrf) {
    PlaceClasses pc;
    pc.engine = PlaceEngine::KMajority;
    for (std::uint64_t c = 0; c < 12; ++c) pc.codes.push_back(c * 0x9e3779b97f4a7c15ULL);
    m.recognizer = std::make_unique<KMeansPlaceRecognizer>(pc);
  }
  NnqlDef def;
  def.alpha = 0.25;
  m.planner = std::make_unique<NnqlPlanner>(m.method, def, kind, 3, m.recognizer.get());
  Rng rng(4);
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 20; ++i) {
      m.planner->memory().action(a).insert(m.planner->state_of(rng.next_u64()), rng.uniform(-1, 5));
    }
  }
  return m;
}

}  // namespace

TEST(Model, RoundTripIsByteIdentical) {
  for (StateKind kind : {StateKind::Rrf, StateKind::Code}) {
    const NnqlModel m = small_model(kind);
    const std::string bytes = serialize_model(m, 42);
    const NnqlModel back = deserialize_model(bytes, "mem", 42);
    EXPECT_EQ(back.method, m.method);
    EXPECT_EQ(back.planner->memory().items(), 60u);
    EXPECT_EQ(serialize_model(back, 42), bytes);
    // The same Q values come out.
    const NnqlState s = m.planner->state_of(123);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(back.planner->q_value(s, a), m.planner->q_value(s, a));
  }
}

TEST(Model, BadFilesGiveTheirOwnMessage) {
  const NnqlModel m = small_model(StateKind::Rrf);
  const std::string good = serialize_model(m, 42);
  auto message = [](const std::string& bytes, std::uint64_t hash = 42) {
    try {
      deserialize_model(bytes, "f.ammmodel", hash);
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("hello world, not a model").find("bad magic"), std::string::npos);
  EXPECT_NE(message("").find("bad magic"), std::string::npos);
  for (std::size_t cut : {std::size_t{9}, std::size_t{20}, good.size() / 2, good.size() - 1}) {
    const std::string msg = message(good.substr(0, cut));
    EXPECT_TRUE(msg.find("truncated") != std::string::npos || msg.find("checksum") != std::string::npos)
        << cut << ": " << msg;
    EXPECT_NE(msg.find("f.ammmodel"), std::string::npos);
  }
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_NE(message(flipped).find("checksum mismatch"), std::string::npos);
  std::string version = good;
  version[8] = 7;
  EXPECT_NE(message(version).find("format version 7"), std::string::npos);
  EXPECT_NE(message(good, 43).find("another scenario"), std::string::npos);
  EXPECT_EQ(message(good), "no error");
}

TEST(Model, SavedAtomicallyAndLoaded) {
  const auto dir = std::filesystem::temp_directory_path() / "amm_model_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "m.ammmodel").string();
  const NnqlModel m = small_model(StateKind::Code);
  save_model(path, m, 7);
  EXPECT_EQ(read_file(path), serialize_model(m, 7));
  EXPECT_EQ(load_model(path, 7).planner->memory().items(), 60u);
  EXPECT_THROW(load_model((dir / "missing").string(), 7), IoError);
  std::filesystem::remove_all(dir);
}
