#include "core/binary_io.h"

#include <utility>

namespace amm {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

ByteWriter begin_envelope(std::string_view magic, std::uint32_t version) {
  ByteWriter w;
  w.bytes(magic.substr(0, kEnvelopeMagicBytes));
  w.u32(version);
  return w;
}

std::string seal_envelope(ByteWriter& w) {
  w.u64(fnv1a64(w.data()));
  return std::move(w.data());
}

bool envelope_magic_ok(std::string_view bytes, std::string_view magic) {
  return bytes.size() >= magic.size() && bytes.substr(0, magic.size()) == magic;
}

std::uint32_t envelope_version(std::string_view bytes) {
  return static_cast<std::uint32_t>(load_le(bytes, kEnvelopeMagicBytes, 4));
}

std::uint64_t envelope_stored_checksum(std::string_view bytes) {
  return load_le(bytes, bytes.size() - kEnvelopeChecksumBytes, 8);
}

std::uint64_t envelope_computed_checksum(std::string_view bytes) {
  return fnv1a64(bytes.substr(0, bytes.size() - kEnvelopeChecksumBytes));
}

}  // namespace amm
