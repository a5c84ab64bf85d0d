// Place-classes files: see the format in vpr/place_classes.h and docs/VPR.md.
#include <bit>
#include <cstring>
#include <string>

#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "vpr/place_classes.h"

namespace amm {

namespace {

constexpr char kMagic[8] = {'A', 'M', 'M', 'P', 'L', 'C', '\0', '\0'};
constexpr std::size_t kHeaderBytes = 24;  // magic, version, engine, K, dims
constexpr std::size_t kChecksumBytes = 8;

void put(std::string& s, std::uint64_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) s.push_back(static_cast<char>((v >> (8 * b)) & 0xffu));
}

std::uint64_t get(std::string_view s, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int b = 0; b < bytes; ++b) v |= std::uint64_t{static_cast<unsigned char>(s[at + static_cast<std::size_t>(b)])} << (8 * b);
  return v;
}

std::string hex(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x";
  for (int i = 15; i >= 0; --i) s.push_back(digits[(v >> (4 * i)) & 0xfu]);
  return s;
}

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw VprError("place classes file " + name + ": " + what);
}

}  // namespace

std::string serialize_place_classes(const PlaceClasses& classes) {
  validate_place_classes(classes);
  const std::size_t k = static_cast<std::size_t>(classes.size());
  std::string s(kMagic, sizeof(kMagic));
  put(s, kPlaceClassesFormatVersion, 4);
  put(s, static_cast<std::uint32_t>(classes.engine), 4);
  put(s, k, 4);
  put(s, PlaceClasses::kDims, 4);
  if (classes.engine == PlaceEngine::KMajority) {
    s.reserve(s.size() + k * 8 + kChecksumBytes);
    for (const std::uint64_t c : classes.codes) put(s, c, 8);
  } else {
    s.reserve(s.size() + classes.centres.size() * 4 + kChecksumBytes);
    for (const float f : classes.centres) put(s, std::bit_cast<std::uint32_t>(f), 4);
  }
  put(s, fnv1a64(s), 8);
  return s;
}

PlaceClasses deserialize_place_classes(std::string_view bytes, const std::string& name) {
  const std::size_t size = bytes.size();
  const std::string have = std::to_string(size) + " bytes";
  if (size >= sizeof(kMagic) && std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    fail(name, "not a place-classes file (bad magic; expected \"AMMPLC\\0\\0\")");
  if (size < kHeaderBytes + kChecksumBytes)
    fail(name, "truncated: " + have + ", shorter than the " + std::to_string(kHeaderBytes + kChecksumBytes) +
                   "-byte header and checksum");
  const auto version = static_cast<std::uint32_t>(get(bytes, 8, 4));
  if (version != kPlaceClassesFormatVersion)
    fail(name, "format version " + std::to_string(version) + " is not supported (this build reads version " +
                   std::to_string(kPlaceClassesFormatVersion) + ")");
  const auto engine = static_cast<std::uint32_t>(get(bytes, 12, 4));
  if (engine != static_cast<std::uint32_t>(PlaceEngine::KMajority) &&
      engine != static_cast<std::uint32_t>(PlaceEngine::Faiss))
    fail(name, "unknown engine " + std::to_string(engine) + " (expected 0 = kmajority or 1 = faiss)");
  const std::uint64_t k = get(bytes, 16, 4);
  const auto dims = static_cast<std::uint32_t>(get(bytes, 20, 4));
  if (dims != PlaceClasses::kDims)
    fail(name, "descriptor dimension " + std::to_string(dims) + " (expected 64)");
  if (k == 0 || k > 0x7fffffffu) fail(name, "bad class count " + std::to_string(k));
  const bool binary = engine == static_cast<std::uint32_t>(PlaceEngine::KMajority);
  const std::uint64_t payload = binary ? k * 8 : k * PlaceClasses::kDims * 4;
  const std::uint64_t expected = kHeaderBytes + payload + kChecksumBytes;
  if (size < expected)
    fail(name, "truncated: " + have + ", expected " + std::to_string(expected) + " for " + std::to_string(k) +
                   " classes");
  if (size > expected)
    fail(name, std::to_string(size - expected) + " unexpected bytes after the checksum (" + have + ", expected " +
                   std::to_string(expected) + ")");
  const std::uint64_t stored = get(bytes, size - kChecksumBytes, 8);
  const std::uint64_t computed = fnv1a64(bytes.substr(0, size - kChecksumBytes));
  if (stored != computed)
    fail(name, "checksum mismatch (stored " + hex(stored) + ", computed " + hex(computed) + "): the file is corrupt");

  PlaceClasses out;
  out.engine = static_cast<PlaceEngine>(engine);
  if (binary) {
    out.codes.resize(k);
    for (std::size_t i = 0; i < k; ++i) out.codes[i] = get(bytes, kHeaderBytes + 8 * i, 8);
  } else {
    out.centres.resize(k * PlaceClasses::kDims);
    for (std::size_t i = 0; i < out.centres.size(); ++i)
      out.centres[i] = std::bit_cast<float>(static_cast<std::uint32_t>(get(bytes, kHeaderBytes + 4 * i, 4)));
  }
  try {
    validate_place_classes(out);
  } catch (const VprError& e) {
    fail(name, e.what());
  }
  return out;
}

void save_place_classes(const std::string& path, const PlaceClasses& classes) {
  write_file_atomic(path, serialize_place_classes(classes));
}

PlaceClasses load_place_classes(const std::string& path) {
  return deserialize_place_classes(read_file(path), path);
}

}  // namespace amm
