#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "drivers/can/can_error.hpp"
#include "drivers/can/seqpacket_transport.hpp"
#include "drivers/can/socketcan_transport.hpp"

namespace grconv::can {
namespace {

using namespace std::chrono_literals;

struct Pair {
  Pair() {
    const auto fds = SeqpacketTransport::make_socketpair();
    a = std::make_unique<SeqpacketTransport>(fds[0], "a");
    b = std::make_unique<SeqpacketTransport>(fds[1], "b");
  }
  std::unique_ptr<SeqpacketTransport> a, b;
};

TEST(SeqpacketTransport, CarriesWholeFramesWithTimestamps) {
  Pair p;
  const ::can_frame sent = make_frame(0x181, {1, 2, 3, 4, 5, 6});
  const auto before = std::chrono::system_clock::now().time_since_epoch();
  p.a->send(sent);
  ::can_frame got{};
  RxInfo info;
  ASSERT_TRUE(p.b->receive(got, 100ms, &info));
  EXPECT_EQ(describe(got), describe(sent));
  const auto after = std::chrono::system_clock::now().time_since_epoch();
  EXPECT_GE(info.timestamp, std::chrono::duration_cast<std::chrono::nanoseconds>(before) - 1ms);
  EXPECT_LE(info.timestamp, std::chrono::duration_cast<std::chrono::nanoseconds>(after) + 1ms);
  EXPECT_EQ(p.a->stats().frames_sent, 1u);
  EXPECT_EQ(p.b->stats().frames_received, 1u);
}

TEST(SeqpacketTransport, ReceiveTimesOutOnTime) {
  Pair p;
  ::can_frame f{};
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(p.b->receive(f, 30ms));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 30ms);
  EXPECT_LT(waited, 200ms);
  EXPECT_FALSE(p.b->receive(f, 0ns)) << "a zero timeout polls";
}

TEST(SeqpacketTransport, PollFdBecomesReadable) {
  Pair p;
  pollfd pfd{p.b->poll_fd(), POLLIN, 0};
  EXPECT_EQ(::poll(&pfd, 1, 0), 0);
  p.a->send(make_frame(0x701, {0x05}));
  EXPECT_EQ(::poll(&pfd, 1, 100), 1);
  EXPECT_TRUE(pfd.revents & POLLIN);
}

TEST(SeqpacketTransport, KeepsFrameBoundariesAndOrder) {
  Pair p;
  for (std::uint8_t i = 0; i < 50; ++i) p.a->send(make_frame(0x200 + (i % 100), {i}));
  for (std::uint8_t i = 0; i < 50; ++i) {
    ::can_frame f{};
    ASSERT_TRUE(p.b->receive(f, 100ms));
    EXPECT_EQ(f.data[0], i);
    EXPECT_EQ(f.len, 1);
  }
}

TEST(SeqpacketTransport, SoftwareFiltersDropOtherFrames) {
  Pair p;
  const std::array<::can_filter, 1> only_heartbeats{function_code_filter(0x700)};
  p.b->set_filters(only_heartbeats);
  p.a->send(make_frame(0x181, {0, 0, 0, 0, 0, 0}));
  p.a->send(make_frame(0x705, {0x05}));
  ::can_frame f{};
  ASSERT_TRUE(p.b->receive(f, 100ms));
  EXPECT_EQ(f.can_id, 0x705u);
  EXPECT_EQ(p.b->stats().frames_filtered, 1u);
  const std::array<::can_filter, 1> bad{::can_filter{CAN_ERR_FLAG, 0}};
  EXPECT_THROW(p.b->set_filters(bad), CanError);
}

TEST(SeqpacketTransport, WrongSizedMessageIsMalformed) {
  Pair p;
  const unsigned char ten[10] = {};
  p.a->send_raw(ten, sizeof ten);
  const unsigned char big[72] = {};
  p.a->send_raw(big, sizeof big);
  ::can_frame f = make_frame(0x181, {1});
  f.len = 12;  // a 16-byte message that is not a classic frame
  p.a->send_raw(&f, sizeof f);
  for (int i = 0; i < 3; ++i) {
    ::can_frame got{};
    try {
      p.b->receive(got, 100ms);
      ADD_FAILURE() << "message " << i << " accepted";
    } catch (const CanError& e) {
      EXPECT_EQ(e.kind(), CanErrorKind::malformed_frame) << e.what();
    }
  }
  p.a->send(make_frame(0x181, {1}));
  ::can_frame ok{};
  EXPECT_TRUE(p.b->receive(ok, 100ms)) << "the bus stays usable after a bad message";
}

TEST(SeqpacketTransport, ErrorFramesBecomeTypedErrors) {
  Pair p;
  p.a->send_error_frame(make_bus_off_frame());
  p.a->send_error_frame(make_error_passive_frame(128, 0));
  ::can_frame lost{};
  lost.can_id = CAN_ERR_FLAG | CAN_ERR_LOSTARB;
  lost.len = CAN_ERR_DLC;
  p.a->send_error_frame(lost);
  p.a->send(make_frame(0x123, {}));
  ::can_frame f{};
  try {
    p.b->receive(f, 100ms);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::bus_off);
  }
  try {
    p.b->receive(f, 100ms);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::error_passive);
  }
  ASSERT_TRUE(p.b->receive(f, 100ms)) << "lost arbitration is counted and skipped";
  EXPECT_EQ(f.can_id, 0x123u);
  EXPECT_EQ(p.b->stats().error_frames, 3u);
  EXPECT_THROW(p.a->send(make_bus_off_frame()), CanError) << "send() refuses error frames";
}

