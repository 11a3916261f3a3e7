#pragma once
// The configuration blob (docs/can-protocol.md, "Configuration load"): the law's LawConfig as the
// bytes ConfigData carries, in the order of law::walk_config_fields (firmware/law/
// law_config_fields.hpp). Header-only, no heap, constant time in the blob's length: the board
// decodes it, the tool encodes it.
//
//   offset  bytes  field
//   0       4      magic 43 43 46 47 ("CCFG")
//   4       2      layout version u16 (kConfigLayoutVersion)
//   6       2      field count u16 (the walk's fields of role kLoaded)
//   8       4      field-list CRC-32 u32 (config_layout_crc(): names, units and types of those fields)
//   12      …      every field of role kLoaded in the walk's order: f32 as its binary32 bit pattern,
//                  u16, u8; all little-endian, unaligned, no padding
//
// The sensors' biases (role kTare) are not carried: the board keeps its tare's. A tool and a board
// built with different LawConfig layouts refuse each other's blobs (count or CRC), and BoardInfo
// announces config_blob_length() so the tool can tell before sending.
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "firmware/can/can_frame.hpp"
#include "firmware/can/can_messages.hpp"
#include "firmware/law/law_config_fields.hpp"

namespace comanip::can {

inline constexpr std::uint8_t kConfigBlobMagic[4] = {'C', 'C', 'F', 'G'};
inline constexpr std::uint16_t kConfigLayoutVersion = 1;
inline constexpr std::size_t kConfigBlobHeaderBytes = 12;
inline constexpr std::uint16_t kNoField = 0xFFFF;

// The field-list CRC-32: over every loaded field's dotted name, NUL, unit, NUL and type code
// (law::FieldType), in the walk's order. A renamed, added, removed, retyped or reordered field
// changes it.
constexpr std::uint32_t config_layout_crc() {
  std::uint32_t crc = 0;
  law::walk_config_fields([&](const law::ConfigField& f, auto access) {
    if (f.role != law::FieldRole::kLoaded) return;
    char name[96]{};
    const std::size_t n = law::format_field_name(f, name);
    std::uint8_t bytes[96 + 32 + 3]{};
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) bytes[k++] = static_cast<std::uint8_t>(name[i]);
    bytes[k++] = 0;
    for (const char* u = f.unit; *u != '\0' && k < 96 + 32; ++u) bytes[k++] = static_cast<std::uint8_t>(*u);
    bytes[k++] = 0;
    bytes[k++] = static_cast<std::uint8_t>(law::field_type_of<law::config_field_t<decltype(access)>>());
    crc = crc32_update(crc, bytes, k);
  });
  return crc;
}

constexpr std::uint16_t config_field_count() { return static_cast<std::uint16_t>(law::config_field_counts().loaded); }
constexpr std::size_t config_blob_length() { return kConfigBlobHeaderBytes + law::config_field_counts().loaded_bytes; }

inline constexpr std::size_t kConfigBlobLength = config_blob_length();
inline constexpr std::uint32_t kConfigLayoutCrc = config_layout_crc();
static_assert(kConfigBlobLength <= 0xFFFFu, "ConfigControl carries the length in 16 bits");

enum class BlobError : std::uint8_t {
  kOk = 0,
  kWrongLength,         // not config_blob_length() bytes
  kBadMagic,            // not a configuration blob
  kWrongLayoutVersion,  // another version of the encoding
  kWrongFieldCount,     // built with another LawConfig
  kWrongLayoutCrc,      // the same count, but other fields (names, units, types or order)
  kNotFinite,           // a float field is NaN or Inf (BlobDecode::field names it)
};

constexpr const char* describe(BlobError e) {
  switch (e) {
    case BlobError::kOk: return "ok";
    case BlobError::kWrongLength: return "wrong length";
    case BlobError::kBadMagic: return "not a configuration blob (bad magic)";
    case BlobError::kWrongLayoutVersion: return "another layout version";
    case BlobError::kWrongFieldCount: return "another field count (built with another LawConfig)";
    case BlobError::kWrongLayoutCrc: return "another field list (its CRC differs: built with another LawConfig)";
    case BlobError::kNotFinite: return "a field is not a finite number";
  }
  return "unknown";
}

