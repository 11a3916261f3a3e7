#pragma once
// Small rules of the protocol that both ends must apply alike (docs/can-protocol.md): lost
// telemetry samples from the sequence counter, the configuration blob cut into 6-byte chunks, and
// the build id from the source's git commit.
#include <cstddef>
#include <cstdint>

#include "firmware/can/can_messages.hpp"

namespace comanip::can {

// Samples lost between two received sequence numbers (mod 256): 0 when `seq` follows `previous`.
// Ambiguous from 128 lost on: a receiver then uses its receive times as well (see the docs).
constexpr std::uint8_t samples_lost(std::uint8_t previous, std::uint8_t seq) {
  return static_cast<std::uint8_t>(seq - previous - 1u);
}

// Chunks of a blob of `length` bytes (the last one zero-padded).
constexpr std::size_t config_chunk_count(std::size_t length) {
  return (length + kConfigChunkBytes - 1) / kConfigChunkBytes;
}
// Chunk `chunk` of `blob` (length bytes); chunk < config_chunk_count(length).
constexpr ConfigData config_chunk(const std::uint8_t* blob, std::size_t length, std::uint16_t chunk) {
  ConfigData d{};
  d.chunk = chunk;
  const std::size_t at = static_cast<std::size_t>(chunk) * kConfigChunkBytes;
  for (std::size_t i = 0; i < kConfigChunkBytes && at + i < length; ++i) d.bytes[i] = blob[at + i];
  return d;
}
// Copies a received chunk into `blob` (capacity `length`): false (nothing copied) for a chunk past
// the end or whose padding is not zero.
constexpr bool store_config_chunk(const ConfigData& d, std::uint8_t* blob, std::size_t length) {
  const std::size_t at = static_cast<std::size_t>(d.chunk) * kConfigChunkBytes;
  if (at >= length) return false;
  for (std::size_t i = 0; i < kConfigChunkBytes; ++i) {
    if (at + i >= length && d.bytes[i] != 0) return false;
  }
  for (std::size_t i = 0; i < kConfigChunkBytes && at + i < length; ++i) blob[at + i] = d.bytes[i];
  return true;
}

// Version::build_id: the first 8 hex digits of a git commit id ("6f91f1b0…" → 0x6F91F1B0); 0 if
// the text does not start with 8 hex digits (e.g. "unknown").
constexpr std::uint32_t build_id_from_hex(const char* hex) {
  std::uint32_t id = 0;
  for (int i = 0; i < 8; ++i) {
    const char c = hex[i];
    std::uint32_t v = 0;
    if (c >= '0' && c <= '9') {
      v = static_cast<std::uint32_t>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      v = static_cast<std::uint32_t>(c - 'a' + 10);
    } else if (c >= 'A' && c <= 'F') {
      v = static_cast<std::uint32_t>(c - 'A' + 10);
    } else {
      return 0;  // also the terminating NUL of a short text
    }
    id = (id << 4) | v;
  }
  return id;
}

}  // namespace comanip::can
