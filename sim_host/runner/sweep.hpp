#pragma once
// `comanip-sim sweep`: one scenario run over a grid of organ stiffness × β × K_p × G's cutoff (each axis
// optional; an absent axis keeps the scenario's value), every point on its own thread (all cores
// by default), one table out. A point whose gains the passivity gate refuses is listed as refused
// and not run, unless non-passive sets are allowed.
#include <string>
#include <vector>

#include "sim_host/runner/run_summary.hpp"
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

struct SweepGrid {
  std::vector<double> stiffness;  // organ stiffness (N/m, or N/m^n for Hunt–Crossley)
  std::vector<double> beta;       // constant β (the schedule is dropped)
  std::vector<double> kp;         // K_p on every joint
  std::vector<double> cutoff_Hz;  // G's cutoff on every joint
};

struct SweepPoint {
  double stiffness = 0.0, beta = 0.0, kp = 0.0, cutoff_Hz = 0.0;
  Scenario scenario;
  bool refused = false;  // by the gate
  RunSummary summary;
  std::string error;
};

// The grid's points, scenario variants ready to run (the gate's verdict filled in). Empty with
// `error` set if a value is out of the law's range.
std::vector<SweepPoint> sweep_points(const Scenario& base, const SweepGrid& grid, bool allow_non_passive,
                                     std::string* error);

// Runs the points that are not refused on `threads` threads; `progress` gets points done / total.
void run_sweep(std::vector<SweepPoint>& points, int threads, void (*progress)(int done, int total, void*), void* ctx);

// One line per point (CSV), and the printed table.
std::string sweep_csv(const std::vector<SweepPoint>& points);
std::string sweep_table(const std::vector<SweepPoint>& points);

}  // namespace comanip::sim
