# Tests on the emulated Cortex-M4F (QEMU 7.2 netduinoplus2), ctest label `target`. This file is
# read by both trees:
#   - the cross tree (stm32f405 preset, from board/CMakeLists.txt) builds one image per unit-test
#     source below: the unmodified test source, the minitest runner in place of GoogleTest, the
#     board's startup and the firmware library;
#   - the host tree (from tests/CMakeLists.txt) builds the host side of the comparison and
#     registers the tests, which run the cross tree's images in QEMU (cmake/qemu_run.sh). The
#     images are looked for in COMANIP_TARGET_BUILD_DIR; a missing image or a missing
#     qemu-system-arm fails the test (it does not skip): build both presets first
#     (scripts/build.sh does).

# The unit tests that also run on the target (tests/unit/<dir>/<name>.cpp). Not in the list yet:
# passivity/ (the check itself runs on the target in comanip_qemu_passivity_bench). The law test
# that uses the simulator's device models is tests/sim/comanip_law_test.cpp, host only.
set(COMANIP_TARGET_UNIT_TESTS
  math/fixed_point_test
  math/sincos_test
  arm/kinematics_test
  arm/step_forms_test
  arm/dynamics_test
  arm/float_build_test
  sensing/ft_sensor_test
  sensing/transport_test
  sensing/folded_sensor_test
  control/low_pass_test
  control/joint_channel_test
  control/motor_model_test
  control/organ_force_ceiling_test
  encoders/joint_encoder_test
  law/law_params_test
  law/beta_ramp_test
)
# Main stack of the test images: the arm tests run Eigen in double (JacobiSVD, LLT) on the stack.
set(COMANIP_TARGET_TEST_STACK 32768)

if(CMAKE_CROSSCOMPILING)
  # ---- cross tree: the images ----
  add_library(comanip_minitest STATIC minitest.cpp minitest_main.cpp)
  target_include_directories(comanip_minitest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR})
  target_link_libraries(comanip_minitest PUBLIC comanip_qemu_support comanip_firmware)
  comanip_warnings(comanip_minitest)
  set(images "")
  foreach(test IN LISTS COMANIP_TARGET_UNIT_TESTS)
    get_filename_component(stem ${test} NAME)
    set(name comanip_target_${stem})
    # The test source, compiled as is for the target (minitest's <gtest/gtest.h> comes first).
    add_library(${name}_source OBJECT ${PROJECT_SOURCE_DIR}/tests/unit/${test}.cpp)
    target_link_libraries(${name}_source PRIVATE comanip_minitest)
    comanip_warnings(${name}_source)
    # Its heap calls renamed to minitest's traps (a call fails the image): Eigen's dynamic-size
    # paths, never taken with fixed sizes but referenced by test-only code (a 6x6 double
    # inverse), would otherwise pull newlib's malloc into a link that refuses a heap.
    set(object ${CMAKE_CURRENT_BINARY_DIR}/${name}_no_heap.obj)
    add_custom_command(OUTPUT ${object}
      COMMAND ${CMAKE_OBJCOPY}
              --redefine-sym malloc=comanip_target_malloc --redefine-sym calloc=comanip_target_calloc
              --redefine-sym realloc=comanip_target_realloc --redefine-sym free=comanip_target_free
              $<TARGET_OBJECTS:${name}_source> ${object}
      DEPENDS $<TARGET_OBJECTS:${name}_source>
      COMMENT "${name}: heap calls to minitest's traps"
      VERBATIM)
    comanip_qemu_image(${name}
      SOURCES ${object}
      LIBS comanip_minitest
      STACK ${COMANIP_TARGET_TEST_STACK}
      FAULT_LATCH semihosted)
    # minitest's main() lives in a library: keep it from being dropped.
    target_link_options(${name} PRIVATE -Wl,--undefined=main)
    list(APPEND images ${name})
  endforeach()
  add_custom_target(comanip_target_tests DEPENDS ${images})
  return()
endif()

# ---- host tree: the comparison program and the tests ----
option(COMANIP_TARGET_TESTS
       "Register the tests on the emulated Cortex-M4F (label target: qemu-system-arm and the stm32f405 build)"
       ON)
if(NOT COMANIP_TARGET_TESTS)
  return()
