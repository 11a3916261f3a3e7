// The socketcand client transport against the simulated bus's server (sim_host/bus/) over real
// loopback TCP, and against hand-written misbehaving servers and clients. The server runs on its
// own thread here (in the simulator it is the simulation loop's), every call into it under a lock.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "host_tools/can/transport/socketcand_protocol.hpp"
#include "host_tools/can/transport/socketcand_transport.hpp"
#include "host_tools/can/transport/socketcand_server.hpp"

namespace sc = comanip::host_can::socketcand;
using comanip::can::CanFrame;
using comanip::host_can::CanTransport;
using comanip::host_can::open_socketcand;
using comanip::host_can::OpenError;
using comanip::host_can::SocketcandTransport;
using comanip::host_can::StampedFrame;
using comanip::host_can::TransportStatus;
using comanip::host_can::UniqueFd;
using comanip::sim::SocketcandServer;
using comanip::sim::SocketcandServerOptions;

namespace {

constexpr int kGenerousMs = 5000;  // only ever an upper bound: tests never wait for it to pass

CanFrame frame(std::uint16_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  for (const auto b : bytes) f.data[f.len++] = b;
  return f;
}

// The server, polled on a thread of its own; with() runs anything else on it under the lock.
class ServerThread {
 public:
  explicit ServerThread(SocketcandServerOptions o = {}) : server_(std::move(o)), thread_([this] { run(); }) {}
  ~ServerThread() {
    stop_ = true;
    thread_.join();
  }
  std::string address() const { return server_.address(); }
  template <class F>
  auto with(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(server_);
  }
  std::vector<CanFrame> frames() {
    std::lock_guard<std::mutex> lock(mutex_);
    return from_clients_;
  }
  // Waits (bounded) until pred(server) holds; true if it did.
  bool wait_for(const std::function<bool(SocketcandServer&)>& pred) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(kGenerousMs);
    while (std::chrono::steady_clock::now() < end) {
      if (with(pred)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  bool wait_frames(std::size_t n) {
    return wait_for([&](SocketcandServer&) { return from_clients_.size() >= n; });
  }

 private:
  void run() {
    while (!stop_) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        server_.poll(0, from_clients_);
      }
      // Outside the lock, so the test's thread gets its turn (a mutex is not fair).
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  SocketcandServer server_;
  std::mutex mutex_;
  std::vector<CanFrame> from_clients_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::unique_ptr<CanTransport> open_ok(const std::string& address, const std::string& bus = "can0") {
  auto r = open_socketcand(address, bus, kGenerousMs);
  EXPECT_EQ(r.error, OpenError::kNone) << r.message;
  return std::move(r.transport);
}

// A hand-driven TCP client: raw bytes, to misbehave on purpose.
class RawClient {
 public:
  explicit RawClient(std::uint16_t port, int rcvbuf = 0) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    if (rcvbuf > 0) ::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    timeval tv{kGenerousMs / 1000, 0};
    ::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd_.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
  }
  void say(std::string_view s) {
    ASSERT_EQ(::send(fd_.get(), s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size()));
  }
  // The next message (kind kMalformed with text "nothing" if none came in time or EOF).
  sc::Message next() {
    sc::Message m;
    while (!parser_.next(m)) {
      char buf[4096];
      const ssize_t n = ::recv(fd_.get(), buf, sizeof buf, 0);
      if (n <= 0) {
        eof_ = n == 0;
        m.kind = sc::Kind::kMalformed;
        m.text = "nothing";
        return m;
      }
      parser_.feed(std::string_view(buf, static_cast<std::size_t>(n)));
    }
    return m;
  }
  void handshake(const std::string& bus = "can0") {
    ASSERT_EQ(next().kind, sc::Kind::kHi);
    say(sc::format_open(bus));
    ASSERT_EQ(next().kind, sc::Kind::kOk);
    say(sc::kRawMode);
    ASSERT_EQ(next().kind, sc::Kind::kOk);
  }
  bool eof() const { return eof_; }
  const sc::StreamParser& parser() const { return parser_; }
  void close() { fd_.reset(); }
  int fd() const { return fd_.get(); }

 private:
  UniqueFd fd_;
  sc::StreamParser parser_;
  bool eof_ = false;
};

// A port nothing listens on: bound, then closed.
std::uint16_t free_port() {
  UniqueFd s(::socket(AF_INET, SOCK_STREAM, 0));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s.get(), reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

// A one-connection fake server that answers with a script: for each message the client sends (the
// first entry is sent on connect), the next entry is sent back. An empty entry: say nothing.
class FakeServer {
 public:
  explicit FakeServer(std::vector<std::string> script) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(::listen(fd_.get(), 1), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd_.get(), reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this, s = std::move(script)] {
      UniqueFd c(::accept(fd_.get(), nullptr, nullptr));
      sc::StreamParser p;
      for (std::size_t i = 0; i < s.size(); ++i) {
        if (!s[i].empty()) ::send(c.get(), s[i].data(), s[i].size(), MSG_NOSIGNAL);
        sc::Message m;
        while (!p.next(m)) {
          char buf[256];
          const ssize_t n = ::recv(c.get(), buf, sizeof buf, 0);
          if (n <= 0) return;
          p.feed(std::string_view(buf, static_cast<std::size_t>(n)));
        }
      }
    });
  }
  ~FakeServer() { thread_.join(); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  UniqueFd fd_;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

}  // namespace

TEST(SocketcandLoopback, HandshakeAndFramesBothWays) {
  ServerThread server;
  auto t = open_ok(server.address());
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->describe(), "socketcand " + server.address() + " bus can0");
  EXPECT_TRUE(server.wait_for([](SocketcandServer& s) { return s.clients() == 1 && s.client_stats()[0].raw; }));

  ASSERT_EQ(t->send(frame(0x041, {0x01, 0x2A})), TransportStatus::kOk) << t->last_error();
  ASSERT_TRUE(server.wait_frames(1));
  const auto in = server.frames();
  ASSERT_EQ(in.size(), 1u);
  EXPECT_EQ(in[0].id, 0x041);
  EXPECT_EQ(in[0].len, 2);
  EXPECT_EQ(in[0].data[1], 0x2A);

  server.with([](SocketcandServer& s) {
    s.broadcast(frame(0x044, {3, 0, 0, 0, 0x10, 0x27, 0, 0}), 12.345678);
    s.broadcast(frame(0x7FF, {}), 12.5);
    return 0;
  });
  StampedFrame got;
  ASSERT_EQ(t->receive(got, kGenerousMs), TransportStatus::kOk) << t->last_error();
  EXPECT_EQ(got.frame.id, 0x044);
  EXPECT_EQ(got.frame.len, 8);
  EXPECT_EQ(got.frame.data[4], 0x10);
  EXPECT_EQ(got.frame.data[5], 0x27);
  EXPECT_DOUBLE_EQ(got.time_s, 12.345678);  // the server's (simulated) time, as socketcand sends it
  ASSERT_EQ(t->receive(got, kGenerousMs), TransportStatus::kOk) << t->last_error();
  EXPECT_EQ(got.frame.id, 0x7FF);
  EXPECT_EQ(got.frame.len, 0);
  EXPECT_EQ(t->receive(got, 0), TransportStatus::kTimeout);
  EXPECT_EQ(t->skipped_frames(), 0u);
}

TEST(SocketcandLoopback, TwoClientsSeeEachOthersFramesNotTheirOwn) {
  ServerThread server;
  auto a = open_ok(server.address());
  auto b = open_ok(server.address());
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(server.wait_for([](SocketcandServer& s) {
    const auto st = s.client_stats();
    return st.size() == 2 && st[0].raw && st[1].raw;
  }));
  ASSERT_EQ(a->send(frame(0x001, {0x02, 0x07})), TransportStatus::kOk);
  StampedFrame got;
  ASSERT_EQ(b->receive(got, kGenerousMs), TransportStatus::kOk) << b->last_error();
  EXPECT_EQ(got.frame.id, 0x001);
  EXPECT_EQ(got.frame.data[1], 0x07);
  ASSERT_EQ(b->send(frame(0x002, {0x09})), TransportStatus::kOk);
  ASSERT_EQ(a->receive(got, kGenerousMs), TransportStatus::kOk) << a->last_error();
  EXPECT_EQ(got.frame.id, 0x002);  // a's own 0x001 never came back to it
  EXPECT_EQ(a->receive(got, 100), TransportStatus::kTimeout);
  EXPECT_EQ(b->receive(got, 0), TransportStatus::kTimeout);
  ASSERT_TRUE(server.wait_frames(2));
}

TEST(SocketcandLoopback, WrongBusIsRefused) {
  ServerThread server(SocketcandServerOptions{.bus = "vcan0"});
  const auto r = open_socketcand(server.address(), "can0", kGenerousMs);
  EXPECT_EQ(r.error, OpenError::kProtocol);
  EXPECT_EQ(r.transport, nullptr);
  EXPECT_NE(r.message.find("could not open bus can0"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("vcan0"), std::string::npos) << r.message;  // says which bus it serves
  EXPECT_TRUE(server.wait_for([](SocketcandServer& s) { return s.clients() == 0; }));
  EXPECT_NE(open_ok(server.address(), "vcan0"), nullptr);
}

TEST(SocketcandLoopback, ClientLeavingMidMessageOrMidHandshake) {
  ServerThread server;
  {
    RawClient c(server.with([](SocketcandServer& s) { return s.port(); }));
    c.handshake();
    c.say("< send 123 2 11");  // never finished
  }
  {
    RawClient c(server.with([](SocketcandServer& s) { return s.port(); }));
    ASSERT_EQ(c.next().kind, sc::Kind::kHi);
    c.say("< open ca");
  }
  EXPECT_TRUE(server.wait_for([](SocketcandServer& s) { return s.clients() == 0; }));
  EXPECT_TRUE(server.frames().empty());
  // The server carries on.
  auto t = open_ok(server.address());
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->send(frame(0x010, {})), TransportStatus::kOk);
  EXPECT_TRUE(server.wait_frames(1));
}

TEST(SocketcandLoopback, ServerRefusesWhatItCannotCarry) {
  ServerThread server;
  RawClient c(server.with([](SocketcandServer& s) { return s.port(); }));
  ASSERT_EQ(c.next().kind, sc::Kind::kHi);
  c.say("< rawmode >");  // before open
  EXPECT_EQ(c.next().kind, sc::Kind::kError);
  c.say("< echo >");
  EXPECT_EQ(c.next().kind, sc::Kind::kEcho);
  c.say("< open can0 >< rawmode >");  // two in one write
  EXPECT_EQ(c.next().kind, sc::Kind::kOk);
  EXPECT_EQ(c.next().kind, sc::Kind::kOk);
  c.say("< send 00000123 1 11 >");  // extended
  const auto ext = c.next();
  EXPECT_EQ(ext.kind, sc::Kind::kError);
  EXPECT_NE(ext.text.find("11-bit"), std::string::npos) << ext.text;
  c.say("< send 123 2 11 >");  // malformed
  EXPECT_EQ(c.next().kind, sc::Kind::kError);
  c.say("< subscribe 0 0 123 >");  // BCM command: not served
  EXPECT_EQ(c.next().kind, sc::Kind::kError);
  c.say("< send 123 1 ab >");
  ASSERT_TRUE(server.wait_frames(1));
  EXPECT_EQ(server.frames()[0].data[0], 0xAB);
  const auto st = server.with([](SocketcandServer& s) { return s.client_stats(); });
  ASSERT_EQ(st.size(), 1u);
  EXPECT_EQ(st[0].refused, 4u);
  EXPECT_EQ(st[0].frames_in, 1u);
}

TEST(SocketcandLoopback, StuckClientLosesFramesNotTheServer) {
  constexpr std::size_t kBuffer = 4096;
  ServerThread server(SocketcandServerOptions{.max_output_bytes = kBuffer});
  RawClient stuck(server.with([](SocketcandServer& s) { return s.port(); }), 4096);
  stuck.handshake();
  auto reader = open_ok(server.address());
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(server.wait_for([](SocketcandServer& s) { return s.clients() == 2; }));

  // Broadcast until the stuck client's buffer overflows (bounded: kernel buffers on loopback hold
  // a few MB at most), reading the other client as we go.
  std::uint64_t sent = 0;
  std::uint64_t reader_got = 0;
  bool dropping = false;
  StampedFrame got;
  while (!dropping && sent < 2000000) {
    server.with([&](SocketcandServer& s) {
      for (int i = 0; i < 100; ++i, ++sent) {
        s.broadcast(frame(0x061, {static_cast<std::uint8_t>(sent), static_cast<std::uint8_t>(sent >> 8),
                                  static_cast<std::uint8_t>(sent >> 16)}),
                    static_cast<double>(sent) * 1e-3);
      }
      for (const auto& st : s.client_stats()) {
        EXPECT_LE(st.queued_bytes, kBuffer);
        if (st.dropped > 0) dropping = true;
      }
      return 0;
    });
    while (reader->receive(got, 0) == TransportStatus::kOk) ++reader_got;
  }
  ASSERT_TRUE(dropping) << "no frame was dropped after " << sent << " frames";
  const auto st = server.with([](SocketcandServer& s) { return s.client_stats(); });
  ASSERT_EQ(st.size(), 2u);
  // The client that reads kept up (a few may be dropped on a busy machine); the stuck one lost many.
  std::uint64_t stuck_out = 0;
  std::uint64_t stuck_dropped = 0;
  for (const auto& s : st) {
    EXPECT_EQ(s.frames_out + s.dropped, sent);
    if (s.dropped > stuck_dropped) {
      stuck_dropped = s.dropped;
      stuck_out = s.frames_out;
    }
  }
  EXPECT_EQ(server.with([](SocketcandServer& s) { return s.dropped_total(); }), st[0].dropped + st[1].dropped);

  // What the stuck client does get, once it reads, is whole messages in order, every one it was
  // queued: frames are dropped whole, never cut.
  std::uint64_t n = 0;
  std::uint32_t last = 0;
  while (n < stuck_out) {
    const auto m = stuck.next();
    ASSERT_EQ(m.kind, sc::Kind::kFrame) << m.text << " after " << n;
    const auto byte = [&m](std::size_t i) { return static_cast<std::uint32_t>(m.frame.data[i]); };
    const std::uint32_t seq = byte(0) | (byte(1) << 8) | (byte(2) << 16);
    if (n > 0) {
      EXPECT_GT(seq, last);
    }
    last = seq;
    ++n;
  }
  EXPECT_EQ(stuck.parser().garbage_bytes(), 0u);
  EXPECT_EQ(stuck.parser().oversized(), 0u);
}

TEST(SocketcandLoopback, HandshakeRepliesComeAloneWhileTheBusIsBusy) {
  // python-can 4.1 compares one recv() with "< hi >", then "< ok >", then "< ok >": each must come
  // alone even while the board floods the bus. The hold after rawmode is made long here so that a
  // descheduled test thread cannot see the frames early.
  ServerThread server(SocketcandServerOptions{.rawmode_hold_ms = 1000});
  std::atomic<bool> stop{false};
  std::thread board([&] {
    for (std::uint8_t i = 0; !stop; ++i) {
      server.with([&](SocketcandServer& s) {
        s.broadcast(frame(0x060, {i}), 1.0);
        return 0;
      });
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  RawClient c(server.with([](SocketcandServer& s) { return s.port(); }));
  const auto one_read = [&] {
    char buf[256];
    const ssize_t n = ::recv(c.fd(), buf, sizeof buf, 0);
    return std::string(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  };
  EXPECT_EQ(one_read(), "< hi >");
  c.say("< open can0 >");
  EXPECT_EQ(one_read(), "< ok >");
  c.say("< rawmode >");
  EXPECT_EQ(one_read(), "< ok >");
  EXPECT_EQ(c.next().kind, sc::Kind::kFrame);  // after the hold, the flood
  stop = true;
  board.join();
}

TEST(SocketcandLoopback, ServerGoingAwayIsClosed) {
  auto server = std::make_unique<ServerThread>();
  auto t = open_ok(server->address());
  ASSERT_NE(t, nullptr);
  server.reset();
  StampedFrame got;
  EXPECT_EQ(t->receive(got, kGenerousMs), TransportStatus::kClosed);
  EXPECT_NE(t->last_error().find("closed"), std::string::npos) << t->last_error();
}

TEST(SocketcandOpen, ConnectRefused) {
  const std::string address = "127.0.0.1:" + std::to_string(free_port());
  const auto r = open_socketcand(address, "can0", kGenerousMs);
  EXPECT_EQ(r.error, OpenError::kConnectFailed);
  EXPECT_NE(r.message.find(address), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("ECONNREFUSED"), std::string::npos) << r.message;
}

TEST(SocketcandOpen, ConnectTimesOut) {
  // A listener whose backlog is full: the kernel drops further SYNs, so connect() never completes.
  UniqueFd listener(::socket(AF_INET, SOCK_STREAM, 0));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(listener.get(), 0), 0);
  socklen_t len = sizeof a;
  ::getsockname(listener.get(), reinterpret_cast<sockaddr*>(&a), &len);
  RawClient filler(ntohs(a.sin_port));
  const std::string address = "127.0.0.1:" + std::to_string(ntohs(a.sin_port));
  const auto r = open_socketcand(address, "can0", 200);
  EXPECT_EQ(r.error, OpenError::kConnectFailed) << r.message;
  EXPECT_NE(r.message.find("no answer within 200 ms"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(address), std::string::npos) << r.message;
}

TEST(SocketcandOpen, WrongGreeting) {
  FakeServer fake({"HTTP/1.0 400 Bad Request\r\n\r\n< hello >"});
  const auto r = open_socketcand(fake.address(), "can0", kGenerousMs);
  EXPECT_EQ(r.error, OpenError::kProtocol);
  EXPECT_NE(r.message.find("expected `< hi >`"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("< hello >"), std::string::npos) << r.message;
}

TEST(SocketcandOpen, NoGreetingWithinTheTimeout) {
  FakeServer fake({""});
  const auto r = open_socketcand(fake.address(), "can0", 100);
  EXPECT_EQ(r.error, OpenError::kProtocol);
  EXPECT_NE(r.message.find("no `< hi >`"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("100 ms"), std::string::npos) << r.message;
}

TEST(SocketcandOpen, RawModeRefused) {
  FakeServer fake({"< hi >", "< ok >", "< error rawmode not here >"});
  const auto r = open_socketcand(fake.address(), "can0", kGenerousMs);
  EXPECT_EQ(r.error, OpenError::kProtocol);
  EXPECT_NE(r.message.find("< rawmode >"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("rawmode not here"), std::string::npos) << r.message;
}

TEST(SocketcandOpen, FramesRightAfterTheHandshakeAreKept) {
  // A server that sends its first frame in the same segment as the rawmode `< ok >` (real
  // socketcand may): the transport keeps it.
  FakeServer fake({"< hi >", "< ok >", "< ok >< frame 045 1.000000 07 >", ""});
  auto t = open_ok(fake.address());
  ASSERT_NE(t, nullptr);
  StampedFrame got;
  ASSERT_EQ(t->receive(got, kGenerousMs), TransportStatus::kOk) << t->last_error();
  EXPECT_EQ(got.frame.id, 0x045);
  EXPECT_EQ(got.frame.data[0], 0x07);
  ASSERT_EQ(t->send(frame(0x001, {})), TransportStatus::kOk);  // lets the fake server finish
}

TEST(SocketcandOpen, ForeignMessagesAreSkipped) {
  FakeServer fake({"< hi >", "< ok >",
                   "< ok >< frame 12345678 1.0 11 >< rtr 123 1.0 2 >< frame 123 x >< error 004 1.0 >"
                   "< frame 046 2.5 0102 >",
                   ""});
  auto t = open_ok(fake.address());
  ASSERT_NE(t, nullptr);
  StampedFrame got;
  ASSERT_EQ(t->receive(got, kGenerousMs), TransportStatus::kOk) << t->last_error();
  EXPECT_EQ(got.frame.id, 0x046);
  auto& c = dynamic_cast<SocketcandTransport&>(*t).counters();
  EXPECT_EQ(c.extended, 1u);
  EXPECT_EQ(c.other_frames, 1u);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_EQ(c.server_errors, 1u);
  EXPECT_EQ(c.last_server_error, "004 1.0");
  EXPECT_EQ(t->skipped_frames(), 3u);
  ASSERT_EQ(t->send(frame(0x001, {})), TransportStatus::kOk);
}

TEST(SocketcandOpen, BadAddresses) {
  for (const char* bad : {"nohost", "host:", ":29536", "127.0.0.1:0", "127.0.0.1:70000", "127.0.0.1:12x", "[::1",
                          "[::1]", "::1:29536", "no.such.host.invalid:29536"}) {
    const auto r = open_socketcand(bad, "can0", 100);
    EXPECT_EQ(r.error, OpenError::kBadAddress) << bad << ": " << r.message;
    EXPECT_FALSE(r.message.empty());
  }
  EXPECT_EQ(open_socketcand("127.0.0.1:29536", "bad bus", 100).error, OpenError::kBadAddress);
  std::string host;
  std::uint16_t port = 0;
  std::string why;
  ASSERT_TRUE(comanip::host_can::parse_host_port("[::1]:29536", host, port, why)) << why;
  EXPECT_EQ(host, "::1");
  EXPECT_EQ(port, 29536);
  ASSERT_TRUE(comanip::host_can::parse_host_port("localhost:1", host, port, why)) << why;
  EXPECT_EQ(host, "localhost");
  EXPECT_EQ(port, 1);
}

TEST(SocketcandServerSetup, PortInUseIsNamed) {
  SocketcandServer first;
  SocketcandServerOptions o;
  o.port = first.port();
  try {
    SocketcandServer second(o);
    FAIL() << "a second server on port " << o.port;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(o.port)), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("EADDRINUSE"), std::string::npos) << e.what();
  }
  EXPECT_NE(first.port(), 0);
}
