#include "sim_host/runner/plots.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "sim_host/runner/signal_log.hpp"

namespace comanip::sim {

namespace {
// gnuplot strings are single-quoted: a quote in a path is doubled.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}
}  // namespace

std::string write_plots(const std::string& dir, const std::string& csv, const std::string& title, int joint,
                        PlotFiles* files) {
  namespace fs = std::filesystem;
  const char* unit[] = {"N.m", "N.m", "N.m", "N"};
  const char* joint_name[] = {"yaw", "pitch", "roll", "insertion"};
  const PlotFiles f{(fs::path(dir) / "fig5_beta.png").string(), (fs::path(dir) / "fig6_torques.png").string(),
                    (fs::path(dir) / "fig7_error.png").string(), (fs::path(dir) / "plots.gp").string()};
  const int j = joint - 1;
  const auto col = [](const std::string& name) { return SignalLog::column(name); };
  const std::string ju = fmt::format("{}_{}", joint, unit[j] == std::string("N") ? "N" : "Nm");
  std::ofstream gp(f.script);
  gp << "# comanip-sim: the paper's Figures 5-7 from " << csv << "\n"
     << "set datafile separator ','\n"
     << "set terminal pngcairo size 1000,420 font ',10' noenhanced\n"
     << "set grid\nset key outside right\nset xlabel 't (s)'\n"
     << "set output " << quoted(f.beta) << "\n"
     << "set title " << quoted(fmt::format("{}: Figure 5, force-feedback gain beta", title)) << "\n"
     << "set ylabel 'beta'\nset yrange [0:1.1]\n"
     << "plot " << quoted(csv) << " using 1:" << col("beta") << " with lines lw 2 title 'beta'\n"
     << "set autoscale y\n"
     << "set output " << quoted(f.torques) << "\n"
     << "set title " << quoted(fmt::format("{}: Figure 6, torques on joint {} ({})", title, joint, joint_name[j])) << "\n"
     << "set ylabel '" << unit[j] << "'\n"
     << "plot " << quoted(csv) << " using 1:" << col("true_tau_s" + ju) << " with lines title 'tau_s (surgeon)', "
     << "'' using 1:" << col("true_tau_e" + ju) << " with lines title 'tau_e (organ)', "
     << "'' using 1:" << col("tau_d" + ju) << " with lines title 'tau_d (desired, controller)'\n"
     << "set output " << quoted(f.error) << "\n"
     << "set title " << quoted(fmt::format("{}: Figure 7, torque error eps = tau_d - tau_e", title)) << "\n"
     << "set ylabel 'N.m (joint 4: N)'\n"
     << "plot " << quoted(csv) << " using 1:" << col("eps1_Nm") << " with lines title 'joint 1', "
     << "'' using 1:" << col("eps2_Nm") << " with lines title 'joint 2', "
     << "'' using 1:" << col("eps3_Nm") << " with lines title 'joint 3', "
     << "'' using 1:" << col("eps4_N") << " with lines title 'joint 4 (N)'\n";
  gp.close();
  if (!gp) return fmt::format("cannot write {}", f.script);
  // The shell's single quotes escape a quote as '\''.
  std::string shell = "gnuplot '";
  for (const char c : f.script) shell += c == '\'' ? std::string("'\\''") : std::string(1, c);
  shell += "'";
  const int rc = std::system(shell.c_str());
  if (rc != 0) return fmt::format("gnuplot failed (exit {}) on {}; is gnuplot-nox installed?", rc, f.script);
  if (files) *files = f;
  return {};
}

}  // namespace comanip::sim
