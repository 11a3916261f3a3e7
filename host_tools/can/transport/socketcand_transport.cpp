#include "host_tools/can/transport/socketcand_transport.hpp"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdio>
#include <utility>

namespace comanip::host_can {
namespace {

namespace sc = socketcand;

enum class Io { kOk, kTimeout, kClosed, kError };

// Writes all of `data` unless the deadline passes first; `written` says how much went.
Io write_all(int fd, std::string_view data, std::int64_t deadline, std::size_t& written, int& err) {
  written = 0;
  while (written < data.size()) {
    const ssize_t n = ::send(fd, data.data() + written, data.size() - written, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    err = errno;
    if (n < 0 && err == EINTR) continue;
    if (n < 0 && err == EAGAIN) {
      const WaitResult w = wait_until(fd, POLLOUT, deadline);
      if (w == WaitResult::kTimeout) return Io::kTimeout;
      if (w == WaitResult::kError) {
        err = errno;
        return Io::kError;
      }
      continue;
    }
    return (err == EPIPE || err == ECONNRESET || err == ENOTCONN) ? Io::kClosed : Io::kError;
  }
  return Io::kOk;
}

// Waits until the deadline for bytes and feeds what came to the parser.
Io read_some(int fd, sc::StreamParser& parser, std::int64_t deadline, int& err) {
  for (;;) {
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      parser.feed(std::string_view(buf, static_cast<std::size_t>(n)));
      return Io::kOk;
    }
    if (n == 0) return Io::kClosed;
    err = errno;
    if (err == EINTR) continue;
    if (err != EAGAIN) return err == ECONNRESET ? Io::kClosed : Io::kError;
    const WaitResult w = wait_until(fd, POLLIN, deadline);
    if (w == WaitResult::kTimeout) return Io::kTimeout;
    if (w == WaitResult::kError) {
      err = errno;
      return Io::kError;
    }
  }
}

OpenResult open_error(OpenError error, std::string message) {
  OpenResult r;
  r.error = error;
  r.message = std::move(message);
  return r;
}

std::string quoted(const sc::Message& m) { return "`" + sc::printable(m.raw) + "`"; }

// One step of the handshake: wait for the reply to `after` (empty: the greeting) and check it.
struct Handshake {
  int fd;
  sc::StreamParser& parser;
  std::int64_t deadline;
  int timeout_ms;
  std::string where;  // "socketcand at 127.0.0.1:29536"

  // Empty on success, else the message for kProtocol.
  std::string expect(sc::Kind want, std::string_view want_text, std::string_view after) {
    const std::string context = after.empty() ? std::string("as its greeting") : "after `" + std::string(after) + "`";
    for (;;) {
      sc::Message m;
      if (parser.next(m)) {
        if (m.kind == want) return {};
        if (m.kind == sc::Kind::kError) {
          return where + " answered " + quoted(m) + " " + context + " (expected `" + std::string(want_text) + "`)";
        }
        return "expected `" + std::string(want_text) + "` from " + where + " " + context + ", got " + quoted(m) +
               (after.empty() ? ": is this a socketcand server?" : "");
      }
      int err = 0;
      switch (read_some(fd, parser, deadline, err)) {
        case Io::kOk: break;
        case Io::kTimeout:
          return "no `" + std::string(want_text) + "` from " + where + " " + context + " within " +
                 std::to_string(timeout_ms) + " ms" +
                 (parser.garbage_bytes() > 0 ? " (it sent bytes that are not socketcand messages)" : "") +
                 ": is this a socketcand server?";
        case Io::kClosed:
          return where + " closed the connection " + (after.empty() ? "before greeting" : context) +
                 " (expected `" + std::string(want_text) + "`)";
        case Io::kError: return "reading from " + where + ": " + errno_text(err);
      }
    }
  }

