#pragma once
// comanip-sim's exit codes (README, docs/simulation.md).
namespace comanip::sim::exit_code {
inline constexpr int kOk = 0;           // ran; the loop stayed bounded
inline constexpr int kUnstable = 1;     // ran, but the plant diverged or went non-finite (sweep: any run)
inline constexpr int kBadInput = 2;     // the scenario file or the command line is wrong (message says where)
inline constexpr int kNotPassive = 3;   // the passivity gate refused the gains (see --allow-non-passive)
inline constexpr int kOutputError = 4;  // an output could not be written, or gnuplot failed
inline constexpr int kBoardFault = 5;   // ran, but the board's supervisor latched a fault (safe state)
inline constexpr int kBusUnavailable = 6;  // serve: cannot listen on the address, or no such CAN interface
}  // namespace comanip::sim::exit_code