TEST(SeqpacketTransport, ClosedPeerIsReported) {
  Pair p;
  p.a.reset();
  ::can_frame f{};
  try {
    p.b->receive(f, 100ms);
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::peer_closed);
  }
  try {
    p.b->send(make_frame(0x100, {}));
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::peer_closed);
  }
}

TEST(SeqpacketTransport, FullQueueTimesOutInsteadOfBlocking) {
  Pair p;
  int sent = 0;
  try {
    for (; sent < 1'000'000; ++sent) p.a->send(make_frame(0x100, {}), 5ms);
    FAIL() << "a socket buffer is not infinite";
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::timeout) << e.what();
  }
  EXPECT_GT(sent, 10);
}

TEST(SeqpacketTransport, RejectsANonSeqpacketFd) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
  EXPECT_THROW(SeqpacketTransport(sv[0], "stream"), CanError);
  ::close(sv[1]);
}

TEST(SeqpacketTransport, ListenAndConnectByAddress) {
  const std::string address = "@grconv-can-test-" + std::to_string(::getpid());
  SeqpacketListener listener(address);
  auto client = SeqpacketTransport::connect(address);
  auto server = listener.accept(1000ms);
  ASSERT_TRUE(server);
  client->send(make_frame(0x080, {}));
  ::can_frame f{};
  ASSERT_TRUE(server->receive(f, 100ms));
  EXPECT_EQ(f.can_id, 0x080u);
  try {
    SeqpacketTransport::connect("@grconv-can-nobody-listens");
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::no_such_interface);
  }
}

// ---- SocketCAN ----

std::string can_test_interface() {
  const char* env = std::getenv("CAN_TEST_IF");
  return env && *env ? env : "vcan0";
}

// The interface's MTU as the kernel reports it: CANFD_MTU when it carries CAN FD frames, CAN_MTU when not;
// -1 when it cannot be asked.
int interface_mtu(const std::string& name) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) return -1;
  ifreq ifr{};
  name.copy(ifr.ifr_name, IFNAMSIZ - 1);
  const int rc = ::ioctl(s, SIOCGIFMTU, &ifr);
  ::close(s);
  return rc == 0 ? ifr.ifr_mtu : -1;
}