  std::string say(std::string_view message) {
    std::size_t written = 0;
    int err = 0;
    switch (write_all(fd, message, deadline, written, err)) {
      case Io::kOk: return {};
      case Io::kTimeout: return where + " did not take `" + std::string(message) + "` within " + std::to_string(timeout_ms) + " ms";
      case Io::kClosed: return where + " closed the connection before `" + std::string(message) + "`";
      case Io::kError: break;
    }
    return "writing `" + std::string(message) + "` to " + where + ": " + errno_text(err);
  }
};

}  // namespace

bool parse_host_port(const std::string& host_port, std::string& host, std::uint16_t& port, std::string& why) {
  const std::string example = " (expected HOST:PORT, e.g. 127.0.0.1:" + std::to_string(kSocketcandDefaultPort) + ")";
  std::string port_text;
  if (!host_port.empty() && host_port.front() == '[') {
    const auto close = host_port.find(']');
    if (close == std::string::npos || close + 1 >= host_port.size() || host_port[close + 1] != ':') {
      why = "'" + host_port + "' has no port after the bracketed address" + example;
      return false;
    }
    host = host_port.substr(1, close - 1);
    port_text = host_port.substr(close + 2);
  } else {
    const auto colon = host_port.rfind(':');
    if (colon == std::string::npos) {
      why = "'" + host_port + "' has no port" + example;
      return false;
    }
    host = host_port.substr(0, colon);
    port_text = host_port.substr(colon + 1);
    if (host.find(':') != std::string::npos) {
      why = "'" + host_port + "': write an IPv6 address in brackets, e.g. [::1]:" + std::to_string(kSocketcandDefaultPort);
      return false;
    }
  }
  if (host.empty()) {
    why = "'" + host_port + "' has no host" + example;
    return false;
  }
  unsigned long value = 0;
  bool digits = !port_text.empty() && port_text.size() <= 5;
  for (const char c : port_text) {
    if (c < '0' || c > '9') digits = false;
    else value = value * 10 + static_cast<unsigned long>(c - '0');
  }
  if (!digits || value == 0 || value > 65535) {
    why = "'" + port_text + "' is not a port (1..65535) in '" + host_port + "'" + example;
    return false;
  }
  port = static_cast<std::uint16_t>(value);
  return true;
}

OpenResult open_socketcand(const std::string& host_port, const std::string& bus, int timeout_ms) {
  std::string host;
  std::uint16_t port = 0;
  std::string why;
  if (!parse_host_port(host_port, host, port, why)) return open_error(OpenError::kBadAddress, why);
  if (!sc::valid_bus_name(bus)) {
    return open_error(OpenError::kBadAddress,
                      "'" + bus + "' is not a socketcand bus name (1..16 characters, no spaces, '<' or '>')");
  }
  const std::int64_t deadline = deadline_after(timeout_ms);
  const std::string where = "socketcand at " + host_port;

  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string port_text = std::to_string(port);
  if (const int rc = ::getaddrinfo(host.c_str(), port_text.c_str(), &hints, &found); rc != 0) {
    return open_error(OpenError::kBadAddress, "cannot resolve '" + host + "': " + ::gai_strerror(rc));
  }

  // Each address in turn (localhost may be ::1 then 127.0.0.1), the whole within the timeout.
  UniqueFd fd;
  std::string failure;
  for (addrinfo* a = found; a != nullptr && !fd.valid(); a = a->ai_next) {
    UniqueFd s(::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol));
    if (!s.valid()) {
      failure = "socket: " + errno_text(errno);
      continue;
    }
    int err = 0;
    if (::connect(s.get(), a->ai_addr, a->ai_addrlen) < 0) {
      err = errno;
      if (err == EINPROGRESS || err == EINTR) {
        short revents = 0;
        const WaitResult w = wait_until(s.get(), POLLOUT, deadline, &revents);
        if (w == WaitResult::kTimeout) {
          failure = "no answer within " + std::to_string(timeout_ms) + " ms (" + errno_text(ETIMEDOUT) + ")";
          break;  // the time is spent: no point trying further addresses
        }
        socklen_t len = sizeof err;
        if (w == WaitResult::kError) err = errno;
        else if (::getsockopt(s.get(), SOL_SOCKET, SO_ERROR, &err, &len) < 0) err = errno;
      }
    }
    if (err != 0) {
      failure = errno_text(err);
      continue;
    }
    fd = std::move(s);
  }
  ::freeaddrinfo(found);
  if (!fd.valid()) {
    return open_error(OpenError::kConnectFailed,
                      "cannot connect to " + where + ": " + failure +
                          "; is comanip-sim (or socketcand) running and listening on that address and port?");
  }
  // The protocol's messages are a few dozen bytes and the tool waits on replies: no Nagle delay.
  const int on = 1;
  ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);

  sc::StreamParser parser;
  Handshake h{fd.get(), parser, deadline, timeout_ms, where};
  std::string problem = h.expect(sc::Kind::kHi, sc::kHi, "");
  const std::string open = sc::format_open(bus);
  if (problem.empty()) problem = h.say(open);
  if (problem.empty()) problem = h.expect(sc::Kind::kOk, sc::kOk, open);
  if (problem.empty()) problem = h.say(sc::kRawMode);
  if (problem.empty()) problem = h.expect(sc::Kind::kOk, sc::kOk, sc::kRawMode);
  if (!problem.empty()) return open_error(OpenError::kProtocol, problem);

  OpenResult r;
  r.transport = std::make_unique<SocketcandTransport>(std::move(fd), "socketcand " + host_port + " bus " + bus,
                                                      std::move(parser), timeout_ms);
  return r;
}

