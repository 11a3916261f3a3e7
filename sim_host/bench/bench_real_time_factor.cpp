// The simulation's real-time factor on the paper's scenario (issue: ≥ 100× on one core at the
// 10 kHz control rate, so that sweeps of hundreds of scenarios fit in CI). One iteration is the
// whole 20 s experiment, law and plant in lockstep, summary included, no files written; the
// counter `real_time_factor` is simulated seconds per host second. docs/simulation.md has the
// figure and the command:
//   build/host/sim_host/comanip-sim-bench --benchmark_filter=PaperScenario
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <variant>

#include "firmware/law/rcm_law.hpp"
#include "sim_host/lockstep/lockstep_rig.hpp"
#include "sim_host/plant/reference_plant.hpp"
#include "sim_host/runner/plant_setup.hpp"
#include "sim_host/runner/scenario_run.hpp"
#include "sim_host/scenario/scenario_file.hpp"

namespace {

using namespace comanip;

const sim::Scenario& paper() {
  static const sim::Scenario s = [] {
    auto loaded = sim::load_scenario_file(COMANIP_SCENARIO_DIR "/paper_beta_switch.toml");
    if (const auto* e = std::get_if<sim::ScenarioError>(&loaded)) {
      std::fprintf(stderr, "%s\n", e->text().c_str());
      std::exit(2);
    }
    return std::get<sim::Scenario>(loaded);
  }();
  return s;
}

// The whole run, as `comanip-sim run` does it without its files.
void PaperScenario(benchmark::State& state) {
  const sim::Scenario& s = paper();
  for (auto _ : state) {
    auto r = sim::run_scenario(s);
    benchmark::DoNotOptimize(r.summary.eps_rms);
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(s.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(PaperScenario)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The parts: one control period of the plant alone (sensors, integration), with and without the
// sensors' noise, and of the law alone.
void plant_period(benchmark::State& state, bool noise) {
  const sim::Scenario& s = paper();
  sim::PlantSetup setup = sim::resolve_plant(s);
  if (!noise) setup.params.sensor1.noise_V_rms = setup.params.sensor2.noise_V_rms = 0.0;
  sim::RcmPlant plant(setup.params, s.initial_q);
  const std::array<float, 4> duty{0.01f, 0.02f, 0.0f, 0.01f};
  std::uint32_t tick = 0;
  for (auto _ : state) {
    auto sample = plant.sample(++tick);
    benchmark::DoNotOptimize(sample);
    plant.step(duty, 1e-4);
  }
}
void PlantPeriod(benchmark::State& state) { plant_period(state, true); }
void PlantPeriodNoNoise(benchmark::State& state) { plant_period(state, false); }
BENCHMARK(PlantPeriod);
BENCHMARK(PlantPeriodNoNoise);

void LawStep(benchmark::State& state) {
  const sim::Scenario& s = paper();
  const sim::PlantSetup setup = sim::resolve_plant(s);
  sim::RcmPlant plant(setup.params, s.initial_q);
  law::RcmLaw law;
  if (law.stage(s.law) || !law.commit()) std::abort();
  auto sample = plant.sample(0);
  law.reset(sample, s.initial_q.cast<float>());
  for (auto _ : state) {
    ++sample.tick;
    benchmark::DoNotOptimize(law.step(sample));
  }
}
BENCHMARK(LawStep);

}  // namespace

BENCHMARK_MAIN();
