// The SocketCAN backend's frame handling, driven through socketpair(AF_UNIX, SOCK_SEQPACKET)
// carrying `struct can_frame` records (this kernel has no AF_CAN, docs/can-transports.md), and open_socketcan's
// errors on whatever kernel runs the test.
#include "host_tools/can/transport/socketcan_transport.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

using comanip::can::CanFrame;
using comanip::host_can::OpenError;
using comanip::host_can::SocketCanTransport;
using comanip::host_can::StampedFrame;
using comanip::host_can::TransportStatus;
using comanip::host_can::UniqueFd;

namespace {

// The transport on one end, the test on the other.
struct Pair {
  UniqueFd peer;
  std::unique_ptr<SocketCanTransport> t;
  Pair() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0) << std::strerror(errno);
    peer.reset(sv[1]);
    t = std::make_unique<SocketCanTransport>(UniqueFd(sv[0]), "socketcan test");
  }
  void put(canid_t id, std::uint8_t len, std::uint8_t first = 0) const {
    can_frame cf{};
    cf.can_id = id;
    cf.len = len;
    for (int i = 0; i < 8; ++i) cf.data[i] = static_cast<std::uint8_t>(first + i);
    ASSERT_EQ(::send(peer.get(), &cf, sizeof cf, 0), static_cast<ssize_t>(sizeof cf));
  }
  void put_bytes(std::size_t n) const {
    std::string junk(n, '\x01');
    ASSERT_EQ(::send(peer.get(), junk.data(), junk.size(), 0), static_cast<ssize_t>(n));
  }
};

double now_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

bool kernel_has_af_can(int& err) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  err = errno;
  if (fd >= 0) ::close(fd);
  return fd >= 0;
}

}  // namespace

TEST(SocketCanFrames, SendWritesOneCanFrameRecord) {
  Pair p;
  CanFrame f;
  f.id = 0x041;
  f.len = 2;
  f.data = {0x01, 0x7B};
  ASSERT_EQ(p.t->send(f), TransportStatus::kOk) << p.t->last_error();
  can_frame cf{};
  ASSERT_EQ(::recv(p.peer.get(), &cf, sizeof cf, 0), static_cast<ssize_t>(sizeof cf));
  EXPECT_EQ(cf.can_id, 0x041u);  // no flags: a standard data frame
  EXPECT_EQ(cf.len, 2);
  EXPECT_EQ(cf.data[0], 0x01);
  EXPECT_EQ(cf.data[1], 0x7B);
  EXPECT_EQ(cf.data[2], 0x00);
  EXPECT_EQ(p.t->counters().sent, 1u);
  EXPECT_EQ(p.t->describe(), "socketcan test");
}

TEST(SocketCanFrames, ReceiveGivesFrameAndKernelTimestamp) {
  Pair p;
  const double before = now_s();
  p.put(0x7FF, 8, 0xA0);
  StampedFrame got;
  ASSERT_EQ(p.t->receive(got, 2000), TransportStatus::kOk) << p.t->last_error();
  const double after = now_s();
  EXPECT_EQ(got.frame.id, 0x7FF);
  EXPECT_EQ(got.frame.len, 8);
  EXPECT_EQ(got.frame.data[0], 0xA0);
  EXPECT_EQ(got.frame.data[7], 0xA7);
  // SO_TIMESTAMP's stamp (microseconds, CLOCK_REALTIME) lies between the two readings.
  EXPECT_GE(got.time_s, before - 1e-6);
  EXPECT_LE(got.time_s, after + 1e-6);
  EXPECT_EQ(p.t->counters().received, 1u);
}

TEST(SocketCanFrames, ForeignFramesAreSkippedAndCounted) {
  Pair p;
  p.put(0x123 | CAN_EFF_FLAG, 1);         // extended
  p.put(0x123 | CAN_RTR_FLAG, 0);         // remote
  p.put(CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8);  // error frame
  p.put(0x123, 9);                        // len > 8
  p.put_bytes(sizeof(canfd_frame));       // a CAN FD frame's size
  p.put_bytes(5);                         // not a frame at all
  p.put(0x042, 1, 0x55);                  // ours
  StampedFrame got;
  ASSERT_EQ(p.t->receive(got, 2000), TransportStatus::kOk) << p.t->last_error();
  EXPECT_EQ(got.frame.id, 0x042);
  EXPECT_EQ(got.frame.data[0], 0x55);
  const auto& c = p.t->counters();
  EXPECT_EQ(c.extended, 1u);
  EXPECT_EQ(c.remote, 1u);
  EXPECT_EQ(c.error_frames, 1u);
  EXPECT_EQ(c.too_long, 1u);
  EXPECT_EQ(c.wrong_size, 2u);
  EXPECT_EQ(p.t->skipped_frames(), 6u);
  EXPECT_EQ(p.t->receive(got, 0), TransportStatus::kTimeout);
}

