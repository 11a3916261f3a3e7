#pragma once
// Simulated boards on one CAN bus, reached by the host over socketcand on TCP (and a SocketCAN
// interface as well where the kernel has one): what `comanip-sim serve` runs. Each board is a
// SimBoard (node 1, 2, …) with its own copy of the scenario's arm; the bus delivers every host
// frame to every board (each board's node filter keeps its own and the broadcasts) and every
// board frame to the host side.
//
// Time: the boards run in lockstep, one millisecond of simulated time (ten control periods) per
// round; frames from the host are delivered at the start of a round, so a request waits at most
// 1 ms of simulated time, about what a real bus and main loop add. Without `realtime` the rounds
// run as fast as the host can (the loop behaviour is still in simulated time); with it each round
// waits for the wall clock (interactive use, end-to-end tests against comanip-can), serving the
// sockets while it waits.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "host_tools/can/transport/can_transport.hpp"  // can::CanFrame
#include "sim_host/scenario/scenario.hpp"

namespace comanip::sim {

struct BusOptions {
  int boards = 1;                  // nodes 1..boards (at most 31)
  std::string host = "127.0.0.1";  // socketcand listen address
  std::uint16_t port = 29536;      // socketcand's usual port; 0: any free one
  std::string bus = "can0";        // the bus name clients open
  std::string iface;               // also attach to this SocketCAN interface ("": none)
  bool realtime = false;
  double duration_s = 0.0;         // simulated seconds from t = 0; 0: until stopped
  // Every frame on the bus, in bus order, with its time in simulated seconds since the bus
  // started (host frames when the boards receive them, at a round's start; the boards' as they
  // send them): what a candump on the bus would see (`serve --log`). Empty: none.
  std::function<void(double t_s, const can::CanFrame& f)> on_frame;
};

struct BusReport {
  int exit_code = 0;               // 0, or sim exit codes (bad input, output error)
  std::string error;
  double simulated_s = 0.0;
  std::uint64_t frames_from_host = 0;
  std::uint64_t frames_to_host = 0;
  std::uint64_t frames_dropped = 0;  // to slow clients (socketcand server) and boards' full queues
  double worst_lag_s = 0.0;          // realtime: how far simulated time fell behind the wall clock
};

// Runs until `stop` becomes true or the duration is simulated. `listening` is called once with
// the socketcand address ("127.0.0.1:29536") as soon as clients can connect.
BusReport run_bus(const Scenario& scenario, const BusOptions& options, const std::atomic<bool>& stop,
                  const std::function<void(const std::string& address)>& listening);

}  // namespace comanip::sim
