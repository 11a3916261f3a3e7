// comanip-sim: the firmware's control law on the simulated arm, in simulated time.
//   comanip-sim run SCENARIO.toml [--out DIR]       one experiment: CSV, summary (JSON + table), plots
//                 [--board f405]                    ... through the board's own code on the virtual
//                                                   STM32F405 (docs/virtual-board.md)
//   comanip-sim sweep SCENARIO.toml --stiffness … --beta … --kp …   a grid on all cores, one table
//   comanip-sim freqresp SCENARIO.toml [--stiffness …] [--beta …] [--freqs …]   τ_e/(β τ_s) over
//                                                   frequency by stepped sines: CSV, Bode plot, figures
//   comanip-sim check SCENARIO.toml                 load and gate only: what is wrong, or the verdict
//   comanip-sim serve SCENARIO.toml [--boards N] [--port P] [--realtime] [--log FILE]   boards on a
//                                                   CAN bus for comanip-can (socketcand on TCP loopback)
// Exit codes: sim_host/runner/exit_codes.hpp.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "comanip_build_id.h"
#include "host_tools/can/tool/candump_log.hpp"
#include "sim_host/runner/exit_codes.hpp"
#include "sim_host/runner/freqresp.hpp"
#include "sim_host/app/progress_bar.hpp"
#include "sim_host/board_f405/f405_scenario_rig.hpp"
#include "sim_host/runner/sweep.hpp"
#include "sim_host/bus/bus_simulation.hpp"
#include "sim_host/runner/passivity_gate.hpp"
#include "sim_host/runner/plots.hpp"
#include "sim_host/runner/scenario_run.hpp"
#include "sim_host/runner/summary_output.hpp"
#include "sim_host/scenario/scenario_file.hpp"

namespace {

using namespace comanip::sim;
namespace fs = std::filesystem;

struct Common {
  std::string scenario;
  std::string out_dir;
  bool allow_non_passive = false;
  std::uint64_t seed = 0;
  bool seed_given = false;
};

// Loads the scenario or prints its error (file:line: key 'k': message) and returns false.
bool load(const Common& c, Scenario& s) {
  auto loaded = load_scenario_file(c.scenario);
  if (const auto* e = std::get_if<ScenarioError>(&loaded)) {
    std::fprintf(stderr, "comanip-sim: %s\n", e->text().c_str());
    return false;
  }
  s = std::get<Scenario>(std::move(loaded));
  if (c.seed_given) s.seed = c.seed;
  return true;
}

void print_gate_refusal(const PassivityVerdict& v) {
  std::fprintf(stderr, "comanip-sim: the passivity gate refuses these gains");
  if (!v.input_error.empty()) {
    std::fprintf(stderr, ": %s\n", v.input_error.c_str());
  } else {
    std::fprintf(stderr, ":\n");
    if (!v.surgeon_passive)
      std::fprintf(stderr, "  Y_u (surgeon port) not passive at beta %g, margin %g; binding: %s\n", v.surgeon_beta,
                   v.surgeon_margin, v.surgeon_binding.c_str());
    if (!v.organ_passive)
      std::fprintf(stderr, "  Y_e (organ port) not passive at beta %g, margin %g; binding: %s\n", v.organ_beta,
                   v.organ_margin, v.organ_binding.c_str());
  }
  std::fprintf(stderr, "  (run with --allow-non-passive to see what these gains do)\n");
}

int run_command(const Common& c, bool plots, int plot_joint, const std::string& board) {
  Scenario s;
  if (!load(c, s)) return exit_code::kBadInput;
  const PassivityVerdict verdict = passivity_verdict(s);
  if (!verdict.passive && !c.allow_non_passive) {
    print_gate_refusal(verdict);
    return exit_code::kNotPassive;
  }
  const std::string dir = c.out_dir.empty() ? (fs::path("out") / s.name).string() : c.out_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "comanip-sim: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return exit_code::kOutputError;
  }
  const std::string csv = (fs::path(dir) / "signals.csv").string();
  RunOptions options;
  options.csv_path = csv;
  ProgressBar bar(s.name);
  options.progress = [&bar](double f) { bar.update(f); };
  if (board == "f405") options.rig = make_f405_rig;
  RunResult r = run_scenario(s, options);
  bar.done();
  r.summary.passivity = verdict;
  if (!r.error.empty()) {
    std::fprintf(stderr, "comanip-sim: %s\n", r.error.c_str());
    if (r.rig_refused) return exit_code::kBadInput;
    return r.board_not_up ? exit_code::kBoardFault : exit_code::kOutputError;
  }
  std::fputs(summary_table(r.summary).c_str(), stdout);
  const std::string json_path = (fs::path(dir) / "summary.json").string();
  std::ofstream json(json_path);
  nlohmann::json summary = summary_json(r.summary);
  summary["rig"] = board == "f405" ? "board_f405" : "law_level";  // which rig ran it (--board)
  json << summary.dump(2) << "\n";
  json.close();
  if (!json) {
    std::fprintf(stderr, "comanip-sim: cannot write %s\n", json_path.c_str());
    return exit_code::kOutputError;
  }
  std::printf("\nsignals: %s\nsummary: %s\n", csv.c_str(), json_path.c_str());
  if (plots) {
    PlotFiles files;
    if (const std::string e = write_plots(dir, csv, s.name, plot_joint, &files); !e.empty()) {
      std::fprintf(stderr, "comanip-sim: %s\n", e.c_str());
      return exit_code::kOutputError;
    }
    std::printf("plots:   %s, %s, %s\n", files.beta.c_str(), files.torques.c_str(), files.error.c_str());
  }
  const bool unstable = r.summary.stability.diverged_at_s >= 0.0 || r.summary.stability.non_finite;
  if (unstable) return exit_code::kUnstable;
  return r.summary.board_faults != 0u ? exit_code::kBoardFault : exit_code::kOk;
}

