// python-can's socketcand client (Debian's python3-can, 4.1) against SocketcandServer: runs
// python_can_client.py against a server on an ephemeral loopback port and plays the bus's other
// node: when the script's two frames arrive, it answers with a reply, an empty frame and a burst.
// Exit code: the script's (77 = skipped, python3-can missing), or 1 for a failure seen here.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "host_tools/can/transport/socketcand_server.hpp"

using comanip::can::CanFrame;

namespace {

constexpr int kBurst = 400;  // must match python_can_client.py
constexpr int kDeadlineS = 60;

CanFrame frame(std::uint16_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  for (const auto b : bytes) f.data[f.len++] = b;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s PYTHON SCRIPT\n", argv[0]);
    return 2;
  }
  comanip::sim::SocketcandServer server;
  const std::string port = std::to_string(server.port());
  std::fflush(stdout);
  const pid_t child = ::fork();
  if (child == 0) {
    ::execl(argv[1], argv[1], argv[2], "127.0.0.1", port.c_str(), "can0", static_cast<char*>(nullptr));
    std::perror("exec python");
    ::_exit(2);
  }
  if (child < 0) {
    std::perror("fork");
    return 1;
  }

  std::vector<CanFrame> from_clients;
  bool answered = false;
  int status = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(kDeadlineS);
  for (;;) {
    server.poll(5, from_clients);
    if (!answered && from_clients.size() >= 2) {
      const CanFrame& a = from_clients[0];
      const CanFrame& b = from_clients[1];
      if (a.id != 0x123 || a.len != 3 || a.data[0] != 1 || a.data[1] != 2 || a.data[2] != 0xAB || b.id != 0x125 ||
          b.len != 0) {
        std::fprintf(stderr, "FAILED: the frames from python-can are not 123#0102AB and 125#\n");
        ::kill(child, SIGKILL);
        ::waitpid(child, &status, 0);
        return 1;
      }
      server.broadcast(frame(0x124, {0xAB, 2, 1}), 1.5);
      server.broadcast(frame(0x126, {}), 1.6);
      for (int i = 0; i < kBurst; ++i) {
        server.broadcast(frame(0x200, {static_cast<std::uint8_t>(i & 0xFF), static_cast<std::uint8_t>(i >> 8), 0x55,
                                       0x55, 0x55, 0x55, 0x55, 0x55}),
                         2.0 + i * 1e-3);
      }
      answered = true;
    }
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (std::chrono::steady_clock::now() > end) {
      std::fprintf(stderr, "FAILED: the python-can client did not finish within %d s\n", kDeadlineS);
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return 1;
    }
  }
  if (!WIFEXITED(status)) {
    std::fprintf(stderr, "FAILED: the python-can client was killed by signal %d\n", WTERMSIG(status));
    return 1;
  }
  if (WEXITSTATUS(status) == 0 && server.dropped_total() != 0) {
    std::fprintf(stderr, "FAILED: the server dropped %llu frames for the python-can client\n",
                 static_cast<unsigned long long>(server.dropped_total()));
    return 1;
  }
  return WEXITSTATUS(status);
}
