#pragma once
// The board's wiring as board/joint_ctrl_f405/README.md's pin table states it, written here again
// on purpose: an independent statement that the board's tables (pin_map.hpp) and the code that
// maps the DMA buffers onto the law's sample (board_io.cpp) are checked against. Motors and joints
// are numbered from 1 in the README, from 0 here.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace comanip::sim::wiring {

struct PinName {
  unsigned port;  // 0 = A
  unsigned pin;
};
inline constexpr unsigned A = 0, B = 1, C = 2, E = 4, F = 5;

// "sensor 1 gauges 0–5 | PA3, PA4, PA5, PA6, PA7, PB1"; "sensor 2 gauges 0–5 | PC0–PC5".
inline constexpr std::array<PinName, 6> kSensor1{{{A, 3}, {A, 4}, {A, 5}, {A, 6}, {A, 7}, {B, 1}}};
inline constexpr std::array<PinName, 6> kSensor2{{{C, 0}, {C, 1}, {C, 2}, {C, 3}, {C, 4}, {C, 5}}};
// "motor currents 1–4 | PF6–PF9"; "bus voltage | PF10".
inline constexpr std::array<PinName, 4> kCurrents{{{F, 6}, {F, 7}, {F, 8}, {F, 9}}};
inline constexpr PinName kBus{F, 10};
// "TIM1 BKIN | PE15 | AF1, pull-up | active low: e-stop loop open or any nFAULT (wired-OR)".
inline constexpr PinName kBkin{E, 15};
// "TIM2 encoder joint 1" .. "TIM5 encoder joint 4".
inline constexpr std::array<unsigned, 4> kEncoderTimer{2, 3, 4, 5};
// "TIM1 CH1, CH2 (motor 1: legs A, B)", "TIM1 CH3, CH4 (motor 2)", "TIM8 CH1–CH4 (motors 3, 4)".
struct LegName {
  unsigned timer;
  unsigned channel;  // 1-based, as the README
};
inline constexpr std::array<std::array<LegName, 2>, 4> kLegs{{
    {{{1, 1}, {1, 2}}}, {{{1, 3}, {1, 4}}}, {{{8, 1}, {8, 2}}}, {{{8, 3}, {8, 4}}}}};

// A distinct count for each analog pin (so a swap shows), and the voltage that converts to it at
// the virtual ADC's VREF+ of 3.3 V (round(4095 V / VREF+)).
inline std::uint16_t counts_for(PinName p) { return static_cast<std::uint16_t>(211u + 97u * p.port + 13u * p.pin); }
inline double volts_for(PinName p) { return counts_for(p) * 3.3 / 4095.0; }

}  // namespace comanip::sim::wiring
