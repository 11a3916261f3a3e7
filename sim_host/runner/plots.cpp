#include "sim_host/runner/plots.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "sim_host/runner/signal_log.hpp"

namespace comanip::sim {

std::string gnuplot_quoted(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string run_gnuplot(const std::string& script) {
  // The shell's single quotes escape a quote as '\''.
  std::string shell = "gnuplot '";
  for (const char c : script) shell += c == '\'' ? std::string("'\\''") : std::string(1, c);
  shell += "'";
  const int rc = std::system(shell.c_str());
  if (rc != 0) return fmt::format("gnuplot failed (exit {}) on {}; is gnuplot-nox installed?", rc, script);
  return {};
}


std::string write_plots(const std::string& dir, const std::string& csv, const std::string& title, int joint,
                        PlotFiles* files) {
  namespace fs = std::filesystem;
  const char* unit[] = {"N.m", "N.m", "N.m", "N"};
  const char* joint_name[] = {"yaw", "pitch", "roll", "insertion"};
  const PlotFiles f{(fs::path(dir) / "fig5_beta.png").string(), (fs::path(dir) / "fig6_torques.png").string(),
                    (fs::path(dir) / "fig7_error.png").string(), (fs::path(dir) / "plots.gp").string()};
  const auto col = [](const std::string& name) { return SignalLog::column(name); };
  const auto suffix = [&unit](int j) { return fmt::format("{}_{}", j + 1, unit[j] == std::string("N") ? "N" : "Nm"); };
  // The joints of Figures 6 and 7: every joint in its own panel with its own unit (a joint with no
  // load is a flat line in its own scale, not lost beside the insertion's newtons), or one.
  std::vector<int> joints;
  if (joint >= 1 && joint <= 4) {
    joints.push_back(joint - 1);
  } else {
    joints = {0, 1, 2, 3};
  }
  const bool panels = joints.size() > 1;
  // Each panel's y range from the run after its first 0.2 s, where the hand and the loop settle
  // from the grasp: the effect, not the start-up, sets the scale (the start is drawn clipped).
  const auto y_range_after_start = [&gp_csv = csv, &col](std::ofstream& gp, const std::vector<std::string>& cols,
                                                         int top_pads) {
    gp << "set autoscale y\nymin = 1e300; ymax = -1e300\n";  // stats keeps to the y range in force
    for (const std::string& c : cols) {
      gp << "stats [0.2:*] " << gnuplot_quoted(gp_csv) << " using 1:" << col(c) << " nooutput\n"
         << "ymin = STATS_min_y < ymin ? STATS_min_y : ymin; ymax = STATS_max_y > ymax ? STATS_max_y : ymax\n";
    }
    // Room above the data for the key.
    gp << "pad = (ymax - ymin) > 0 ? 0.1 * (ymax - ymin) : 1e-3\n"
       << "set yrange [ymin - pad : ymax + " << top_pads << " * pad]\n";
  };
  std::ofstream gp(f.script);
  gp << "# comanip-sim: the paper's Figures 5-7 from " << csv << "\n"
     << "set datafile separator ','\n"
     << "set key autotitle columnhead\n"
     << "set terminal pngcairo size 1000,420 font ',10' noenhanced\n"
     << "set grid\nset key outside right\nset xlabel 't (s)'\n"
     << "set output " << gnuplot_quoted(f.beta) << "\n"
     << "set title " << gnuplot_quoted(fmt::format("{}: Figure 5, force-feedback gain beta", title)) << "\n"
     << "set ylabel 'beta'\nset yrange [0:1.1]\n"
     << "plot " << gnuplot_quoted(csv) << " using 1:" << col("beta") << " with lines lw 2 title 'beta (the law, as it ramps)'\n";
  // Figure 6: the surgeon's and the organ's torques as the plant has them, and the law's desired
  // torque τ_d = β G τ_s from the measured τ_s.
  gp << "set terminal pngcairo size 1000," << (panels ? 760 : 420) << " font ',10' noenhanced\n"
     << "set output " << gnuplot_quoted(f.torques) << "\n"
     << "set key inside top right\n";
  // One figure: a panel a joint (a multiplot) or the one joint; `plot(j, suffix)` writes a panel's
  // y range and plot line.
  const auto figure = [&](const std::string& what, const auto& plot) {
    if (panels) gp << "set multiplot layout 2,2 title " << gnuplot_quoted(fmt::format("{}: {}", title, what)) << "\n";
    for (const int j : joints) {
      gp << "set title "
         << gnuplot_quoted(panels ? fmt::format("joint {} ({})", j + 1, joint_name[j])
                          : fmt::format("{}: {}, joint {} ({})", title, what, j + 1, joint_name[j]))
         << "\nset ylabel '" << unit[j] << "'\n";
      plot(suffix(j));
    }
    if (panels) gp << "unset multiplot\n";
  };
  figure("Figure 6, joint torques", [&](const std::string& ju) {
    y_range_after_start(gp, {"true_tau_s" + ju, "true_tau_e" + ju, "tau_d" + ju}, 5);
    gp << "plot " << gnuplot_quoted(csv) << " using 1:" << col("true_tau_s" + ju) << " with lines title 'tau_s, surgeon (true)', "
       << "'' using 1:" << col("true_tau_e" + ju) << " with lines title 'tau_e, organ (true)', "
       << "'' using 1:" << col("tau_d" + ju) << " with lines title 'tau_d, desired (the law, from the measured tau_s)'\n";
  });
  // Figure 7: ε_τ as the law has it (measured), per joint in its unit.
  gp << "set output " << gnuplot_quoted(f.error) << "\n";
  figure("Figure 7, torque error eps = tau_d - tau_e (the law's, measured)", [&](const std::string& ju) {
    y_range_after_start(gp, {"eps" + ju}, 3);
    gp << "plot " << gnuplot_quoted(csv) << " using 1:" << col("eps" + ju) << " with lines title 'eps (measured)'\n";
  });
  gp.close();
  if (!gp) return fmt::format("cannot write {}", f.script);
  if (std::string why = run_gnuplot(f.script); !why.empty()) return why;
  if (files) *files = f;
  return {};
}

}  // namespace comanip::sim
