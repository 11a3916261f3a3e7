#include "sim_host/runner/signal_log.hpp"

#include <fmt/format.h>

#include <sstream>
#include <vector>

namespace comanip::sim {

namespace {

std::vector<std::string> make_columns() {
  std::vector<std::string> c{"t_s", "beta"};
  const char* joint_units[] = {"rad", "rad", "rad", "m"};
  const char* speed_units[] = {"rad_s", "rad_s", "rad_s", "m_s"};
  const char* torque_units[] = {"Nm", "Nm", "Nm", "N"};
  for (int j = 0; j < 4; ++j) c.push_back(fmt::format("q{}_{}", j + 1, joint_units[j]));
  for (int j = 0; j < 4; ++j) c.push_back(fmt::format("qd{}_{}", j + 1, speed_units[j]));
  for (const char* name : {"tau_s", "tau_e", "tau_d", "eps", "tau"})
    for (int j = 0; j < 4; ++j) c.push_back(fmt::format("{}{}_{}", name, j + 1, torque_units[j]));
  for (int j = 0; j < 4; ++j) c.push_back(fmt::format("duty{}", j + 1));
  for (int j = 0; j < 4; ++j) c.push_back(fmt::format("current{}_A", j + 1));
  for (const char* w : {"organ", "surgeon"})
    for (const char* axis : {"fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"}) c.push_back(fmt::format("{}_{}", w, axis));
  for (const char* name : {"true_tau_s", "true_tau_e"})
    for (int j = 0; j < 4; ++j) c.push_back(fmt::format("{}{}_{}", name, j + 1, torque_units[j]));
  for (const char* w : {"true_organ", "true_hand"})
    for (const char* axis : {"fx_N", "fy_N", "fz_N"}) c.push_back(fmt::format("{}_{}", w, axis));
  for (const char* name : {"indentation_m", "in_contact", "electrical_in_J", "drive_work_J", "organ_work_J",
                           "surgeon_work_J", "stored_J", "status"})
    c.emplace_back(name);
  return c;
}

const std::vector<std::string>& columns() {
  static const std::vector<std::string> c = make_columns();
  return c;
}

}  // namespace

const std::string& SignalLog::header() {
  static const std::string h = [] {
    std::string s;
    for (const std::string& c : columns()) s += (s.empty() ? "" : ",") + c;
    return s;
  }();
  return h;
}

int SignalLog::column(const std::string& name) {
  const auto& c = columns();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i] == name) return static_cast<int>(i) + 1;
  return 0;
}

SignalLog::~SignalLog() { close(); }

bool SignalLog::open(const std::string& path) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) return false;
  ok_ = true;
  buffer_.reserve(1 << 16);
  buffer_ = header() + "\n";
  return true;
}

void SignalLog::write(const SignalRow& r) {
  if (!file_) return;
  auto out = std::back_inserter(buffer_);
  const auto& t = *r.telemetry;
  fmt::format_to(out, "{:.6f},{:.6g}", r.t_s, t.beta);
  for (int j = 0; j < 4; ++j) fmt::format_to(out, ",{:.9g}", r.q(j));
  for (int j = 0; j < 4; ++j) fmt::format_to(out, ",{:.6g}", r.qd(j));
  for (const auto* a : {&t.tau_s, &t.tau_e, &t.tau_d, &t.eps, &t.tau})
    for (const float v : *a) fmt::format_to(out, ",{:.6g}", v);
  for (const float v : r.applied_duty) fmt::format_to(out, ",{:.6g}", v);
  for (const float v : t.current_A) fmt::format_to(out, ",{:.6g}", v);
  for (const auto* w : {&t.organ_on_instrument, &t.surgeon_on_instrument}) {
    const Eigen::Vector3f f = r.R_instrument * Eigen::Vector3f((*w)[0], (*w)[1], (*w)[2]);
    const Eigen::Vector3f m = r.R_instrument * Eigen::Vector3f((*w)[3], (*w)[4], (*w)[5]);
    for (int k = 0; k < 3; ++k) fmt::format_to(out, ",{:.6g}", f(k));
    for (int k = 0; k < 3; ++k) fmt::format_to(out, ",{:.6g}", m(k));
  }
  for (int j = 0; j < 4; ++j) fmt::format_to(out, ",{:.6g}", r.truth->tau_s(j));
  for (int j = 0; j < 4; ++j) fmt::format_to(out, ",{:.6g}", r.truth->tau_e(j));
  for (int k = 0; k < 3; ++k) fmt::format_to(out, ",{:.6g}", r.truth->organ_force_N(k));
  for (int k = 0; k < 3; ++k) fmt::format_to(out, ",{:.6g}", r.truth->surgeon_force_N(k));
  const auto& e = *r.energy;
  fmt::format_to(out, ",{:.6g},{:d},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{}\n", r.truth->indentation_m,
                 r.truth->in_contact ? 1 : 0, e.electrical_in, e.drive_work, e.organ_work, e.surgeon_work, e.stored,
                 t.status);
  if (buffer_.size() > (1 << 16) - 4096) {
    ok_ = ok_ && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) == buffer_.size();
    buffer_.clear();
  }
}

bool SignalLog::close() {
  if (!file_) return ok_;
  ok_ = ok_ && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) == buffer_.size();
  buffer_.clear();
  ok_ = (std::fclose(file_) == 0) && ok_;
  file_ = nullptr;
  return ok_;
}

}  // namespace comanip::sim
