# The board's own code against the virtual STM32F405 (docs/virtual-board.md): the drivers'
# bring-up, flash, GPIO and watchdog calls and the board's parameter store, through the register
# facade's host backend and the models of sim_host/virtual_f405. Label virtual_board.
comanip_test(test_virtual_f405 virtual_board
  clock_tree_test.cpp
  bus_test.cpp
  flash_test.cpp
  param_store_test.cpp
  gpio_test.cpp
  iwdg_test.cpp
  core_test.cpp
  board_io_stand_in.cpp
  ${PROJECT_SOURCE_DIR}/board/joint_ctrl_f405/param_flash_f405.cpp
)
target_link_libraries(test_virtual_f405 PRIVATE comanip_virtual_f405 comanip_drivers_stm32f4)

# The board's own board_io.cpp (unmodified) on the virtual STM32F405, with fault_latch.cpp. Its
# control state is static, so each test runs in its own process (one ctest entry each). Linked
# without PIE: the DMA model writes the board's buffers at the 32-bit addresses the board gives it
# (M0AR), which a non-PIE image's data has. JointController::step is wrapped (a link seam, see
# board_io_test.cpp).
set(board_io_tests
  BringUpReachesOkWithNoRuleViolation
  StartControlLoopStartsTim1AndTim8InStep
  TheControlInterruptMapsEachPinOntoItsSampleField
  TheBoardsChannelTablesMatchTheReadmeWiring
  ASwappedChannelInACopyOfTheTableIsCaught
  TheApplicationsDutiesLandOnTheLegsOfEachBridge
  AStalledControlInterruptCutsTheBridgesWithinTwoSysTickPeriods
  PvdInterruptPutsTheOutputsSafeAndLatchesBrownOut
  TheEstopEdgeStopsBothTimersAtOnce
  Tim1BreakInputIsReportedAsADriverFaultOfMotors1And2
  ADmaTransferErrorReachesTheApplicationAsAnOverrun
)
add_executable(test_virtual_board_io
  board_io_test.cpp
  ${PROJECT_SOURCE_DIR}/board/joint_ctrl_f405/board_io.cpp
  ${PROJECT_SOURCE_DIR}/board/stm32f405/fault_latch.cpp
)
target_link_libraries(test_virtual_board_io PRIVATE comanip_firmware comanip_test_support GTest::gtest_main
                      comanip_virtual_f405 comanip_drivers_stm32f4 comanip_app)
comanip_warnings(test_virtual_board_io)
set_target_properties(test_virtual_board_io PROPERTIES POSITION_INDEPENDENT_CODE OFF)
target_link_options(test_virtual_board_io PRIVATE -no-pie
  -Wl,--wrap=_ZN7comanip3app15JointController4stepERKNS_3law9RawSampleILi4EEERKNS0_11BoardInputsE)
foreach(t ${board_io_tests})
  add_test(NAME test_virtual_board_io.${t} COMMAND test_virtual_board_io --gtest_brief=1 --gtest_filter=VirtualBoardIo.${t})
  set_tests_properties(test_virtual_board_io.${t} PROPERTIES LABELS virtual_board)
endforeach()

# The plant in the loop through the board's own code (f405_rig.hpp): the paper's scenario through
# board_io.cpp on the virtual STM32F405 against the law-level BoardRig, and wiring errors caught.
# The board's state is static: one test per process. Non-PIE for the DMA's 32-bit addresses.
set(plant_loop_tests
  ThePapersScenarioThroughTheBoardAgreesWithTheLawLevelRig
  AnInvertedEncoderMakesTheLoopVisiblyWrong
  SwappedMotorLeadsMakeTheLoopVisiblyWrong
)
# F405Rig and the board's code: comanip_board_f405_sim (sim_host/board_f405), whose interface
# links non-PIE with JointController::step wrapped.
add_executable(test_virtual_plant_loop plant_loop_test.cpp)
target_link_libraries(test_virtual_plant_loop PRIVATE comanip_board_f405_sim comanip_runner comanip_firmware
                      comanip_test_support GTest::gtest_main)
target_compile_definitions(test_virtual_plant_loop PRIVATE COMANIP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
comanip_warnings(test_virtual_plant_loop)
set_target_properties(test_virtual_plant_loop PROPERTIES POSITION_INDEPENDENT_CODE OFF)
foreach(t ${plant_loop_tests})
  add_test(NAME test_virtual_plant_loop.${t} COMMAND test_virtual_plant_loop --gtest_brief=1 --gtest_filter=VirtualPlantLoop.${t})
  set_tests_properties(test_virtual_plant_loop.${t} PROPERTIES LABELS virtual_board)
endforeach()

# The board's CAN path (drivers/stm32f4/bxcan.cpp, board/joint_ctrl_f405/can_link.cpp, the
# protocol's CanNode) on the virtual bxCAN1, bare and in the plant loop (F405Rig::enable_can).
# One test per process (the board's state is static); non-PIE for the DMA's 32-bit addresses.
set(can_tests
  BringUpReachesNormalModeAtOneMegabit
  AnInitRequestNeverAcknowledgedEndsInTheBoundedWait
  ABusStuckDominantNeverLetsTheNodeJoin
  FilterScalesModesPriorityAndMatchIndexFollowTheManual
  WritesTheManualForbidsAreIgnoredAndReported
  MailboxesLeaveByIdentifierOrInRequestOrderAtTheFrameLength
  WithTxfpTheMailboxesLeaveInRequestOrder
  TheHeartbeatReachesTheHostEvery100ms
  AParamReadIsAnsweredWithTheValueInForce
  ABroadcastArmIsRefusedAndAnAddressedArmArmsTheBoard
  AParamWriteOfTheTelemetryRateStartsTheBurstsAtThatRate
  AFrameForAnotherNodeIsNotDeliveredAndABroadcastIs
  AFourthFrameBeforeTheInterruptIsAFifoOverrunTheBoardCounts
  ANodeAloneOnTheBusGoesErrorPassiveAndNeverBusOff
  BusOffIsCountedAndAbomRejoinsAfter128x11RecessiveBits
  ABusOffLongerThanTheHostTimeoutWhileArmedEndsInHostSilent
)
add_executable(test_virtual_can can_test.cpp)
target_link_libraries(test_virtual_can PRIVATE comanip_board_f405_sim comanip_runner comanip_firmware comanip_test_support
                      GTest::gtest_main)
target_compile_definitions(test_virtual_can PRIVATE COMANIP_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
comanip_warnings(test_virtual_can)
set_target_properties(test_virtual_can PROPERTIES POSITION_INDEPENDENT_CODE OFF)
foreach(t ${can_tests})
  add_test(NAME test_virtual_can.${t} COMMAND test_virtual_can --gtest_brief=1 --gtest_filter=VirtualCan.${t})
  set_tests_properties(test_virtual_can.${t} PROPERTIES LABELS virtual_board)
endforeach()

# comanip-sim run --board f405: the paper's scenario through the board's code, its summary against
# the law-level run's within docs/virtual-board.md's tolerances; a scenario with faults refused.
add_test(NAME comanip_sim_run_board_f405
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/board_run_test.py $<TARGET_FILE:comanip-sim>
                 ${PROJECT_SOURCE_DIR}/scenarios ${CMAKE_CURRENT_BINARY_DIR}/board_run)
set_tests_properties(comanip_sim_run_board_f405 PROPERTIES LABELS virtual_board)
