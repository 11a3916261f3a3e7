#include "host_tools/can/transport/socketcand_server.hpp"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <utility>

#include "host_tools/can/transport/posix_fd.hpp"
#include "host_tools/can/transport/socketcand_protocol.hpp"

namespace comanip::sim {
namespace {

namespace sc = host_can::socketcand;
using host_can::errno_text;
using host_can::monotonic_ms;
using host_can::UniqueFd;

constexpr std::size_t kReadPerPoll = 64 * 1024;  // per client per poll(): one client cannot starve the rest
constexpr int kLingerMs = 1000;                  // a refused client has this long to read why
// Replies to a client's own commands (`< ok >`, `< error … >`, `< echo >`) may go this far past the
// frame bound: a client that is merely slow keeps its connection; one that sends and never reads
// is dropped once they do not fit either.
constexpr std::size_t kReplySlack = 4096;

std::string peer_name(const sockaddr* addr, socklen_t len) {
  char host[NI_MAXHOST];
  char serv[NI_MAXSERV];
  if (::getnameinfo(addr, len, host, sizeof host, serv, sizeof serv, NI_NUMERICHOST | NI_NUMERICSERV) != 0) return "?";
  const std::string h = host;
  return (h.find(':') != std::string::npos ? "[" + h + "]" : h) + ":" + serv;
}

}  // namespace

struct SocketcandServer::Client {
  enum class State { kNoBus, kBcm, kRaw, kClosing };
  UniqueFd fd;
  State state = State::kNoBus;
  sc::StreamParser parser;
  std::string out;            // whole messages; out[0, sent) already written
  std::size_t sent = 0;
  std::int64_t hold_until_ms = 0;
  std::int64_t linger_until_ms = 0;
  bool shut_down = false;     // SHUT_WR done (closing)
  bool dead = false;
  SocketcandClientStats stats;

