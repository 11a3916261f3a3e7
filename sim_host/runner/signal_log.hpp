#pragma once
// The run's CSV: one row per output period, every signal of the loop, units in the column names
// (joint 4 is the insertion: m, m/s, N). Measured values are what the law saw and did (its
// telemetry); `true_*` columns are the plant's truth. docs/simulation.md lists the columns.
#include <Eigen/Core>
#include <cstdio>
#include <string>

#include "firmware/law/law_io.hpp"
#include "sim_host/plant/rcm_plant.hpp"

namespace comanip::sim {

struct SignalRow {
  double t_s = 0.0;
  const law::Telemetry<4>* telemetry = nullptr;
  const PlantTruth* truth = nullptr;
  const PlantEnergy* energy = nullptr;
  Eigen::Vector4d q = Eigen::Vector4d::Zero(), qd = Eigen::Vector4d::Zero();  // true
  std::array<float, 4> applied_duty{};  // what the bridges apply over this period
  // The law's instrument frame at its measured q: its wrenches (in the instrument frame) are
  // written in F_r, the frame of the true forces.
  Eigen::Matrix3f R_instrument = Eigen::Matrix3f::Identity();
};

class SignalLog {
 public:
  SignalLog() = default;
  SignalLog(const SignalLog&) = delete;
  SignalLog& operator=(const SignalLog&) = delete;
  ~SignalLog();

  // Opens `path` and writes the header. False (with errno set) if the file cannot be written.
  bool open(const std::string& path);
  void write(const SignalRow& row);
  // Flushes and closes; false if anything failed to be written (disk full, …).
  bool close();
  bool is_open() const { return file_ != nullptr; }

  // The header line's column names, in order (for the plots and the docs).
  static const std::string& header();
  static int column(const std::string& name);  // 1-based (gnuplot's), 0 if none

 private:
  std::FILE* file_ = nullptr;
  bool ok_ = true;
  std::string buffer_;
};

}  // namespace comanip::sim
