#pragma once
// A sensor's gauges that stopped changing (docs/safety.md, "one or all gauges stuck"), one
// counter per gauge, two faults read from them:
//   - frozen: all six hold, a dead ADC, a stopped DMA or a cable off with a pull-up/down to
//     mid-range. A live 12-bit gauge chain toggles its last bits every sample (noise).
//   - stuck: one gauge (or more, not all) holds while the others go on: its bridge or its
//     amplifier's output stuck, an open input held by a pull-up/down, a multiplexer channel that
//     no longer switches. The wrench is then wrong by C·(v_true − v_stuck) (the calibration's
//     column of that gauge) and nothing else notices: the counts stay inside the rails.
//
// Rule: gauge g holds when its count has not changed for `limit_steps` consecutive steps; a gauge
// whose last change was at step k holds from step k + limit_steps on. All six holding is the
// frozen sensor (the six counts exactly unchanged for limit_steps steps: the shortest of the six
// runs), some of them the stuck gauges. limit_steps = 0: off.
//
// Why a live gauge never holds that long: its reading is the true value plus the chain's noise,
// rounded to a count. With white Gaussian noise of σ counts the most likely count has probability
// at most p₀ = 2Φ(1/(2σ)) − 1 (the true value at the centre of a count), and the gauge holds for
// N more samples with probability at most p₀^N. The simulator's noise, 0.5 mV RMS at the ADC
// input (scenarios/*.toml, sensor_noise_V) over 3.3 V/4096 per count, is σ = 0.62 count:
// p₀ = 0.58, and for N = 500 (frozen_time_s = 50 ms at 10 kHz) p₀^N ≈ 10⁻¹¹⁸. The detector needs
// σ ≥ 0.27 count for fewer than 10⁻⁶ false trips an hour over 12 gauges at 10 kHz
// (12 · 3.6·10⁷ · p₀^500 < 10⁻⁶ ⇔ p₀ < 0.935 ⇔ σ > 0.27): a chain quieter than that needs dither,
// or this detector off (limit 0). GaugeHold.TheThresholdsNoiseFiguresHold (tests/unit/app)
// recomputes these figures; docs/safety.md states them.
//
// Constant time (six compares a sensor), no allocation; called from the control interrupt.
#include <array>
#include <cstdint>

#include "firmware/sensing/ft_sensor.hpp"

namespace comanip::app {

struct GaugeHold {
  bool frozen = false;     // all six gauges hold
  std::uint8_t stuck = 0;  // bit g: gauge g holds while another does not (0 when frozen)
};

class GaugeHoldDetector {
 public:
  static constexpr std::uint8_t kAllGauges = 0x3Fu;

  GaugeHold update(const sensing::GaugeCounts& counts, std::uint32_t limit_steps) {
    std::uint8_t holding = 0;
    for (std::size_t g = 0; g < counts.size(); ++g) {
      if (primed_ && counts[g] == last_[g]) {
        if (unchanged_[g] < 0xFFFFFFFFu) ++unchanged_[g];
      } else {
        unchanged_[g] = 0;
      }
      if (limit_steps > 0u && unchanged_[g] >= limit_steps) holding = static_cast<std::uint8_t>(holding | (1u << g));
    }
    last_ = counts;
    primed_ = true;
    if (holding == kAllGauges) return GaugeHold{true, 0};
    return GaugeHold{false, holding};
  }
  // Steps gauge g has held its count (0: it changed at the last sample).
  std::uint32_t unchanged_steps(std::size_t g) const { return unchanged_[g]; }

 private:
  sensing::GaugeCounts last_{};
  std::array<std::uint32_t, 6> unchanged_{};
  bool primed_ = false;
};

}  // namespace comanip::app
