# The virtual STM32F405 (docs/virtual-board.md): register-level models of the chip's peripherals
# and of the Cortex-M4 core, written from RM0090 and the ARMv7-M ARM, that the drivers' register
# facade and the board's core-register facade reach on the host.
add_library(comanip_virtual_f405 STATIC
  rcc_model.cpp
  pwr_model.cpp
  flash_model.cpp
  gpio_model.cpp
  iwdg_model.cpp
  core_model.cpp
  tim_model.cpp
  adc_model.cpp
  dma_model.cpp
  exti_model.cpp
  bxcan_model.cpp
  virtual_f405.cpp
  # The host backend of board/stm32f405/cortex_m4.hpp: the board layer builds only for the target,
  # so its host half is compiled with the virtual MCU it attaches to.
  ${PROJECT_SOURCE_DIR}/board/stm32f405/cortex_m4_host.cpp
)
comanip_warnings(comanip_virtual_f405)
# The core-register facade's host backend (board/stm32f405/cortex_m4.hpp): whatever links the
# virtual MCU compiles the board's code against it.
target_compile_definitions(comanip_virtual_f405 PUBLIC COMANIP_CORE_BACKEND_HOST)