endif()
set(COMANIP_TARGET_BUILD_DIR "${PROJECT_SOURCE_DIR}/build/stm32f405" CACHE PATH
    "Build tree of the stm32f405 preset, whose QEMU images the target tests run")
set(qemu_run ${PROJECT_SOURCE_DIR}/cmake/qemu_run.sh)
set(board_images ${COMANIP_TARGET_BUILD_DIR}/board/qemu_netduinoplus2)
set(test_images ${COMANIP_TARGET_BUILD_DIR}/tests/target)

# The host build of the law on the emulated board's input sequence, compared with the image's
# USART1 output.
add_executable(comanip_host_vs_target host_vs_target.cpp)
target_link_libraries(comanip_host_vs_target PRIVATE comanip_firmware)
comanip_warnings(comanip_host_vs_target)

add_test(NAME target_emulated_board_matches_host
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_host.sh
                 $<TARGET_FILE:comanip_host_vs_target> ${qemu_run}
                 ${board_images}/comanip_qemu_netduinoplus2.elf
                 ${CMAKE_CURRENT_BINARY_DIR}/emulated_board_usart1.log)
set(target_tests target_emulated_board_matches_host)

foreach(test IN LISTS COMANIP_TARGET_UNIT_TESTS)
  get_filename_component(stem ${test} NAME)
  add_test(NAME target_unit_${stem}
           COMMAND sh ${qemu_run} ${test_images}/comanip_target_${stem}.elf)
  list(APPEND target_tests target_unit_${stem})
endforeach()

add_test(NAME target_step_instructions
         COMMAND sh ${qemu_run} ${board_images}/comanip_qemu_bench.elf)
list(APPEND target_tests target_step_instructions)
add_test(NAME target_app_step_instructions
         COMMAND sh ${qemu_run} ${board_images}/comanip_qemu_app_bench.elf)
list(APPEND target_tests target_app_step_instructions)

# The real board's image under QEMU (board/joint_ctrl_f405/README.md): its objects linked with the
# control state and the stack in SRAM (QEMU has no CCM); its banner with version and build id on USART1, then the clock tree's bounded HSE wait times out (QEMU has no RCC), the fault
# is latched and reported, and the board waits in the safe state.
find_program(COMANIP_QEMU_SYSTEM_ARM qemu-system-arm)
add_test(NAME target_board_image_boots_to_the_hse_timeout
         COMMAND ${CMAKE_COMMAND} -DQEMU=${COMANIP_QEMU_SYSTEM_ARM}
                 -DELF=${COMANIP_TARGET_BUILD_DIR}/board/joint_ctrl_f405/comanip_joint_ctrl_f405_in_sram.elf
                 -P ${PROJECT_SOURCE_DIR}/board/joint_ctrl_f405/qemu_boot_check.cmake)
list(APPEND target_tests target_board_image_boots_to_the_hse_timeout)

# The board image's RAM: the control state and the main stack in CCM, the DMA buffers in SRAM.
find_program(COMANIP_ARM_NM arm-none-eabi-nm)
add_test(NAME target_board_image_places_the_control_state_in_ccm
         COMMAND ${CMAKE_COMMAND} -DNM=${COMANIP_ARM_NM}
                 -DELF=${COMANIP_TARGET_BUILD_DIR}/board/joint_ctrl_f405/comanip_joint_ctrl_f405.elf
                 -P ${PROJECT_SOURCE_DIR}/board/joint_ctrl_f405/ccm_placement_check.cmake)
list(APPEND target_tests target_board_image_places_the_control_state_in_ccm)

# The linker script's no-heap guard: kept code that calls malloc fails the link, with its message.
find_program(COMANIP_ARM_CXX arm-none-eabi-g++)
add_test(NAME target_link_refuses_a_heap
         COMMAND ${CMAKE_COMMAND} -DCXX=${COMANIP_ARM_CXX} -DLINKER_DIR=${PROJECT_SOURCE_DIR}/linker
                 -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/heap_guard/uses_heap.cpp
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/heap_guard
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/heap_guard/heap_guard_check.cmake)
list(APPEND target_tests target_link_refuses_a_heap)

set_tests_properties(${target_tests} PROPERTIES LABELS target TIMEOUT 120)
