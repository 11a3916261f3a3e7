# Cross toolchain for the STM32F405 (Cortex-M4F, single-precision FPU) with Debian's
# gcc-arm-none-eabi and newlib-nano. Selected by the `stm32f405` preset.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")

# Compiler checks cannot link a hosted program without a linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(COMANIP_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
# No exceptions, no RTTI, no errno from math (lets sqrtf map to VSQRT), one section per function
# so --gc-sections keeps only what the image uses.
set(COMANIP_FW_FLAGS "-ffunction-sections -fdata-sections -fno-math-errno -fno-common")
set(CMAKE_C_FLAGS_INIT "${COMANIP_MCU_FLAGS} ${COMANIP_FW_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
    "${COMANIP_MCU_FLAGS} ${COMANIP_FW_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${COMANIP_MCU_FLAGS}")
# newlib-nano, and no system-call layer by default: each executable names its own (the board
# image none, so that malloc/printf/exit fail to link; a semihosted test runner on QEMU
# --specs=rdimon.specs). libnosys is left out on purpose: it would link every such call to a
# silent failure, and its _sbrk grows a heap without bound into the stack.
# -fno-lto: an image links the objects' regular code even when they also carry link-time IR (the
# board's libraries are built with -ffat-lto-objects, board/joint_ctrl_f405/CMakeLists.txt); only
# an image that asks for -flto at its link (the board's) is link-time optimised. The emulated
# images and the target tests so run the very code their objects were compiled to.
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs -Wl,--gc-sections -fno-lto")

# Control code runs at -O2 (at -Os Eigen's loops stay out of line: ~3.5x the instructions).
# Set as the cache entries themselves: CMake appends its own "-O3 -DNDEBUG" to a *_RELEASE_INIT,
# and the later -O3 would win.
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "C flags, Release")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "C++ flags, Release")

# Header-only, architecture-independent packages (Eigen) are found on the build machine.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE NEVER)
