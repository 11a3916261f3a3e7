#include "sim_host/runner/scenario_run.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/lockstep/lockstep_rig.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/runner/run_metrics.hpp"
#include "sim_host/runner/signal_log.hpp"

namespace comanip::sim {

namespace {
// A plant speed beyond any a real arm reaches (rad/s, m/s): the loop has gone unstable and the
// run stops there rather than integrating nonsense.
constexpr double kDivergedSpeed = 1e3;
}  // namespace

RunResult run_scenario(const Scenario& s, const RunOptions& options) {
  RunResult result;
  const auto wall_start = std::chrono::steady_clock::now();  // only to report the real-time factor
  const PlantSetup setup = resolve_plant(s);
  LockstepRig<law::RcmLaw, RcmPlant> rig(s.law, RcmPlant(setup.params, s.initial_q), s.initial_q);
  if (!rig.configured()) {
    result.error = "the law refused the scenario's parameter set";
    return result;
  }
  SignalLog log;
  if (!options.csv_path.empty() && !log.open(options.csv_path)) {
    result.error = fmt::format("cannot write {}: {}", options.csv_path, std::strerror(errno));
    return result;
  }

  const double rate = static_cast<double>(s.law.config.control_rate_Hz);
  const long steps = std::lround(s.duration_s * rate);
  const long per_row = std::lround(rate / s.output_rate_Hz);
  const long per_progress = std::max(1L, steps / 200);
  RunMetrics metrics(s, setup.params.surgeon.tremor_direction);
  law::RcmParams staged = s.law;
  float beta_active = s.law.gains.beta;

  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) / rate;  // the sample's instant
    // β: stage and commit a whole set whenever the schedule moves it (each step during a ramp).
    const auto beta = static_cast<float>(s.beta.at(t));
    if (beta != beta_active && !rig.law().commit_pending()) {
      staged.gains.beta = beta;
      if (const law::ParamError e = rig.law().stage(staged)) {
        result.error = fmt::format("the law refused beta = {:g} at t = {:g} s: {} ({})", beta, t,
                                   law::describe(e.code), e.name);
        break;
      }
      rig.law().commit();
      beta_active = beta;
    }
    apply_organ_motion(s, setup, t, rig.plant());
    // Truth and energy at the sample's instant, before the plant moves on.
    const bool row = k % per_row == 0;
    PlantTruth truth;
    PlantEnergy energy;
    Eigen::Vector4d q = rig.plant().q(), qd = rig.plant().qd();
    if (row) {
      truth = rig.plant().truth();
      energy = rig.plant().energy();
    }
    const std::array<float, 4> applied = rig.applied_duty();
    const auto& out = rig.step();
    metrics.on_step(t, out.telemetry);
    if (row) {
      metrics.on_sample(t, out.telemetry, truth, qd, energy.stored);
      if (log.is_open()) log.write({t, &out.telemetry, &truth, &energy, q, qd, applied});
    }
    const Eigen::Vector4d& qd_next = rig.plant().qd();
    if (!qd_next.allFinite() || qd_next.cwiseAbs().maxCoeff() > kDivergedSpeed) {
      if (!qd_next.allFinite()) metrics.on_non_finite();
      result.summary.stability.diverged_at_s = t;
      break;
    }
    if (options.progress && k % per_progress == 0) options.progress(static_cast<double>(k) / static_cast<double>(steps));
  }
  const double diverged = result.summary.stability.diverged_at_s;
  result.summary = metrics.finish(rig.plant().energy());
  result.summary.stability.diverged_at_s = diverged;
  if (log.is_open() && !log.close() && result.error.empty())
    result.error = fmt::format("writing {} failed: {}", options.csv_path, std::strerror(errno));
  if (options.progress) options.progress(1.0);
  result.summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace comanip::sim
