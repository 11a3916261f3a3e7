# tests of drivers/stm32f4: each driver against register blocks in RAM (the "fake"), expected
# register values derived by hand from RM0090 in the test comments.
function(comanip_driver_test name)
  comanip_test(${name} unit ${ARGN})
  target_link_libraries(${name} PRIVATE comanip_drivers_stm32f4)
endfunction()

comanip_driver_test(test_drivers_registers registers_test.cpp)
comanip_driver_test(test_drivers_clock_tree clock_tree_test.cpp)
comanip_driver_test(test_drivers_gpio gpio_test.cpp)
comanip_driver_test(test_drivers_pwm_timer pwm_timer_test.cpp)
comanip_driver_test(test_drivers_encoder_timer encoder_timer_test.cpp)
comanip_driver_test(test_drivers_adc_sampling adc_sampling_test.cpp)
comanip_driver_test(test_drivers_bxcan bxcan_test.cpp)
comanip_driver_test(test_drivers_debug_usart debug_usart_test.cpp)
comanip_driver_test(test_drivers_watchdog watchdog_test.cpp)
comanip_driver_test(test_drivers_flash_storage flash_storage_test.cpp)
comanip_driver_test(test_drivers_reset_cause reset_cause_test.cpp)
comanip_driver_test(test_drivers_exti exti_test.cpp)
