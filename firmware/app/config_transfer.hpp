#pragma once
// The configuration transfer (docs/can-protocol.md, "Configuration load"): the host sends the
// law's configuration blob (firmware/can/config_blob.hpp, 692 bytes) in 6-byte chunks, in order,
// between a begin that announces its CRC-32 and a commit. This holds the transfer's state and
// bytes and checks the chunks and the commit's CRC; what the blob then decodes to, and whether it
// is taken, is the node's (CanNode::commit_config). No heap: the bytes are a member.
#include <array>
#include <cstdint>

#include "firmware/can/can_messages.hpp"
#include "firmware/can/can_transfer.hpp"
#include "firmware/can/config_blob.hpp"

namespace comanip::app {

class ConfigTransfer {
 public:
  static constexpr std::uint16_t kChunks =
      static_cast<std::uint16_t>((can::kConfigBlobLength + can::kConfigChunkBytes - 1) / can::kConfigChunkBytes);

  bool open() const noexcept { return open_; }
  std::uint16_t next_chunk() const noexcept { return next_; }
  const std::uint8_t* blob() const noexcept { return blob_.data(); }
  std::size_t blob_size() const noexcept { return blob_.size(); }

  // A begin, also while a transfer is open: it restarts, from chunk 0 and zeroed bytes.
  void begin(std::uint32_t crc, std::uint32_t now_ms) noexcept {
    open_ = true;
    crc_ = crc;
    next_ = 0;
    last_ms_ = now_ms;
    blob_.fill(0);
  }
  void touch(std::uint32_t now_ms) noexcept { last_ms_ = now_ms; }
  void close() noexcept { open_ = false; }
  // A transfer idle `timeout_ms` is aborted.
  void expire(std::uint32_t now_ms, std::uint32_t timeout_ms) noexcept {
    if (open_ && now_ms - last_ms_ >= timeout_ms) open_ = false;
  }

  // One chunk of an open transfer: kOk (stored; the next one expected), kSequence (not the one
  // expected: the host resends from next_chunk()), kMalformed (past the end, or non-zero padding
  // in the last chunk).
  can::Reason store(const can::ConfigData& d) noexcept {
    if (d.chunk >= kChunks) return can::Reason::kMalformed;  // past the end
    if (d.chunk != next_) return can::Reason::kSequence;
    if (!can::store_config_chunk(d, blob_.data(), blob_.size())) return can::Reason::kMalformed;
    ++next_;
    return can::Reason::kOk;
  }

  // The commit's checks of the bytes: every chunk received (kSequence: next_chunk() says which is
  // missing), then their CRC-32 (into crc_computed) equal to begin's and to the commit's, and the
  // commit's length that of the blob (kCrc). kOk: the bytes are the blob the host sent.
  can::Reason complete(const can::ConfigControl& c, std::uint32_t& crc_computed) const noexcept {
    crc_computed = 0;
    if (next_ < kChunks) return can::Reason::kSequence;
    crc_computed = can::crc32(blob_.data(), blob_.size());
    if (crc_computed != crc_ || c.crc != crc_ || c.length != can::kConfigBlobLength) return can::Reason::kCrc;
    return can::Reason::kOk;
  }

 private:
  bool open_ = false;
  std::uint32_t crc_ = 0;       // begin's CRC-32 of the whole blob
  std::uint16_t next_ = 0;      // the chunk expected next
  std::uint32_t last_ms_ = 0;   // the last frame of the transfer
  std::array<std::uint8_t, can::kConfigBlobLength> blob_{};  // the transfer's bytes (692: no heap)
};

}  // namespace comanip::app
