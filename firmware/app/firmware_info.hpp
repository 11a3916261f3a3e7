#pragma once
// The firmware's identity, readable by the application (the CAN `status` reply to come) and by a
// tool from the image itself: the board places one FirmwareInfo in flash right after the vector
// table (linker/stm32f405xg_sections.ld, section .firmware_info: offset 0x188 of the image), with
// the version and the git state CMake passed in at build time.
#include <cstdint>

namespace comanip::app {

struct FirmwareInfo {
  std::uint32_t magic;         // kFirmwareInfoMagic
  std::uint32_t layout;        // kFirmwareInfoLayout: this struct's revision
  char version[16];            // project version, "0.1.0"
  char git[32];                // `git describe --always --dirty` of the tree built
  char build_time[24];         // UTC, ISO 8601, when that git state was first built
  char board[24];              // board folder name
};
inline constexpr std::uint32_t kFirmwareInfoMagic = 0x504E4D43u;  // "CMNP" in memory order
inline constexpr std::uint32_t kFirmwareInfoLayout = 1u;
static_assert(sizeof(FirmwareInfo) == 104);

// The image's record (defined by the board, or by the simulator).
const FirmwareInfo& firmware_info() noexcept;

}  // namespace comanip::app