SocketcandTransport::SocketcandTransport(UniqueFd fd, std::string description, socketcand::StreamParser parser,
                                         int send_timeout_ms)
    : fd_(std::move(fd)), description_(std::move(description)), parser_(std::move(parser)),
      send_timeout_ms_(send_timeout_ms) {
  set_nonblocking(fd_.get());
}

TransportStatus SocketcandTransport::fail(TransportStatus status, std::string message) {
  last_error_ = std::move(message);
  return status;
}

std::uint64_t SocketcandTransport::skipped_frames() const {
  return counters_.extended + counters_.other_frames + counters_.malformed;
}

TransportStatus SocketcandTransport::send(const can::CanFrame& frame) {
  if (frame.id > can::kMaxStandardId) {
    char id[16];
    std::snprintf(id, sizeof id, "0x%03X", static_cast<unsigned>(frame.id));
    return fail(TransportStatus::kError, std::string("not sent: id ") + id + " is over 0x7FF; the comanip bus uses 11-bit ids only");
  }
  if (frame.len > 8) {
    return fail(TransportStatus::kError, "not sent: length " + std::to_string(frame.len) + " is over 8 bytes (classic CAN)");
  }
  if (broken_) return fail(TransportStatus::kError, last_error_);
  const std::string message = sc::format_send(frame);
  std::size_t written = 0;
  int err = 0;
  switch (write_all(fd_.get(), message, deadline_after(send_timeout_ms_), written, err)) {
    case Io::kOk:
      ++counters_.sent;
      return TransportStatus::kOk;
    case Io::kTimeout:
      if (written == 0) {
        return fail(TransportStatus::kError, description_ + ": not sent, the server took nothing for " +
                                                 std::to_string(send_timeout_ms_) + " ms (is it stuck?)");
      }
      broken_ = true;  // half a message is on the wire: everything after it would be misread
      return fail(TransportStatus::kError, description_ + ": the server stopped reading in the middle of a message; "
                                                          "the connection is unusable, reopen it");
    case Io::kClosed: return fail(TransportStatus::kClosed, description_ + ": the server closed the connection");
    case Io::kError: break;
  }
  return fail(TransportStatus::kError, description_ + ": send failed: " + errno_text(err));
}

TransportStatus SocketcandTransport::receive(StampedFrame& out, int timeout_ms) {
  const std::int64_t deadline = deadline_after(timeout_ms);
  for (;;) {
    sc::Message m;
    while (parser_.next(m)) {
      switch (m.kind) {
        case sc::Kind::kFrame:
          if (m.extended) {
            ++counters_.extended;
            continue;
          }
          out.frame = m.frame;
          out.time_s = m.time_s;
          ++counters_.received;
          return TransportStatus::kOk;
        case sc::Kind::kError:
          ++counters_.server_errors;
          counters_.last_server_error = m.text;
          continue;
        case sc::Kind::kMalformed: ++counters_.malformed; continue;
        case sc::Kind::kUnknown:
          if (m.word == "rtr" || m.word == "fdframe") {
            ++counters_.other_frames;
            continue;
          }
          ++counters_.unexpected;
          continue;
        default: ++counters_.unexpected; continue;
      }
    }
    int err = 0;
    switch (read_some(fd_.get(), parser_, deadline, err)) {
      case Io::kOk: continue;
      case Io::kTimeout: return TransportStatus::kTimeout;
      case Io::kClosed: return fail(TransportStatus::kClosed, description_ + ": the server closed the connection");
      case Io::kError: return fail(TransportStatus::kError, description_ + ": receive failed: " + errno_text(err));
    }
  }
}

}  // namespace comanip::host_can