// The reply's reason for a blob the board cannot decode.
constexpr Reason reason_of(BlobError e) {
  switch (e) {
    case BlobError::kOk: return Reason::kOk;
    case BlobError::kWrongLength: return Reason::kOutOfRange;
    case BlobError::kBadMagic: return Reason::kMalformed;
    case BlobError::kWrongLayoutVersion:
    case BlobError::kWrongFieldCount:
    case BlobError::kWrongLayoutCrc: return Reason::kInconsistent;
    case BlobError::kNotFinite: return Reason::kNotFinite;
  }
  return Reason::kMalformed;
}

struct BlobDecode {
  BlobError error = BlobError::kOk;
  std::uint16_t field = kNoField;  // kNotFinite: the loaded field's index in the walk (0-based)
  explicit operator bool() const { return error != BlobError::kOk; }
};

namespace blob_detail {
constexpr void put_le(std::uint8_t* p, std::uint32_t v, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8u * i));
}
constexpr std::uint32_t get_le(const std::uint8_t* p, std::size_t bytes) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8u * i);
  return v;
}
template <class T>
constexpr std::uint32_t bits_of(T v) {
  if constexpr (std::is_same_v<T, float>) {
    return std::bit_cast<std::uint32_t>(v);
  } else {
    return static_cast<std::uint32_t>(v);
  }
}
template <class T>
constexpr T value_of(std::uint32_t bits) {
  if constexpr (std::is_same_v<T, float>) {
    return std::bit_cast<float>(bits);
  } else {
    return static_cast<T>(bits);
  }
}
}  // namespace blob_detail

// Writes the blob of `c` (its tare biases left out) into `out`: config_blob_length() bytes, or 0
// (nothing written) if `capacity` is smaller.
inline std::size_t encode_config_blob(const law::RcmConfig& c, std::uint8_t* out, std::size_t capacity) {
  if (capacity < kConfigBlobLength) return 0;
  for (std::size_t i = 0; i < 4; ++i) out[i] = kConfigBlobMagic[i];
  blob_detail::put_le(out + 4, kConfigLayoutVersion, 2);
  blob_detail::put_le(out + 6, config_field_count(), 2);
  blob_detail::put_le(out + 8, kConfigLayoutCrc, 4);
  std::size_t at = kConfigBlobHeaderBytes;
  law::for_each_config_field(c, [&](const law::ConfigField& f, const auto& v) {
    using T = std::remove_cvref_t<decltype(v)>;
    if (f.role != law::FieldRole::kLoaded) return;
    blob_detail::put_le(out + at, blob_detail::bits_of(v), sizeof(T));
    at += sizeof(T);
  });
  return at;
}

// Checks the header, then writes the fields into `out` (its tare biases untouched), refusing the
// first float that is not finite. On an error `out` may be partly written: decode into a scratch
// copy (one pass: the board's flash is tight, docs/can-protocol.md).
inline BlobDecode decode_config_blob(const std::uint8_t* bytes, std::size_t length, law::RcmConfig& out) {
  if (length != kConfigBlobLength) return {BlobError::kWrongLength, kNoField};
  for (std::size_t i = 0; i < 4; ++i)
    if (bytes[i] != kConfigBlobMagic[i]) return {BlobError::kBadMagic, kNoField};
  if (blob_detail::get_le(bytes + 4, 2) != kConfigLayoutVersion) return {BlobError::kWrongLayoutVersion, kNoField};
  if (blob_detail::get_le(bytes + 6, 2) != config_field_count()) return {BlobError::kWrongFieldCount, kNoField};
  if (blob_detail::get_le(bytes + 8, 4) != kConfigLayoutCrc) return {BlobError::kWrongLayoutCrc, kNoField};
  BlobDecode result{};
  std::size_t at = kConfigBlobHeaderBytes;
  std::uint16_t index = 0;
  law::for_each_config_field(out, [&](const law::ConfigField& f, auto& v) {
    using T = std::remove_cvref_t<decltype(v)>;
    if (f.role != law::FieldRole::kLoaded || result) return;
    const T x = blob_detail::value_of<T>(blob_detail::get_le(bytes + at, sizeof(T)));
    if constexpr (std::is_same_v<T, float>) {
      if (!std::isfinite(x)) result = {BlobError::kNotFinite, index};
    }
    v = x;
    at += sizeof(T);
    ++index;
  });
  return result;
}

}  // namespace comanip::can