int check_command(const Common& c) {
  Scenario s;
  if (!load(c, s)) return exit_code::kBadInput;
  const PassivityVerdict v = passivity_verdict(s);
  RunSummary r;
  r.name = s.name;
  r.passivity = v;
  std::printf("%s: loads (%g s, %g Hz control, %zu beta changes)\n", c.scenario.c_str(), s.duration_s,
              static_cast<double>(s.law.config.control_rate_Hz), s.beta.changes().size());
  if (!v.passive && !c.allow_non_passive) {
    print_gate_refusal(v);
    return exit_code::kNotPassive;
  }
  // With --allow-non-passive a refused set is reported, not an error: `run` would run it.
  std::printf("gains: %s (Y_u margin %.3f at beta %g, Y_e margin %.3f at beta %g)%s\n",
              v.passive ? "PASSIVE" : "NOT PASSIVE", v.surgeon_margin, v.surgeon_beta, v.organ_margin, v.organ_beta,
              v.passive ? "" : "; the gate refuses them, --allow-non-passive runs them anyway");
  return exit_code::kOk;
}

void sweep_progress(int done, int total, void* ctx) {
  static_cast<ProgressBar*>(ctx)->update(static_cast<double>(done) / static_cast<double>(total));
}

int sweep_command(const Common& c, const SweepGrid& grid, int threads) {
  Scenario s;
  if (!load(c, s)) return exit_code::kBadInput;
  std::string error;
  auto points = sweep_points(s, grid, c.allow_non_passive, &error);
  if (!error.empty()) {
    std::fprintf(stderr, "comanip-sim: %s\n", error.c_str());
    return exit_code::kBadInput;
  }
  const std::string dir = c.out_dir.empty() ? (fs::path("out") / (s.name + "_sweep")).string() : c.out_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "comanip-sim: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return exit_code::kOutputError;
  }
  const int n = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("sweep of %s: %zu points on %d threads\n", s.name.c_str(), points.size(), n);
  ProgressBar bar("sweep");
  run_sweep(points, n, sweep_progress, &bar);
  bar.done();
  std::fputs(sweep_table(points).c_str(), stdout);
  const std::string csv_path = (fs::path(dir) / "sweep.csv").string();
  std::ofstream csv(csv_path);
  csv << sweep_csv(points);
  const std::string json_path = (fs::path(dir) / "sweep.json").string();
  std::ofstream json(json_path);
  nlohmann::json all = nlohmann::json::array();
  for (const SweepPoint& p : points) {
    nlohmann::json j = summary_json(p.summary);
    j["scenario"] = p.scenario.name;
    j["refused"] = p.refused;
    j["error"] = p.error;
    all.push_back(j);
  }
  json << all.dump(2) << "\n";
  csv.close();
  json.close();
  if (!csv || !json) {
    std::fprintf(stderr, "comanip-sim: cannot write %s\n", dir.c_str());
    return exit_code::kOutputError;
  }
  std::printf("\ntable: %s\nsummaries: %s\n", csv_path.c_str(), json_path.c_str());
  bool unstable = false;
  for (const SweepPoint& p : points)
    unstable = unstable || p.summary.stability.diverged_at_s >= 0.0 || p.summary.stability.non_finite;
  return unstable ? exit_code::kUnstable : exit_code::kOk;
}

