#include "sim_host/bus/bus_simulation.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "host_tools/can/transport/socketcan_transport.hpp"
#include "sim_host/runner/exit_codes.hpp"
#include "sim_host/bus/sim_board.hpp"
#include "host_tools/can/transport/socketcand_server.hpp"

namespace comanip::sim {

BusReport run_bus(const Scenario& scenario, const BusOptions& options, const std::atomic<bool>& stop,
                  const std::function<void(const std::string& address)>& listening) {
  BusReport report;
  if (options.boards < 1 || options.boards > can::kMaxNode) {
    report.exit_code = exit_code::kBadInput;
    report.error = fmt::format("--boards {}: a bus carries nodes 1..{}", options.boards, can::kMaxNode);
    return report;
  }
  std::unique_ptr<SocketcandServer> server;
  try {
    SocketcandServerOptions so;
    so.host = options.host;
    so.port = options.port;
    so.bus = options.bus;
    server = std::make_unique<SocketcandServer>(so);
  } catch (const std::exception& e) {
    report.exit_code = exit_code::kBusUnavailable;
    report.error = e.what();
    return report;
  }
  std::unique_ptr<host_can::CanTransport> iface;
  if (!options.iface.empty()) {
    host_can::OpenResult r = host_can::open_socketcan(options.iface);
    if (r.error != host_can::OpenError::kNone) {
      report.exit_code = exit_code::kBusUnavailable;
      report.error = r.message;
      return report;
    }
    iface = std::move(r.transport);
  }

  std::vector<std::unique_ptr<SimBoard>> boards;
  for (int n = 1; n <= options.boards; ++n)
    boards.push_back(std::make_unique<SimBoard>(scenario, static_cast<std::uint8_t>(n)));
  listening(server->address());

  const double rate_Hz = static_cast<double>(scenario.law.config.control_rate_Hz);
  const int steps_per_round = std::max(1, static_cast<int>(rate_Hz / 1000.0 + 0.5));
  const double round_s = steps_per_round / rate_Hz;
  const double t0 = boards.front()->time_s();  // −0.5 s: the bring-up before the surgeon grasps
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<can::CanFrame> from_host;
  long round = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    const double t = boards.front()->time_s();
    if (options.duration_s > 0.0 && t + 0.5 * round_s >= options.duration_s) break;
    // Host frames in: serve the sockets (waiting for the wall clock in realtime mode).
    from_host.clear();
    int wait_ms = 0;
    if (options.realtime) {
      const double due_s = (t - t0);
      const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      if (due_s > wall_s) {
        wait_ms = static_cast<int>((due_s - wall_s) * 1000.0);
      } else {
        report.worst_lag_s = std::max(report.worst_lag_s, wall_s - due_s);
      }
    }
    server->poll(wait_ms, from_host);
    if (options.realtime && wait_ms > 0) {
      // poll returns early on socket activity: sleep off the rest of the round's wait.
      const double due_s = (t - t0);
      const auto until = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                     std::chrono::duration<double>(due_s));
      std::vector<can::CanFrame> more;
      while (std::chrono::steady_clock::now() < until) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
        server->poll(static_cast<int>(std::max<long>(0, left.count())), more);
        from_host.insert(from_host.end(), more.begin(), more.end());
        more.clear();
      }
    }
    if (iface) {
      host_can::StampedFrame sf;
      while (iface->receive(sf, 0) == host_can::TransportStatus::kOk) from_host.push_back(sf.frame);
    }
    report.frames_from_host += from_host.size();
    for (const can::CanFrame& f : from_host) {
      if (options.on_frame) options.on_frame(t - t0, f);
      for (auto& b : boards) b->receive(f);
    }

    // One round of simulated time; the boards' frames out as they are queued.
    for (int k = 0; k < steps_per_round; ++k) {
      for (auto& b : boards) {
        b->step();
        can::CanFrame f;
        while (b->pop_tx(f)) {
          server->broadcast(f, b->time_s());
          if (iface) iface->send(f);
          if (options.on_frame) options.on_frame(b->time_s() - t0, f);
          ++report.frames_to_host;
        }
      }
    }
    ++round;
  }
  // Let the last frames out.
  std::vector<can::CanFrame> ignored;
  server->poll(0, ignored);
  report.simulated_s = boards.front()->time_s();
  report.frames_dropped = server->dropped_total();
  for (const auto& b : boards) report.frames_dropped += b->node().counters().tx_dropped;
  (void)round;
  return report;
}

}  // namespace comanip::sim
