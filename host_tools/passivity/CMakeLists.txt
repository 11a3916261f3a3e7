# comanip-passivity: the passivity gate (firmware/passivity/) on a gain set. See ../README.md.
include(${PROJECT_SOURCE_DIR}/cmake/program_version.cmake)
add_library(comanip_gains_file STATIC gains_file.cpp)
target_link_libraries(comanip_gains_file PUBLIC tomlplusplus::tomlplusplus)
comanip_warnings(comanip_gains_file)

add_executable(comanip-passivity main.cpp)
target_link_libraries(comanip-passivity PRIVATE comanip_gains_file CLI11::CLI11)
comanip_warnings(comanip-passivity)
comanip_program_version(comanip-passivity)

# Command-line tests: the exit code (0 passive, 1 not, 2 bad input) and a line of the output.
set(check ${PROJECT_SOURCE_DIR}/cmake/check_exit.cmake)
set(data ${CMAKE_CURRENT_SOURCE_DIR}/testdata)
function(passivity_cli_test name expect regex)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DCMD=$<TARGET_FILE:comanip-passivity> "-DARGS=${ARGN}"
                   -DEXPECT=${expect} "-DREGEX=${regex}" -P ${check})
  set_tests_properties(${name} PROPERTIES LABELS unit)
endfunction()
# The reference set passes (docs/passivity.md: the board starts from it, so the gate must accept it).
passivity_cli_test(passivity_cli_reference 0 "verdict: PASSIVE")
# The verdict comes first, right after the gain set; the 2-port and sampled-data lines are labelled
# information and say "not passive", never "NOT PASSIVE" or "warning", on a set the gate accepts.
passivity_cli_test(passivity_cli_verdict_first 0
                   "^gain set: [^\n]*\nverdict: PASSIVE.*\ninformation \\(not part of the gate's verdict\\):\n  2-port [^\n]*not passive")
# Its margins, derived by hand in tests/unit/passivity/rcm_passivity_test.cpp
# (ReferenceSetPassesWithTheHandMargins): Y_u at omega -> inf, 1 - 1.5 x 4pi x lambda_max of the
# yaw-roll block of B^-1/2 M B^-1/2 at q2 = 0.9, q4 = 0.02 (0.039505) = 0.2554; certified over the
# workspace 0.2554 - 1.5 x 4pi x (e11/B1 + e13/sqrt(B1 B3)) = 0.2536.
passivity_cli_test(passivity_cli_reference_float 0
                   "Y_u \\(surgeon port\\): +PASSIVE +worst margin 0\\.255[34].*\n.*\n.*certified: margin >= 0\\.253[67]"
                   --scalar float)
# K_p unequal on yaw and roll, which M couples: Y_e refused, its Hermitian part indefinite above
# omega* = 1.026e4 rad/s (by hand: UnequalYawAndRollGainsAreRefusedWithTheOnsetByHand).
passivity_cli_test(passivity_cli_unequal_yaw_roll 1 "indefinite above omega = 1\\.02[56]e\\+04 rad/s" --kp 0.5,0.5,1,0.5)
passivity_cli_test(passivity_cli_reference_file 0 "verdict: PASSIVE" --gains ${data}/reference.toml)
# The set the law's owner first ran (K_p 1, f_c 5 Hz, B 1/1/0.1/10): meets the paper's eq. 22 but
# not Y_u with G(s), which binds at omega -> inf (the lag of G against the inertia).
passivity_cli_test(passivity_cli_paper_only 1 "Y_u \\(surgeon port\\): +NOT PASSIVE.*\n.*binding: omega -> inf"
                   --kp 1 --ki 5 --damping 1,1,0.1,10 --cutoff 5)
# Y_e fails: (1 + K_p) B < K_i M on the yaw joint (M11 up to 0.079): 1.5 x 0.2 < 5 x 0.079.
passivity_cli_test(passivity_cli_organ_fails 1 "Y_e \\(organ port\\): +NOT PASSIVE"
                   --damping 0.2,2,0.3,20 --beta 0.05)
# A full, non-commuting K_p from a file: Y_e fails by the omega-growth term M K_p != K_p M.
passivity_cli_test(passivity_cli_full_kp 1 "binding: omega -> inf: M Kp != Kp M" --gains ${data}/full_kp.toml)
# Bad input: exit 2 with what is wrong.
passivity_cli_test(passivity_cli_bad_list 2 "--kp: expected 1 or 4 comma-separated values, got 3" --kp 1,2,3)
passivity_cli_test(passivity_cli_nan 2 "--ki: 'nan' is not a finite number" --ki nan)
passivity_cli_test(passivity_cli_negative_damping 2 "damping\\[3\\]: out of range" --damping 1,1,-0.1,10)
passivity_cli_test(passivity_cli_out_of_range 2 "beta: out of range \\(1.5; range \\[0.01, 1\\]\\)" --beta 1.5)
passivity_cli_test(passivity_cli_missing_file 2 "no_such_file.toml" --gains ${data}/no_such_file.toml)
passivity_cli_test(passivity_cli_syntax 2 "syntax_error.toml:4:[0-9]+: " --gains ${data}/syntax_error.toml)
passivity_cli_test(passivity_cli_unknown_key 2 "unknown_key.toml:3: unknown key 'gains.kd'" --gains ${data}/unknown_key.toml)
passivity_cli_test(passivity_cli_wrong_type 2 "wrong_type.toml:5: key 'gains.damping': expected a number, a list of 4"
                   --gains ${data}/wrong_type.toml)
passivity_cli_test(passivity_cli_asymmetric 2 "damping row 1: not symmetric" --gains ${data}/asymmetric.toml)
passivity_cli_test(passivity_cli_bad_option 2 "" --no-such-option)

# Run time of one full check (board grid), float and double: not a test, run it by hand.
if(benchmark_FOUND)
  add_executable(comanip-passivity-bench bench_passivity.cpp)
  target_link_libraries(comanip-passivity-bench PRIVATE comanip_passivity benchmark::benchmark)
  comanip_warnings(comanip-passivity-bench)
endif()
