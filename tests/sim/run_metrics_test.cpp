// The summary's definitions (sim_host/runner/run_metrics.hpp) on synthetic signals whose answers
// are known in closed form: the steady ratio of each β phase, and the peak and settling time of
// an exponentially decaying error after a β step.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_host/runner/run_metrics.hpp"

namespace {

using namespace comanip;
using namespace comanip::sim;

// β = 1, then 0.5 at 5 s; after the step ε_τ = A e^{−(t−5)/τ} on every joint, τ_d = 1. The band is
// 1.5 × the steady window's envelope (~0 here) + 2 % of |τ_d| = 0.02, so ε leaves it for the last
// time at t − 5 = τ ln(A / 0.02): 0.2 ln 5 = 0.3219 s. The peak is A.
TEST(RunMetrics, SettlingOfAnExponentialAndPhaseRatios) {
  Scenario s;
  s.duration_s = 10.0;
  s.law.config.control_rate_Hz = 1000.0f;
  s.output_rate_Hz = 1000.0;
  s.beta = BetaSchedule(1.0, {{5.0, 0.5, 0.0, 0}});
  const double A = 0.1, tau = 0.2;
  RunMetrics m(s, Eigen::Vector3d::UnitX());
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 1e-3;
    law::Telemetry<4> tm{};
    const double beta = t < 5.0 ? 1.0 : 0.5;
    tm.beta = static_cast<float>(beta);
    tm.tau_d.fill(1.0f);
    tm.eps.fill(t < 5.0 ? 0.0f : static_cast<float>(A * std::exp(-(t - 5.0) / tau)));
    PlantTruth truth;
    truth.tau_s = Eigen::Vector4d::Constant(2.0);
    truth.tau_e = beta * truth.tau_s;
    m.on_step(tm);
    m.on_sample(t, tm, truth, Eigen::Vector4d::Zero(), 1.0);
  }
  const RunSummary r = m.finish(PlantEnergy{});
  ASSERT_EQ(r.phases.size(), 2u);
  ASSERT_EQ(r.changes.size(), 1u);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_DOUBLE_EQ(r.phases[0].joint[j].ratio, 1.0);
    EXPECT_DOUBLE_EQ(r.phases[1].joint[j].ratio, 0.5);
    EXPECT_TRUE(r.phases[1].joint[j].resolved);
    EXPECT_NEAR(r.changes[0].peak_eps[j], A, 1e-7);
    EXPECT_NEAR(r.changes[0].band[j], 0.02, 1e-6);
    EXPECT_NEAR(r.changes[0].settling_s[j], tau * std::log(A / 0.02), 1.5e-3);  // one sample
  }
  EXPECT_NEAR(r.eps_peak[0], A, 1e-7);
  // RMS over the run: ∫ A² e^{−2x/τ} dx = A² τ / 2 over 10 s.
  EXPECT_NEAR(r.eps_rms[0], std::sqrt(A * A * tau / 2.0 / 10.0), 2e-4);
}

// An error still decaying through the whole window is reported as not settled (−1), not as a
// settling time the window's own envelope would make short.
TEST(RunMetrics, StillDriftingIsNotSettled) {
  Scenario s;
  s.duration_s = 10.0;
  s.law.config.control_rate_Hz = 1000.0f;
  s.output_rate_Hz = 1000.0;
  s.beta = BetaSchedule(1.0, {{5.0, 0.5, 0.0, 0}});
  RunMetrics m(s, Eigen::Vector3d::UnitX());
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 1e-3;
    law::Telemetry<4> tm{};
    tm.tau_d.fill(0.0f);
    tm.eps.fill(t < 5.0 ? 0.0f : static_cast<float>(0.1 * std::exp(-(t - 5.0) / 20.0)));  // τ = 20 s
    m.on_step(tm);
    m.on_sample(t, tm, PlantTruth{}, Eigen::Vector4d::Zero(), 0.0);
  }
  const RunSummary r = m.finish(PlantEnergy{});
  EXPECT_EQ(r.changes[0].settling_s[0], -1.0);
}

}  // namespace