int freqresp_command(const Common& c, const FreqRespGrid& grid, int threads, bool plots) {
  Scenario s;
  if (!load(c, s)) return exit_code::kBadInput;
  std::string error;
  auto cases = freqresp_cases(s, grid, c.allow_non_passive, &error);
  if (!error.empty()) {
    std::fprintf(stderr, "comanip-sim: %s\n", error.c_str());
    return exit_code::kBadInput;
  }
  const std::string dir = c.out_dir.empty() ? (fs::path("out") / (s.name + "_freqresp")).string() : c.out_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "comanip-sim: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return exit_code::kOutputError;
  }
  const std::size_t freqs = grid.frequencies_Hz.empty() ? default_frequencies_Hz().size() : grid.frequencies_Hz.size();
  const int n = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::printf("freqresp of %s: %zu case(s) x %zu frequencies, sine of %g mm on the intended handle motion, on %d threads\n",
              s.name.c_str(), cases.size(), freqs, grid.amplitude_m * 1e3, n);
  ProgressBar bar("freqresp");
  run_freqresp(cases, grid, n, sweep_progress, &bar);
  bar.done();
  const std::string table = freqresp_table(cases);
  std::fputs(table.c_str(), stdout);
  const std::string csv_path = (fs::path(dir) / "freqresp.csv").string();
  const std::string summary_path = (fs::path(dir) / "summary.txt").string();
  std::ofstream csv(csv_path);
  csv << freqresp_csv(cases);
  std::ofstream summary(summary_path);
  summary << "comanip-sim freqresp " << c.scenario << " (" << s.name << ")\n" << table;
  const std::string json_path = (fs::path(dir) / "summary.json").string();
  std::ofstream json(json_path);
  json << freqresp_json(cases);
  csv.close();
  summary.close();
  json.close();
  if (!csv || !summary || !json) {
    std::fprintf(stderr, "comanip-sim: cannot write %s\n", dir.c_str());
    return exit_code::kOutputError;
  }
  std::printf("\ntable: %s\nsummary: %s, %s\n", csv_path.c_str(), summary_path.c_str(), json_path.c_str());
  if (plots) {
    std::string png;
    if (const std::string e = write_bode_plot(dir, s.name, cases, &png); !e.empty()) {
      std::fprintf(stderr, "comanip-sim: %s\n", e.c_str());
      return exit_code::kOutputError;
    }
    std::printf("bode:    %s\n", png.c_str());
  }
  bool unstable = false, fault = false;
  for (const FreqRespCase& fc : cases)
    for (const FreqRespPoint& p : fc.points) {
      unstable = unstable || p.diverged;
      fault = fault || p.board_faults != 0u || (!p.error.empty() && !p.diverged);
    }
  if (unstable) return exit_code::kUnstable;
  return fault ? exit_code::kBoardFault : exit_code::kOk;
}

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

