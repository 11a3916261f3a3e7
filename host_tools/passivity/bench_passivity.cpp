// Run time of one full passivity check of the reference set (board grid, sampled-data model
// included, no two-port), in float (what the board computes) and double (the host's default),
// and of the fine host grid; and of one 4×4 point through the reference (general) path.
// Run: build/passivity/host_tools/passivity/comanip-passivity-bench
#include <benchmark/benchmark.h>

#include "firmware/law/rcm_law.hpp"
#include "firmware/passivity/rcm_passivity.hpp"

namespace {

template <class S>
void check_board(benchmark::State& state) {
  const auto p = comanip::law::reference_rcm_params();
  comanip::passivity::WorkCount work{};
  for (auto _ : state) {
    const auto rep = comanip::passivity::check_rcm<S>(p, comanip::passivity::GridPreset::kBoard);
    benchmark::DoNotOptimize(rep.surgeon.margin);
    work = rep.work;
  }
  state.counters["points"] = static_cast<double>(work.points);
  state.counters["solved"] = static_cast<double>(work.hermitian);
}

void check_fine(benchmark::State& state) {
  const auto p = comanip::law::reference_rcm_params();
  for (auto _ : state) {
    const auto rep = comanip::passivity::check_rcm<double>(p, comanip::passivity::GridPreset::kFine);
    benchmark::DoNotOptimize(rep.surgeon.margin);
  }
}

// One n×n Hermitian margin evaluation, the unit of the budget.
template <class S>
void one_point(benchmark::State& state) {
  const auto p = comanip::law::reference_rcm_params();
  const auto g = comanip::passivity::loop_gains<4, S>(p.gains);
  const comanip::passivity::Normaliser<4, S> norm(g.damping);
  const comanip::passivity::RcmInertia<S> inertia(p);
  const auto M = inertia(comanip::passivity::RealVector<4, S>(S(0), S(0.3), S(0), S(0.1)));
  S w = S(1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(comanip::passivity::continuous_margin(comanip::passivity::Port::kSurgeon, g, norm, M, w));
    w = w < S(1e4) ? w * S(1.1) : S(1);
  }
}

}  // namespace

BENCHMARK(check_board<float>)->Unit(benchmark::kMillisecond);
BENCHMARK(check_board<double>)->Unit(benchmark::kMillisecond);
BENCHMARK(check_fine)->Unit(benchmark::kMillisecond);
BENCHMARK(one_point<float>)->Unit(benchmark::kMicrosecond);
BENCHMARK(one_point<double>)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