  std::size_t queued() const { return out.size() - sent; }
};

SocketcandServer::SocketcandServer(SocketcandServerOptions options) : options_(std::move(options)) {
  const std::string where = options_.host + ":" + std::to_string(options_.port);
  if (!sc::valid_bus_name(options_.bus)) {
    throw std::runtime_error("socketcand server: '" + options_.bus + "' is not a bus name (1..16 characters, no spaces)");
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  const std::string port_text = std::to_string(options_.port);
  if (const int rc = ::getaddrinfo(options_.host.c_str(), port_text.c_str(), &hints, &found); rc != 0) {
    throw std::runtime_error("socketcand server: cannot resolve '" + options_.host + "': " + ::gai_strerror(rc));
  }
  UniqueFd fd(::socket(found->ai_family, found->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, found->ai_protocol));
  int err = fd.valid() ? 0 : errno;
  if (err == 0) {
    // A restarted simulator gets its port back at once, not after TIME_WAIT.
    const int on = 1;
    ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
    if (::bind(fd.get(), found->ai_addr, found->ai_addrlen) < 0 || ::listen(fd.get(), 16) < 0) err = errno;
  }
  ::freeaddrinfo(found);
  if (err != 0) {
    std::string hint;
    if (err == EADDRINUSE) hint = ": another comanip-sim or socketcand has it? choose another port, or 0 for any free one";
    if (err == EACCES) hint = ": ports under 1024 need privileges; choose one above, or 0 for any free one";
    throw std::runtime_error("socketcand server: cannot listen on " + where + ": " + errno_text(err) + hint);
  }
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  ::getsockname(fd.get(), reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = addr.ss_family == AF_INET6 ? ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port)
                                     : ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
  listen_fd_ = fd.release();
}

SocketcandServer::~SocketcandServer() {
  clients_.clear();
  UniqueFd closer(listen_fd_);
}

std::string SocketcandServer::address() const {
  const bool v6 = options_.host.find(':') != std::string::npos;
  return (v6 ? "[" + options_.host + "]" : options_.host) + ":" + std::to_string(port_);
}

std::size_t SocketcandServer::clients() const { return clients_.size(); }

std::vector<SocketcandClientStats> SocketcandServer::client_stats() const {
  std::vector<SocketcandClientStats> out;
  for (const auto& c : clients_) {
    SocketcandClientStats s = c->stats;
    s.raw = c->state == Client::State::kRaw;
    s.queued_bytes = c->queued();
    out.push_back(std::move(s));
  }
  return out;
}

std::uint64_t SocketcandServer::dropped_total() const {
  std::uint64_t n = dropped_gone_;
  for (const auto& c : clients_) n += c->stats.dropped;
  return n;
}

void SocketcandServer::poll(int timeout_ms, std::vector<can::CanFrame>& from_clients) {
  const std::int64_t now = monotonic_ms();
  std::int64_t wait = timeout_ms > 0 ? timeout_ms : 0;
  std::vector<pollfd> fds;
  fds.push_back({listen_fd_, POLLIN, 0});
  for (const auto& c : clients_) {
    const bool held = now < c->hold_until_ms;
    if (held && c->queued() > 0) wait = std::min(wait, c->hold_until_ms - now);
    if (c->state == Client::State::kClosing) wait = std::min(wait, std::max<std::int64_t>(0, c->linger_until_ms - now));
    const short events = static_cast<short>(POLLIN | (c->queued() > 0 && !held ? POLLOUT : 0));
    fds.push_back({c->fd.get(), events, 0});
  }
  // EINTR: nothing is reported ready and the flushes below still run; the caller polls again.
  ::poll(fds.data(), fds.size(), static_cast<int>(wait));

  for (std::size_t i = 0; i < clients_.size(); ++i) {
    if ((fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR)) != 0) read_client(*clients_[i], from_clients);
  }
  if ((fds[0].revents & POLLIN) != 0) accept_clients();
  for (auto& c : clients_) flush(*c);
  reap();
}

void SocketcandServer::accept_clients() {
  for (;;) {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    UniqueFd fd(::accept4(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd.valid()) {
      if (errno == EINTR || errno == ECONNABORTED) continue;
      return;  // EAGAIN: no more waiting; EMFILE and the like: try again at the next poll
    }
    if (clients_.size() >= options_.max_clients) {
      const std::string no = sc::format_error("too many clients (" + std::to_string(options_.max_clients) + ")");
      ::send(fd.get(), no.data(), no.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      continue;
    }
    const int on = 1;
    ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
    auto c = std::make_unique<Client>();
    c->fd = std::move(fd);
    c->stats.peer = peer_name(reinterpret_cast<const sockaddr*>(&addr), len);
    // The greeting alone, in one write: python-can 4.1 compares one recv() with "< hi >".
    queue(*c, std::string(sc::kHi), false);
    flush(*c);
    clients_.push_back(std::move(c));
  }
}

void SocketcandServer::read_client(Client& c, std::vector<can::CanFrame>& from_clients) {
  std::size_t total = 0;
  while (!c.dead && total < kReadPerPoll) {
    char buf[4096];
    const ssize_t n = ::recv(c.fd.get(), buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      total += static_cast<std::size_t>(n);
      if (c.state == Client::State::kClosing) continue;  // refused: its input no longer matters
      c.parser.feed(std::string_view(buf, static_cast<std::size_t>(n)));
      handle(c, from_clients);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return;
    // EOF or an error: the client went away; a message it left half-written is dropped with it.
    c.dead = true;
  }
}

void SocketcandServer::handle(Client& c, std::vector<can::CanFrame>& from_clients) {
  using State = Client::State;
  sc::Message m;
  while (c.state != State::kClosing && c.parser.next(m)) {
    if (m.kind == sc::Kind::kMalformed) {
      refuse(c, m.text, false);
      continue;
    }
    if (m.kind == sc::Kind::kEcho) {
      queue(c, std::string(sc::kEchoMessage), false);
      continue;
    }
    switch (c.state) {
      case State::kNoBus:
        if (m.kind == sc::Kind::kOpen) {
          if (m.bus == options_.bus) {
            queue(c, std::string(sc::kOk), false);
            c.state = State::kBcm;
          } else {
            refuse(c, "could not open bus " + m.bus + ": this simulated bus is " + options_.bus, true);
          }
        } else {
          refuse(c, "unknown command " + m.word + ": expected open " + options_.bus, false);
        }
        break;
      case State::kBcm:
      case State::kRaw:
        if (m.kind == sc::Kind::kSend) {
          if (m.extended) {
            refuse(c, "send " + m.word + ": extended identifier; this bus carries 11-bit identifiers only", false);
            break;
          }
          ++c.stats.frames_in;
          from_clients.push_back(m.frame);
          relay(c, m.frame);
        } else if (m.kind == sc::Kind::kRawMode) {
          queue(c, std::string(sc::kOk), false);
          flush(c);  // the `< ok >` goes now, alone; frames wait until the client has read it
          if (c.state != State::kRaw) c.hold_until_ms = monotonic_ms() + options_.rawmode_hold_ms;
          c.state = State::kRaw;
        } else if (m.kind == sc::Kind::kBcmMode) {
          queue(c, std::string(sc::kOk), false);
          c.state = State::kBcm;
        } else if (m.kind == sc::Kind::kOpen) {
          refuse(c, "a bus is already open", false);
        } else {
          refuse(c, "command " + m.word + " not supported by this server (raw mode and send only)", false);
        }
        break;
      case State::kClosing: break;
    }
  }
}

void SocketcandServer::refuse(Client& c, const std::string& why, bool close) {
  ++c.stats.refused;
  queue(c, sc::format_error(why), false);
  if (close) {
    c.state = Client::State::kClosing;
    c.linger_until_ms = monotonic_ms() + kLingerMs;
  }
}

void SocketcandServer::relay(const Client& from, const can::CanFrame& frame) {
  const std::string message = " " + sc::format_frame(frame, last_time_s_);
  for (auto& c : clients_) {
    if (c.get() != &from && c->state == Client::State::kRaw && queue(*c, message, true)) ++c->stats.frames_out;
  }
}

void SocketcandServer::broadcast(const can::CanFrame& frame, double time_s) {
  last_time_s_ = time_s;
  // The leading space: see the header (python-can 4.1 eats one character per read).
  const std::string message = " " + sc::format_frame(frame, time_s);
  for (auto& c : clients_) {
    if (c->state != Client::State::kRaw) continue;
    if (queue(*c, message, true)) ++c->stats.frames_out;
    flush(*c);
  }
  reap();
}

bool SocketcandServer::queue(Client& c, const std::string& message, bool droppable) {
  if (c.dead) return false;
  const std::size_t bound = options_.max_output_bytes + (droppable ? 0 : kReplySlack);
  if (c.queued() + message.size() > bound) {
    if (droppable) {
      ++c.stats.dropped;
    } else {
      c.dead = true;  // its replies do not fit either: it sends and never reads
    }
    return false;
  }
  if (c.sent > 0 && c.sent == c.out.size()) {
    c.out.clear();
    c.sent = 0;
  }
  c.out += message;
  return true;
}

void SocketcandServer::flush(Client& c) {
  if (c.dead) return;
  const std::int64_t now = monotonic_ms();
  if (c.state == Client::State::kClosing && now >= c.linger_until_ms) {
    c.dead = true;
    return;
  }
  if (now < c.hold_until_ms) return;
  while (c.queued() > 0) {
    const ssize_t n = ::send(c.fd.get(), c.out.data() + c.sent, c.queued(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) break;
    c.dead = true;  // EPIPE, ECONNRESET: gone
    return;
  }
  if (c.queued() == 0) {
    c.out.clear();
    c.sent = 0;
  } else if (c.sent > options_.max_output_bytes / 2) {
    c.out.erase(0, c.sent);  // keep the buffer's memory at about max_output_bytes
    c.sent = 0;
  }
  // A refused client: once it has the error, half-close so it reads it before EOF (closing with
  // its unread input would reset the connection and could destroy the error in flight).
  if (c.state == Client::State::kClosing && c.queued() == 0 && !c.shut_down) {
    ::shutdown(c.fd.get(), SHUT_WR);
    c.shut_down = true;
  }
}

void SocketcandServer::reap() {
  const auto gone = std::remove_if(clients_.begin(), clients_.end(), [this](const std::unique_ptr<Client>& c) {
    if (c->dead) dropped_gone_ += c->stats.dropped;
    return c->dead;
  });
  clients_.erase(gone, clients_.end());
}

}  // namespace comanip::sim