int serve_command(const Common& c, BusOptions options, const std::string& port_file, const std::string& log_file) {
  Scenario s;
  if (!load(c, s)) return exit_code::kBadInput;
  const PassivityVerdict verdict = passivity_verdict(s);
  if (!verdict.passive && !c.allow_non_passive) {
    print_gate_refusal(verdict);
    return exit_code::kNotPassive;
  }
  // --log: every frame on the bus in candump's log format (`candump -l`), which `comanip-can
  // decode` reads; times are the wall clock at the start plus the simulated time since, so a
  // realtime session's log reads like one taken on a bench.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(nullptr, &std::fclose);
  if (!log_file.empty()) {
    log.reset(std::fopen(log_file.c_str(), "w"));
    if (!log) {
      std::fprintf(stderr, "comanip-sim serve: --log %s: cannot write the file\n", log_file.c_str());
      return exit_code::kOutputError;
    }
    const double epoch0_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    std::FILE* out = log.get();
    options.on_frame = [out, epoch0_s, bus = options.bus](double t_s, const comanip::can::CanFrame& f) {
      const std::string line = comanip::can_tool::candump_log_line(epoch0_s + t_s, bus, f) + "\n";
      std::fwrite(line.data(), 1, line.size(), out);
    };
  }
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGPIPE, SIG_IGN);  // a client gone mid-write is the server's to handle, not fatal
  bool port_file_failed = false;
  const BusReport r = run_bus(s, options, g_stop, [&](const std::string& address) {
    std::printf("comanip-sim serve: %d board(s), nodes 1..%d, scenario %s; socketcand on %s, bus %s%s\n",
                options.boards, options.boards, s.name.c_str(), address.c_str(), options.bus.c_str(),
                options.realtime ? ", paced to the wall clock" : ", as fast as the host runs");
    std::printf("  try: comanip-can --socketcand %s --bus %s --node 1 status\n", address.c_str(), options.bus.c_str());
    std::fflush(stdout);
    if (!port_file.empty()) {
      std::ofstream f(port_file);
      f << address.substr(address.rfind(':') + 1) << "\n";
      port_file_failed = !f;
    }
  });
  if (!r.error.empty()) {
    std::fprintf(stderr, "comanip-sim serve: %s\n", r.error.c_str());
    return r.exit_code;
  }
  std::printf("comanip-sim serve: stopped at t = %.3f s; frames from the host %llu, to the host %llu, dropped %llu",
              r.simulated_s, static_cast<unsigned long long>(r.frames_from_host),
              static_cast<unsigned long long>(r.frames_to_host), static_cast<unsigned long long>(r.frames_dropped));
  if (options.realtime) std::printf(", worst lag behind the wall clock %.3f s", r.worst_lag_s);
  std::printf("\n");
  if (port_file_failed) {
    std::fprintf(stderr, "comanip-sim serve: cannot write %s\n", port_file.c_str());
    return exit_code::kOutputError;
  }
  if (log) {
    const bool written = std::ferror(log.get()) == 0 && std::fclose(log.release()) == 0;
    if (!written) {
      std::fprintf(stderr, "comanip-sim serve: --log %s: writing failed\n", log_file.c_str());
      return exit_code::kOutputError;
    }
    std::printf("comanip-sim serve: the bus in candump format: %s (read it with `comanip-can decode %s`)\n",
                log_file.c_str(), log_file.c_str());
  }
  return r.exit_code;
}

// A list element that must be a number in [lo, hi]: says which, where CLI::Range alone calls a
// word "not in range".
CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v)) return "'" + text + "' is not a number";
        if (v < lo || v > hi) return fmt::format("{} is outside [{:g}, {:g}]", text, lo, hi);
        return {};
      },
      fmt::format("NUMBER in [{:g}, {:g}]", lo, hi));
}