TEST(SocketCan, NoKernelSupportIsATypedError) {
  if (socketcan_supported()) GTEST_SKIP() << "this kernel has SocketCAN: the EAFNOSUPPORT path cannot be reached";
  try {
    SocketCanTransport t(can_test_interface());
    FAIL() << "opened a CAN socket on a kernel without CAN";
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::unsupported);
    EXPECT_NE(std::string(e.what()).find("Address family not supported"), std::string::npos) << e.what();
  }
}

TEST(SocketCan, BadInterfaceNamesAreRejectedBeforeAnySocket) {
  for (const char* name : {"", "a_name_longer_than_15", "can/0"}) {
    try {
      SocketCanTransport t(name);
      FAIL() << name;
    } catch (const CanError& e) {
      EXPECT_EQ(e.kind(), CanErrorKind::bad_argument) << e.what();
    }
  }
}

// The tests below need a kernel with CAN and a virtual interface (docs/can.md: modprobe vcan; ip link add dev
// vcan0 type vcan; ip link set up vcan0). Without them they are skipped, never passed.
class SocketCanLive : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!socketcan_supported()) GTEST_SKIP() << "kernel has no SocketCAN (socket(PF_CAN) fails: EAFNOSUPPORT)";
    try {
      probe_ = std::make_unique<SocketCanTransport>(can_test_interface());
    } catch (const CanError& e) {
      // Only a missing interface means "not here"; any other failure to open it is a failure.
      if (e.kind() != CanErrorKind::no_such_interface) throw;
      GTEST_SKIP() << "no CAN interface " << can_test_interface() << ": " << e.what();
    }
  }
  std::unique_ptr<SocketCanTransport> probe_;
};

TEST_F(SocketCanLive, UnknownInterfaceIsNamed) {
  try {
    SocketCanTransport t("nosuchcan9");
    FAIL();
  } catch (const CanError& e) {
    EXPECT_EQ(e.kind(), CanErrorKind::no_such_interface);
  }
}

TEST_F(SocketCanLive, TwoSocketsExchangeFramesWithTimestampsAndFilters) {
  SocketCanTransport tx(can_test_interface());
  SocketCanOptions opt;
  opt.filters = std::vector<::can_filter>{function_code_filter(0x180)};
  SocketCanTransport rx(can_test_interface(), opt);
  tx.send(make_frame(0x201, {1, 2}));  // filtered out by the kernel
  tx.send(make_frame(0x185, {1, 2, 3, 4, 5, 6}));
  ::can_frame f{};
  RxInfo info;
  ASSERT_TRUE(rx.receive(f, 200ms, &info));
  EXPECT_EQ(f.can_id, 0x185u);
  EXPECT_EQ(f.len, 6);
  EXPECT_GT(info.timestamp.count(), 0);
  EXPECT_FALSE(rx.receive(f, 20ms));
  pollfd pfd{rx.poll_fd(), POLLIN, 0};
  tx.send(make_frame(0x181, {0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(::poll(&pfd, 1, 200), 1);
}

TEST_F(SocketCanLive, CanFdWhenTheInterfaceHasIt) {
  // Asked of the kernel first, so that any error below is a failure, not a skip.
  const int mtu = interface_mtu(can_test_interface());
  if (mtu == int(CAN_MTU)) GTEST_SKIP() << can_test_interface() << " has no CAN FD (MTU 16)";
  ASSERT_EQ(mtu, int(CANFD_MTU)) << can_test_interface();
  SocketCanOptions opt;
  opt.fd_frames = true;
  SocketCanTransport a(can_test_interface(), opt);
  SocketCanTransport b(can_test_interface(), opt);
  ::canfd_frame f{};
  f.can_id = 0x123;
  f.len = 12;
  f.flags = CANFD_BRS;
  a.send_fd(f);
  ::canfd_frame g{};
  ASSERT_TRUE(b.receive_fd(g, 200ms));
  EXPECT_EQ(g.len, 12);
}

}  // namespace
}  // namespace grconv::can
