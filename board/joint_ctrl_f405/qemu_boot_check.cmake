# Boots the real board image under QEMU 7.2's netduinoplus2 and checks what README.md says it
# does there (cmake -P; the `comanip_joint_ctrl_f405_qemu_boot` target runs it):
#   cmake -DQEMU=qemu-system-arm -DELF=<image.elf> -P qemu_boot_check.cmake
# QEMU models USART1 but no RCC: the banner comes out, then the clock tree's bounded HSE wait
# times out, the fault is latched and safe_stop() waits (QEMU has no IWDG to end it: `timeout`
# does, exit status 124).
cmake_minimum_required(VERSION 3.25)
foreach(var QEMU ELF)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "qemu_boot_check.cmake: ${var} is not set")
  endif()
endforeach()
execute_process(
  COMMAND timeout 5 ${QEMU} -M netduinoplus2 -nographic -monitor none -kernel ${ELF}
          -semihosting-config enable=on,target=native
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 30)
message(STATUS "QEMU netduinoplus2, exit ${rc}, USART1:\n${out}")
set(failed "")
if(NOT out MATCHES "comanip joint_ctrl_f405 [0-9]+\\.[0-9]+\\.[0-9]+ [^ ]+ built ")
  string(APPEND failed "\n  no banner with version and build id")
endif()
if(NOT out MATCHES "bring-up failed: clock tree: HSE ready timeout \\(fault 9 latched, safe state\\)")
  string(APPEND failed "\n  the clock tree's HSE timeout was not reported")
endif()
if(NOT rc EQUAL 124)
  string(APPEND failed "\n  expected to wait in safe_stop() until `timeout` (124), got ${rc} ${err}")
endif()
if(failed)
  message(FATAL_ERROR "the board image under QEMU:${failed}")
endif()
