// vpr/place_classes_io.cpp: the place-classes file, its round trip and each defect.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "tests/support/vpr_data.h"
#include "vpr/error.h"
#include "vpr/place_classes.h"

using namespace amm;
using namespace amm::test;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("amm_vpr_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string load_error(const std::string& bytes, const std::string& name) {
  const std::string path = temp_path(name);
  write_file_atomic(path, bytes);
  std::string msg;
  try {
    (void)load_place_classes(path);
    msg = "(no error)";
  } catch (const VprError& e) {
    msg = e.what();
  }
  std::filesystem::remove(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;  // names the file
  return msg;
}

// FNV-1a 64, as the format defines the checksum (independent re-implementation).
std::uint64_t fnv(const std::string& s, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(s[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

void reseal(std::string& s) {
  const std::uint64_t h = fnv(s, s.size() - 8);
  for (int b = 0; b < 8; ++b) s[s.size() - 8 + static_cast<std::size_t>(b)] = static_cast<char>((h >> (8 * b)) & 0xff);
}

}  // namespace

TEST(VprPersistence, RoundTripIsByteIdentical) {
  const Clustered data = make_clustered(12, 20, 31);
  for (const PlaceEngine engine : {PlaceEngine::KMajority, PlaceEngine::Faiss}) {
    const PlaceClasses pc = build(data.codes, engine, 12, 2);
    const std::string path = temp_path(std::string("roundtrip_") + place_engine_name(engine));
    save_place_classes(path, pc);
    const std::string bytes = read_file(path);
    EXPECT_EQ(bytes, serialize_place_classes(pc));
    const std::size_t payload = engine == PlaceEngine::KMajority ? 12 * 8 : 12 * 64 * 4;
    EXPECT_EQ(bytes.size(), 24 + payload + 8);
    EXPECT_EQ(bytes.substr(0, 8), std::string("AMMPLC\0\0", 8));
    const PlaceClasses back = load_place_classes(path);
    EXPECT_TRUE(back == pc);
    EXPECT_EQ(back.hash(), pc.hash());
    save_place_classes(path, back);
    EXPECT_EQ(read_file(path), bytes);
    std::filesystem::remove(path);
  }
}

TEST(VprPersistence, HashPinsContent) {
  const PlaceClasses a = binary_classes({1, 2, 3});
  EXPECT_EQ(a.hash(), binary_classes({1, 2, 3}).hash());
  EXPECT_NE(a.hash(), binary_classes({1, 3, 2}).hash());
  EXPECT_NE(a.hash(), binary_classes({1, 2}).hash());
  std::vector<float> c(64, 0.f);
  const std::uint64_t h0 = float_classes(c).hash();
  c[5] = 1e-30f;
  EXPECT_NE(float_classes(c).hash(), h0);
}

TEST(VprPersistence, EachDefectHasItsOwnMessage) {
  const std::string good = serialize_place_classes(binary_classes({11, 22, 33, 44}));
  ASSERT_EQ(good.size(), 24u + 32 + 8);
  for (const std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{20}, std::size_t{31},
                                std::size_t{40}, good.size() - 8, good.size() - 1}) {
    const std::string msg = load_error(good.substr(0, len), "trunc" + std::to_string(len));
    EXPECT_NE(msg.find("truncated"), std::string::npos) << len << ": " << msg;
  }
  std::string bad = good;
  bad[3] = 'X';
  EXPECT_NE(load_error(bad, "magic").find("bad magic"), std::string::npos);
  bad = good;
  bad[8] = 2;  // version 2, checksum resealed so only the version is wrong
  reseal(bad);
  const std::string ver = load_error(bad, "version");
  EXPECT_NE(ver.find("format version 2 is not supported"), std::string::npos) << ver;
  bad = good;
  bad[30] ^= 0x10;  // a payload byte
  const std::string sum = load_error(bad, "flip");
  EXPECT_NE(sum.find("checksum mismatch"), std::string::npos) << sum;
  bad = good;
  bad[12] = 7;
  reseal(bad);
  EXPECT_NE(load_error(bad, "engine").find("unknown engine 7"), std::string::npos);
  bad = good + "xyz";
  EXPECT_NE(load_error(bad, "trailing").find("3 unexpected bytes"), std::string::npos);
  // A float file with a NaN centre (resealed) is rejected by validation.
  std::string fl = serialize_place_classes(float_classes(std::vector<float>(64, 0.5f)));
  fl[24 + 3] = static_cast<char>(0x7f);
  fl[24 + 2] = static_cast<char>(0xc0);
  reseal(fl);
  EXPECT_NE(load_error(fl, "nan").find("not finite"), std::string::npos);
  // A missing file: the IoError of read_file(), naming the file.
  const std::string missing = temp_path("does_not_exist");
  try {
    (void)load_place_classes(missing);
    ADD_FAILURE();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
  }
}
