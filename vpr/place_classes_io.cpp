// Place-classes files: see the format in vpr/place_classes.h and docs/VPR.md.
#include <bit>
#include <string>

#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/text.h"
#include "vpr/place_classes.h"

namespace amm {

namespace {

// The envelope of core/binary_io.h.
constexpr std::string_view kMagic{"AMMPLC\0\0", 8};
constexpr std::size_t kHeaderBytes = kEnvelopeHeaderBytes + 12;  // magic, version; engine, K, dims
constexpr std::size_t kChecksumBytes = kEnvelopeChecksumBytes;

std::string hex0x(std::uint64_t v) { return "0x" + hex(v); }

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw VprError("place classes file " + name + ": " + what);
}

}  // namespace

std::string serialize_place_classes(const PlaceClasses& classes) {
  validate_place_classes(classes);
  const std::size_t k = static_cast<std::size_t>(classes.size());
  ByteWriter w = begin_envelope(kMagic, kPlaceClassesFormatVersion);
  w.u32(static_cast<std::uint32_t>(classes.engine));
  w.u32(static_cast<std::uint32_t>(k));
  w.u32(PlaceClasses::kDims);
  if (classes.engine == PlaceEngine::KMajority) {
    w.data().reserve(w.data().size() + k * 8 + kChecksumBytes);
    for (const std::uint64_t c : classes.codes) w.u64(c);
  } else {
    w.data().reserve(w.data().size() + classes.centres.size() * 4 + kChecksumBytes);
    for (const float f : classes.centres) w.u32(std::bit_cast<std::uint32_t>(f));
  }
  return seal_envelope(w);
}

PlaceClasses deserialize_place_classes(std::string_view bytes, const std::string& name) {
  const std::size_t size = bytes.size();
  const std::string have = std::to_string(size) + " bytes";
  if (size >= kMagic.size() && !envelope_magic_ok(bytes, kMagic))
    fail(name, "not a place-classes file (bad magic; expected \"AMMPLC\\0\\0\")");
  if (size < kHeaderBytes + kChecksumBytes)
    fail(name, "truncated: " + have + ", shorter than the " + std::to_string(kHeaderBytes + kChecksumBytes) +
                   "-byte header and checksum");
  const std::uint32_t version = envelope_version(bytes);
  if (version != kPlaceClassesFormatVersion)
    fail(name, "format version " + std::to_string(version) + " is not supported (this build reads version " +
                   std::to_string(kPlaceClassesFormatVersion) + ")");
  const auto engine = static_cast<std::uint32_t>(load_le(bytes, 12, 4));
  if (engine != static_cast<std::uint32_t>(PlaceEngine::KMajority) &&
      engine != static_cast<std::uint32_t>(PlaceEngine::Faiss))
    fail(name, "unknown engine " + std::to_string(engine) + " (expected 0 = kmajority or 1 = faiss)");
  const std::uint64_t k = load_le(bytes, 16, 4);
  const auto dims = static_cast<std::uint32_t>(load_le(bytes, 20, 4));
  if (dims != PlaceClasses::kDims) fail(name, "descriptor dimension " + std::to_string(dims) + " (expected 64)");
  if (k == 0 || k > 0x7fffffffu) fail(name, "bad class count " + std::to_string(k));
  const bool binary = engine == static_cast<std::uint32_t>(PlaceEngine::KMajority);
  const std::uint64_t payload = binary ? k * 8 : k * PlaceClasses::kDims * 4;
  const std::uint64_t expected = kHeaderBytes + payload + kChecksumBytes;
  if (size < expected)
    fail(name,
         "truncated: " + have + ", expected " + std::to_string(expected) + " for " + std::to_string(k) + " classes");
  if (size > expected)
    fail(name, std::to_string(size - expected) + " unexpected bytes after the checksum (" + have + ", expected " +
                   std::to_string(expected) + ")");
  const std::uint64_t stored = envelope_stored_checksum(bytes);
  const std::uint64_t computed = envelope_computed_checksum(bytes);
  if (stored != computed)
    fail(name,
         "checksum mismatch (stored " + hex0x(stored) + ", computed " + hex0x(computed) + "): the file is corrupt");

  PlaceClasses out;
  out.engine = static_cast<PlaceEngine>(engine);
  if (binary) {
    out.codes.resize(k);
    for (std::size_t i = 0; i < k; ++i) out.codes[i] = load_le(bytes, kHeaderBytes + 8 * i, 8);
  } else {
    out.centres.resize(k * PlaceClasses::kDims);
    for (std::size_t i = 0; i < out.centres.size(); ++i)
      out.centres[i] = std::bit_cast<float>(static_cast<std::uint32_t>(load_le(bytes, kHeaderBytes + 4 * i, 4)));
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

PlaceClasses load_place_classes(const std::string& path) { return deserialize_place_classes(read_file(path), path); }

}  // namespace amm