constexpr const char* kExitCodes =
    "Exit codes: 0 ran, the loop stayed bounded (check: the gains pass, or are reported with\n"
    "--allow-non-passive); 1 the plant diverged or went non-finite; 2 bad scenario file or command\n"
    "line (the message says where); 3 the passivity gate refused the gains; 4 an output could not\n"
    "be written; 5 the board's supervisor latched a fault; 6 serve: cannot listen, or no such CAN\n"
    "interface.";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"comanip-sim: the firmware's control law on the simulated arm, in simulated time"};
  app.require_subcommand(1);
  app.footer(kExitCodes);
  // The program, the project's version (CMake's project(... VERSION)) and the git state built.
  app.set_version_flag("--version", std::string("comanip-sim ") + COMANIP_VERSION + " (git " + COMANIP_GIT_DESCRIBE + ")",
                       "print the program, its version and git commit, and exit");
  Common c;
  bool plots = true;
  int plot_joint = 0;
  std::string board = "law";
  SweepGrid grid;
  int threads = 0;

  auto add_common = [&c](CLI::App* sub) {
    sub->add_option("scenario", c.scenario, "scenario file (TOML; schema in docs/scenarios.md)")->required();
    sub->add_flag("--allow-non-passive", c.allow_non_passive,
                  "run gains the passivity gate refuses (to see what instability looks like)");
    sub->add_option("--seed", c.seed, "override the scenario's noise seed")->each([&c](const std::string&) { c.seed_given = true; });
  };
  CLI::App* run = app.add_subcommand("run", "run one scenario: CSV, summary (JSON and table) and the paper's plots");
  add_common(run);
  run->add_option("--out", c.out_dir, "output directory (default out/<scenario name>)");
  run->add_flag("!--no-plots", plots, "do not run gnuplot");
  run->add_option("--plot-joint", plot_joint,
                  "one joint in Figures 6 and 7 (1 yaw, 2 pitch, 3 roll, 4 insertion; 0: a panel for each)")
      ->check(CLI::Range(0, 4))
      ->capture_default_str();
  run->add_option("--board", board,
                  "the rig: law (the application against the plant, default) or f405 (the board's own code on the "
                  "virtual STM32F405, docs/virtual-board.md)")
      ->check(CLI::IsMember({"law", "f405"}))
      ->capture_default_str();
  CLI::App* sweep = app.add_subcommand("sweep", "run a scenario over a grid of stiffness x beta x kp x cutoff on all cores");
  add_common(sweep);
  sweep->add_option("--out", c.out_dir, "output directory (default out/<scenario name>_sweep)");
  sweep->add_option("--stiffness", grid.stiffness, "organ stiffness values (N/m), comma-separated")
      ->delimiter(',')
      ->check(number_in(0.0, 1e7));
  sweep->add_option("--beta", grid.beta, "constant beta values, comma-separated (replaces the schedule)")
      ->delimiter(',')
      ->check(number_in(0.01, 1.0));
  sweep->add_option("--kp", grid.kp, "K_p values (all joints), comma-separated")->delimiter(',')->check(number_in(0.0, 50.0));
  sweep->add_option("--cutoff", grid.cutoff_Hz, "G's cutoff values (Hz, all joints), comma-separated")
      ->delimiter(',')
      ->check(number_in(0.1, 200.0));
  sweep->add_option("-j,--jobs", threads, "threads (default: all cores)")->check(CLI::Range(1, 1024));
  FreqRespGrid fr;
  bool fr_plots = true;
  double amplitude_mm = fr.amplitude_m * 1e3;
  std::string direction = "all";
  CLI::App* freqresp = app.add_subcommand(
      "freqresp", "measure |tau_e / (beta tau_s)| and its delay over frequency (stepped sines on the hand's intended "
                  "motion) over organ stiffness x beta x cutoff: CSV, Bode plot and the figures of merit (docs/feel.md)");
  add_common(freqresp);
  freqresp->add_option("--out", c.out_dir, "output directory (default out/<scenario name>_freqresp)");
  freqresp->add_option("--stiffness", fr.stiffness, "organ stiffness values (N/m), comma-separated (default: the scenario's)")
      ->delimiter(',')
      ->check(number_in(1.0, 1e7));
  freqresp->add_option("--beta", fr.beta, "constant beta values, comma-separated (default: the scenario's initial beta)")
      ->delimiter(',')
      ->check(number_in(0.01, 1.0));
  freqresp->add_option("--cutoff", fr.cutoff_Hz, "G's cutoff values (Hz, all joints), comma-separated (default: the scenario's)")
      ->delimiter(',')
      ->check(number_in(0.1, 200.0));
  freqresp->add_option("--freqs", fr.frequencies_Hz, "the sine's frequencies (Hz), comma-separated (default 0.1-30 Hz, 19 of them)")
      ->delimiter(',')
      ->check(number_in(0.05, 200.0));
  freqresp->add_option("--amplitude-mm", amplitude_mm, "the sine's amplitude on the intended handle position, per direction (mm)")
      ->check(number_in(0.001, 5.0))
      ->capture_default_str();
  freqresp->add_option("--direction", direction, "the sine along the instrument (axial: the insertion), across it "
                                                 "(lateral: yaw and pitch) or all three")
      ->check(CLI::IsMember({"axial", "lateral", "all"}))
      ->capture_default_str();
  freqresp->add_flag("!--no-plots", fr_plots, "do not run gnuplot");
  freqresp->add_option("-j,--jobs", threads, "threads (default: all cores)")->check(CLI::Range(1, 1024));
  CLI::App* check = app.add_subcommand("check", "load a scenario and ask the passivity gate, without running it");
  add_common(check);
  BusOptions bus;
  std::string port_file, log_file;
  CLI::App* serve = app.add_subcommand(
      "serve", "simulated boards on a CAN bus, served over socketcand (TCP) for comanip-can; the boards come up to "
               "idle and wait for the host (the scenario's beta schedule is not applied)");
  add_common(serve);
  serve->add_option("--boards", bus.boards, "boards on the bus, nodes 1..N")->check(CLI::Range(1, 31))->capture_default_str();
  serve->add_option("--host", bus.host, "address to listen on")->capture_default_str();
  serve->add_option("--port", bus.port, "TCP port (0: any free port, printed)")->capture_default_str();
  serve->add_option("--port-file", port_file, "write the chosen port to this file once listening");
  serve->add_option("--log", log_file, "write every frame on the bus to FILE in candump's log format "
                                       "(`candump -l`), for `comanip-can decode FILE`");
  serve->add_option("--bus", bus.bus, "the bus name clients open")->capture_default_str();
  serve->add_option("--iface", bus.iface, "also attach to this SocketCAN interface (e.g. vcan0), where the kernel has AF_CAN");
  serve->add_flag("--realtime", bus.realtime, "pace simulated time to the wall clock (interactive use)");
  serve->add_option("--duration", bus.duration_s, "simulated seconds to run (0: until Ctrl-C)")
      ->check(CLI::Range(0.0, 1e7))
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : exit_code::kBadInput;
  }
  if (*run) return run_command(c, plots, plot_joint, board);
  if (*sweep) return sweep_command(c, grid, threads);
  if (*freqresp) {
    fr.amplitude_m = amplitude_mm * 1e-3;
    fr.direction = direction == "axial" ? SineDirection::kAxial
                   : direction == "lateral" ? SineDirection::kLateral : SineDirection::kAll;
    return freqresp_command(c, fr, threads, fr_plots);
  }
  if (*serve) return serve_command(c, bus, port_file, log_file);
  return check_command(c);
}
