// Little-endian binary encoding and the envelope of amm's binary files.
//
// Promise: ByteWriter appends fixed-width little-endian integers and IEEE doubles;
// ByteReader reads them back and throws FormatError("...truncated...") instead of
// reading past the end, so a damaged file can never crash a loader; load_le() reads one
// integer at an offset the caller has checked. fnv1a64() is the checksum of the
// envelope that model files (learning/model.h) and place-classes files
// (vpr/place_classes.h) share:
//   8-byte magic | u32 version | body | u64 FNV-1a 64 of every byte before it.
// Each reader checks the envelope's parts in its own order, with its own messages.
#pragma once

#include <bit>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"

namespace amm {

// Bytes that do not decode. A file's reader adds the file's name and throws its own
// input error (learning/model.h); bytes between ranks that do not decode are our failure.
struct FormatError : Error {
  using Error::Error;
};

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL);

// The little-endian integer of `n` bytes (1..8) at `at`; the caller checks the bounds.
inline std::uint64_t load_le(std::string_view s, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)])) << (8 * i);
  return v;
}

class ByteWriter {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) { put(v, 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void i32(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4); }
  void f64(double v) { put(std::bit_cast<std::uint64_t>(v), 8); }
  void bytes(std::string_view b) { out_.append(b); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s);
  }
  std::string& data() { return out_; }

 private:
  void put(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  std::string out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::uint64_t u64() { return get(8); }
  std::int32_t i32() { return static_cast<std::int32_t>(static_cast<std::uint32_t>(get(4))); }
  double f64() { return std::bit_cast<double>(get(8)); }
  std::string_view bytes(std::size_t n) {
    need(n);
    const std::string_view v = in_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  std::string str(std::size_t max_len = 1 << 20) {
    const std::uint32_t n = u32();
    if (n > max_len) throw FormatError("a string of " + std::to_string(n) + " bytes is longer than allowed");
    return std::string(bytes(n));
  }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }

 private:
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n)
      throw FormatError("truncated (needed " + std::to_string(n) + " more bytes at offset " + std::to_string(pos_) +
                        ")");
  }
  std::uint64_t get(int n) {
    need(static_cast<std::size_t>(n));
    const std::uint64_t v = load_le(in_, pos_, n);
    pos_ += static_cast<std::size_t>(n);
    return v;
  }
  std::string_view in_;
  std::size_t pos_ = 0;
};

// ---- The file envelope ----------------------------------------------------------------
inline constexpr std::size_t kEnvelopeMagicBytes = 8;
inline constexpr std::size_t kEnvelopeHeaderBytes = kEnvelopeMagicBytes + 4;  // magic, version
inline constexpr std::size_t kEnvelopeChecksumBytes = 8;

// A writer that holds the envelope's header (`magic` is 8 bytes); the body follows.
ByteWriter begin_envelope(std::string_view magic, std::uint32_t version);
// Appends the checksum and returns the file's bytes.
std::string seal_envelope(ByteWriter& w);
// Whether `bytes` starts with `magic`.
bool envelope_magic_ok(std::string_view bytes, std::string_view magic);
// The version field; bytes.size() >= kEnvelopeHeaderBytes.
std::uint32_t envelope_version(std::string_view bytes);
// The stored and the computed checksum; bytes.size() >= kEnvelopeChecksumBytes.
std::uint64_t envelope_stored_checksum(std::string_view bytes);
std::uint64_t envelope_computed_checksum(std::string_view bytes);

}  // namespace amm
