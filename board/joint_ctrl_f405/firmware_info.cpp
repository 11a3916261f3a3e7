// The image's FirmwareInfo, in flash right after the vector table (section .firmware_info).
#include "firmware/app/firmware_info.hpp"

#include "comanip_build_id.h"  // generated in the build tree by build_id.cmake

namespace comanip::app {

[[gnu::used, gnu::section(".firmware_info")]] constinit const FirmwareInfo g_firmware_info = {
    kFirmwareInfoMagic, kFirmwareInfoLayout, COMANIP_VERSION, COMANIP_GIT_DESCRIBE, COMANIP_BUILD_TIME,
    "joint_ctrl_f405",
};

const FirmwareInfo& firmware_info() noexcept { return g_firmware_info; }

}  // namespace comanip::app