TEST(SocketCanFrames, TimeoutWhenNothingComes) {
  Pair p;
  StampedFrame got;
  EXPECT_EQ(p.t->receive(got, 0), TransportStatus::kTimeout);
  EXPECT_EQ(p.t->receive(got, 20), TransportStatus::kTimeout);
  p.put(0x123, 9);  // only a frame it skips: still a timeout
  EXPECT_EQ(p.t->receive(got, 20), TransportStatus::kTimeout);
}

TEST(SocketCanFrames, SignalDuringWaitIsNotAnError) {
  Pair p;
  struct sigaction sa{};
  sa.sa_handler = [](int) {};
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns EINTR
  struct sigaction old{};
  ASSERT_EQ(::sigaction(SIGALRM, &sa, &old), 0);
  itimerval timer{};
  timer.it_value.tv_usec = 20000;
  ASSERT_EQ(::setitimer(ITIMER_REAL, &timer, nullptr), 0);
  StampedFrame got;
  EXPECT_EQ(p.t->receive(got, 300), TransportStatus::kTimeout) << p.t->last_error();
  ::sigaction(SIGALRM, &old, nullptr);
}

TEST(SocketCanFrames, SendRefusesWhatClassicStandardCanCannotCarry) {
  Pair p;
  CanFrame f;
  f.id = 0x800;
  EXPECT_EQ(p.t->send(f), TransportStatus::kError);
  EXPECT_NE(p.t->last_error().find("0x800"), std::string::npos) << p.t->last_error();
  EXPECT_NE(p.t->last_error().find("11-bit"), std::string::npos) << p.t->last_error();
  f.id = 0x100;
  f.len = 9;
  EXPECT_EQ(p.t->send(f), TransportStatus::kError);
  EXPECT_NE(p.t->last_error().find("length 9"), std::string::npos) << p.t->last_error();
  EXPECT_EQ(p.t->counters().sent, 0u);
}

TEST(SocketCanFrames, FullQueueIsReportedNotBlocking) {
  Pair p;
  p.t->set_send_retry_ms(0);
  CanFrame f;
  f.id = 0x060;
  f.len = 8;
  // Nobody reads the other end: the socket's queue fills (as a CAN interface's does when no node
  // acknowledges, ENOBUFS) and send() says so instead of blocking.
  TransportStatus s = TransportStatus::kOk;
  for (int i = 0; i < 1000000 && s == TransportStatus::kOk; ++i) s = p.t->send(f);
  EXPECT_EQ(s, TransportStatus::kError);
  EXPECT_NE(p.t->last_error().find("congested"), std::string::npos) << p.t->last_error();
  // Once the other end reads, frames go again.
  can_frame cf{};
  ASSERT_GT(::recv(p.peer.get(), &cf, sizeof cf, 0), 0);
  EXPECT_EQ(p.t->send(f), TransportStatus::kOk) << p.t->last_error();
}

TEST(SocketCanFrames, OtherEndClosing) {
  Pair p;
  p.peer.reset();
  StampedFrame got;
  EXPECT_EQ(p.t->receive(got, 1000), TransportStatus::kClosed);
  CanFrame f;
  f.id = 0x001;
  EXPECT_EQ(p.t->send(f), TransportStatus::kClosed);
  EXPECT_FALSE(p.t->last_error().empty());
}

TEST(SocketCanOpen, BadInterfaceNames) {
  EXPECT_EQ(comanip::host_can::open_socketcan("").error, OpenError::kNoSuchInterface);
  const auto r = comanip::host_can::open_socketcan("a_name_far_too_long_for_linux");
  EXPECT_EQ(r.error, OpenError::kNoSuchInterface);
  EXPECT_EQ(r.transport, nullptr);
}

TEST(SocketCanOpen, KernelWithoutAfCanSaysUseSocketcand) {
  int err = 0;
  if (kernel_has_af_can(err)) GTEST_SKIP() << "this kernel has AF_CAN: the no-SocketCAN message cannot be seen here";
  const auto r = comanip::host_can::open_socketcan("can0");
  EXPECT_EQ(r.error, OpenError::kNoCanSupport);
  EXPECT_EQ(r.transport, nullptr);
  EXPECT_NE(r.message.find("no SocketCAN (AF_CAN)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("--socketcand"), std::string::npos) << r.message;
}

TEST(SocketCanOpen, RealCanSocketOnMissingInterface) {
  int err = 0;
  if (!kernel_has_af_can(err)) {
    GTEST_SKIP() << "this kernel has no AF_CAN (socket(PF_CAN, SOCK_RAW, CAN_RAW): " << std::strerror(err)
                 << "): a real CAN socket cannot be opened here";
  }
  const auto r = comanip::host_can::open_socketcan("nosuchcan9");
  EXPECT_EQ(r.error, OpenError::kNoSuchInterface);
  EXPECT_NE(r.message.find("no CAN interface 'nosuchcan9'"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("ip link set nosuchcan9"), std::string::npos) << r.message;
}
