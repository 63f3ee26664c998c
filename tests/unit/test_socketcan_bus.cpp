// SocketCanBus over real descriptors: a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying 16-byte
// can_frame records between two threads (the same read/write code a CAN socket takes, with the
// filters applied in user space), and a real PF_CAN socket on vcan0 where the kernel has one.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "tnr/drivers/can_bus.hpp"
#include "tnr/drivers/socketcan_bus.hpp"
#include "can_test_frames.hpp"
#include "tnr/firmware_iface/can_error.hpp"

namespace tnr::drivers {
namespace {

using fw::can::Frame;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
using test::kEff;
using test::same;
using test::utc_now_s;
using test::frame;
using test::kRtr;
using test::kErr;
constexpr std::uint32_t kExactEff = fw::can::kEffMask | kEff | kRtr;  // mask for one exact extended id
constexpr std::uint32_t kExactSff = fw::can::kSffMask | kEff | kRtr;


Frame error_frame(std::uint32_t error_class) {
  Frame f = frame(kErr | error_class, {0, 0, 0, 0, 0, 0, 0, 0});
  return f;
}


// Both ends of a SOCK_SEQPACKET socketpair as buses; `raw_peer` keeps a duplicate of the
// writer's descriptor for tests that write odd records or close it behind the bus's back.
struct Pair {
  std::unique_ptr<SocketCanBus> reader, writer;
};

Pair make_pair(const CanBusOptions& reader_options = {}) {
  int fds[2];
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0) << std::strerror(errno);
  SocketCanOpenResult r = SocketCanBus::from_descriptor(fds[0], reader_options, "pair:reader");
  SocketCanOpenResult w = SocketCanBus::from_descriptor(fds[1], {}, "pair:writer");
  EXPECT_NE(r.bus, nullptr) << r.error;
  EXPECT_NE(w.bus, nullptr) << w.error;
  return {std::move(r.bus), std::move(w.bus)};
}

// Sends with retries: the writer's buffer may fill while the reader catches up.
bool send_all(SocketCanBus& bus, const std::vector<Frame>& frames) {
  for (const Frame& f : frames) {
    const auto give_up = Clock::now() + std::chrono::seconds(5);
    while (!bus.write(f)) {
      if (Clock::now() > give_up) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  return true;
}

std::vector<Frame> varied_frames(std::size_t n) {
  std::vector<Frame> frames;
  std::uint32_t x = 12345;
  for (std::size_t i = 0; i < n; ++i) {
    x = x * 1103515245u + 12345u;
    Frame f;
    switch (i % 4) {
      case 0: f.can_id = kEff | ((x >> 3) & fw::can::kEffMask); break;
      case 1: f.can_id = (x >> 5) & fw::can::kSffMask; break;
      case 2: f.can_id = kEff | kRtr | 0x02021540u; break;
      default: f.can_id = kEff | (0x7000u << 7 | 101u); break;
    }
    f.len = static_cast<std::uint8_t>(i % 9);
    for (int k = 0; k < f.len; ++k) f.data[k] = static_cast<std::uint8_t>(x >> (k * 3));
    if (f.len == 8 && i % 3 == 0) {
      f.len8_dlc = 12;
    }
    frames.push_back(f);
  }
  return frames;
}

TEST(SocketCanBus, FramesArriveIdenticalStampedAndInOrderAcrossThreadsWithoutAllocating) {
  Pair p = make_pair();
  ASSERT_TRUE(p.reader && p.writer);
  EXPECT_FALSE(p.reader->kernel_filtering());
  const std::vector<Frame> sent = varied_frames(5000);
  const double before = utc_now_s();
  std::atomic<bool> sender_ok{false};
  std::thread sender([&] { sender_ok = send_all(*p.writer, sent); });

  std::vector<TimedFrame> got(sent.size());
  std::size_t n = 0;
  CanReadStatus s = p.reader->read(got[n], milliseconds(2000));
  if (s == CanReadStatus::Frame) ++n;
  test::AllocationCounter allocations;
  while (n < got.size() && (s = p.reader->read(got[n], milliseconds(2000))) == CanReadStatus::Frame) ++n;
  const std::uint64_t allocated = allocations.count();
  sender.join();
  const double after = utc_now_s();
  std::printf("[          ] %zu frames through the socketpair in %.1f ms (%.0f frames/s, writer retrying on a full buffer)\n",
              n, (after - before) * 1e3, static_cast<double>(n) / (after - before));

  EXPECT_TRUE(sender_ok);
  EXPECT_EQ(allocated, 0u);
  ASSERT_EQ(n, sent.size()) << "last status " << to_string(s) << ": " << p.reader->message();
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_TRUE(same(got[i].frame, sent[i])) << "frame " << i;
    ASSERT_GE(got[i].stamp_s, before - 1e-3) << i;
    ASSERT_LE(got[i].stamp_s, after + 1e-3) << i;
    if (i > 0) {
      ASSERT_GE(got[i].stamp_s, got[i - 1].stamp_s) << i;
    }
  }
  EXPECT_EQ(p.reader->counters().frames_in, sent.size());
  EXPECT_EQ(p.writer->counters().frames_out, sent.size());
  EXPECT_EQ(p.reader->counters().malformed, 0u);
  // Unix sockets give SO_TIMESTAMPNS receive times like CAN sockets do.
  EXPECT_TRUE(p.reader->kernel_timestamps());
}

TEST(SocketCanBus, FiltersAndErrorClassesFollowTheKernelRuleInUserSpace) {
  CanBusOptions o;
  o.filters = {{kEff | 0x02020482u, kExactEff}, {0x123u, kExactSff}};
  o.error_frames = true;
  Pair p = make_pair(o);
  ASSERT_TRUE(p.reader && p.writer);
  const Frame sentinel = frame(0x123, {0xEE});
  const std::vector<Frame> frames = {
      frame(kEff | 0x02020482u, {1, 2, 3, 4}),  // exact extended match: passes
      frame(0x482u, {1}),                        // same low bits, standard: EFF in the mask rejects it
      frame(kEff | 0x02020483u),                 // another extended id
      frame(0x123u, {9}),                        // exact standard match: passes
      frame(kEff | 0x123u),                      // extended 0x123: rejected (EFF in the mask)
      frame(kRtr | 0x123u),                      // remote 0x123: rejected (RTR in the mask)
      error_frame(fw::can::kErrBusOff),          // error class asked for: passes
      error_frame(fw::can::kErrLostArbitration), // not in kCanErrorFrameMask: dropped
      sentinel,
  };
  ASSERT_TRUE(send_all(*p.writer, frames));
  std::vector<Frame> got;
  TimedFrame t;
  while (got.size() < 4 && p.reader->read(t, milliseconds(1000)) == CanReadStatus::Frame) got.push_back(t.frame);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_TRUE(same(got[0], frames[0]));
  EXPECT_TRUE(same(got[1], frames[3]));
  EXPECT_TRUE(same(got[2], frames[6]));
  EXPECT_TRUE(same(got[3], sentinel));
  EXPECT_EQ(p.reader->filtered(), 5u);
  EXPECT_EQ(p.reader->counters().error_frames, 1u);
  EXPECT_EQ(p.reader->read(t, milliseconds(0)), CanReadStatus::Timeout);
}

TEST(SocketCanBus, InvertedFilterAndErrorFramesOff) {
  CanBusOptions o;
  o.filters = {{0x100u | fw::can::kErrFlag /* CAN_INV_FILTER */, 0x700u}};  // everything outside 0x100..0x1FF
  o.error_frames = false;
  Pair p = make_pair(o);
  ASSERT_TRUE(p.reader && p.writer);
  ASSERT_TRUE(send_all(*p.writer, {frame(0x1AB), error_frame(fw::can::kErrBusOff), frame(0x2AB), frame(0x0FF)}));
  TimedFrame t;
  ASSERT_EQ(p.reader->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x2ABu);
  ASSERT_EQ(p.reader->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x0FFu);
  EXPECT_EQ(p.reader->read(t, milliseconds(0)), CanReadStatus::Timeout);
  EXPECT_EQ(p.reader->filtered(), 2u);
  EXPECT_EQ(p.reader->counters().error_frames, 0u);
}

TEST(SocketCanBus, ReadTimesOutOnASilentBus) {
  Pair p = make_pair();
  ASSERT_TRUE(p.reader && p.writer);
  TimedFrame t;
  const auto start = Clock::now();
  EXPECT_EQ(p.reader->read(t, milliseconds(80)), CanReadStatus::Timeout);
  const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  EXPECT_GE(waited_ms, 79.0);
  EXPECT_LT(waited_ms, 300.0);
  EXPECT_EQ(p.reader->read(t, milliseconds(0)), CanReadStatus::Timeout);
  // A frame sent from another thread while read() waits ends the wait early.
  std::thread late([&] {
    std::this_thread::sleep_for(milliseconds(30));
    p.writer->write(frame(0x321, {7}));
  });
  const auto start2 = Clock::now();
  EXPECT_EQ(p.reader->read(t, milliseconds(2000)), CanReadStatus::Frame);
  const double woke_ms = std::chrono::duration<double, std::milli>(Clock::now() - start2).count();
  late.join();
  EXPECT_EQ(t.frame.can_id, 0x321u);
  EXPECT_LT(woke_ms, 1000.0);
}

TEST(SocketCanBus, PeerCloseEndsTheStreamAfterQueuedFrames) {
  Pair p = make_pair();
  ASSERT_TRUE(p.reader && p.writer);
  ASSERT_TRUE(send_all(*p.writer, {frame(0x001), frame(0x002)}));
  p.writer.reset();  // closes the descriptor
  TimedFrame t;
  ASSERT_EQ(p.reader->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x001u);
  ASSERT_EQ(p.reader->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x002u);
  const auto start = Clock::now();
  EXPECT_EQ(p.reader->read(t, milliseconds(2000)), CanReadStatus::EndOfStream);
  EXPECT_LT(Clock::now() - start, milliseconds(500));  // noticed at once, not at the timeout
}

TEST(SocketCanBus, WriteToAPeerThatDoesNotReadFailsFastAndIsCounted) {
  Pair p = make_pair();
  ASSERT_TRUE(p.reader && p.writer);
  constexpr int kTries = 20000;
  int accepted = 0;
  double worst_us = 0;
  Frame f = frame(kEff, {1, 2, 3, 4, 5, 6, 7, 8});
  const auto start = Clock::now();
  test::AllocationCounter allocations;
  for (int i = 0; i < kTries; ++i) {
    f.can_id = kEff | static_cast<std::uint32_t>(i);
    const auto t0 = Clock::now();
    if (p.writer->write(f)) ++accepted;
    worst_us = std::max(worst_us, std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  const double total_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  EXPECT_EQ(allocations.count(), 0u);  // failing writes included
  const CanBusCounters& c = p.writer->counters();
  EXPECT_GT(accepted, 0);
  EXPECT_GT(c.write_failures, 0u);
  EXPECT_EQ(c.frames_out + c.write_failures, static_cast<std::uint64_t>(kTries));
  EXPECT_EQ(c.frames_out, static_cast<std::uint64_t>(accepted));
  EXPECT_NE(p.writer->message().find("write:"), std::string_view::npos);
  EXPECT_LT(total_ms, 2000.0);  // never blocked: a blocked write would hang here
  EXPECT_LT(worst_us, 50'000.0);
  std::printf("[          ] %d of %d writes accepted before the buffer filled; %.0f ms total, worst %.0f us\n",
              accepted, kTries, total_ms, worst_us);

  // What was accepted arrives; once drained, writes go through again.
  TimedFrame t;
  int read = 0;
  while (p.reader->read(t, milliseconds(0)) == CanReadStatus::Frame) ++read;
  EXPECT_EQ(read, accepted);
  EXPECT_TRUE(p.writer->write(frame(0x7FF)));
  ASSERT_EQ(p.reader->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x7FFu);
}

TEST(SocketCanBus, WriteAfterThePeerClosedFailsWithoutSigpipe) {
  Pair p = make_pair();
  ASSERT_TRUE(p.reader && p.writer);
  p.reader.reset();
  EXPECT_FALSE(p.writer->write(frame(0x100)));  // EPIPE, not a SIGPIPE that kills the test
  EXPECT_EQ(p.writer->counters().write_failures, 1u);
}

TEST(SocketCanBus, ARecordThatIsNotACanFrameIsCountedAndSkipped) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  SocketCanOpenResult r = SocketCanBus::from_descriptor(fds[0], {});
  ASSERT_NE(r.bus, nullptr) << r.error;
  const std::uint8_t short_record[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  std::uint8_t long_record[72] = {};
  const Frame good = frame(0x42, {0xAB});
  ASSERT_EQ(::send(fds[1], short_record, sizeof short_record, 0), 8);
  ASSERT_EQ(::send(fds[1], long_record, sizeof long_record, 0), 72);  // a CAN FD-sized record
  ASSERT_EQ(::send(fds[1], &good, sizeof good, 0), 16);
  TimedFrame t;
  ASSERT_EQ(r.bus->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_TRUE(same(t.frame, good));
  EXPECT_EQ(r.bus->counters().malformed, 2u);
  EXPECT_EQ(r.bus->counters().frames_in, 1u);
  ::close(fds[1]);
}

TEST(SocketCanBus, FromABadDescriptorFailsWithAReason) {
  SocketCanOpenResult r = SocketCanBus::from_descriptor(-1, {});
  EXPECT_EQ(r.bus, nullptr);
  EXPECT_FALSE(r.error.empty());
}

TEST(CanBusUri, BadUrisAreRefusedWithOneLine) {
  for (const char* uri : {"", "can://", "candump://", "udp://1.2.3.4:5", "can0", "can://has space",
                          "can://name-longer-than-15-chars"}) {
    CanOpenResult r = open_can_bus(uri, {});
    EXPECT_EQ(r.bus, nullptr) << uri;
    EXPECT_TRUE(r.bad_input) << uri;
    EXPECT_FALSE(r.error.empty()) << uri;
    EXPECT_EQ(r.error.find('\n'), std::string::npos) << uri;
  }
  CanBusOptions o;
  o.replay_speed = -1;
  EXPECT_TRUE(open_can_bus("candump://x.log", o).bad_input);
  EXPECT_STREQ(to_string(CanReadStatus::Frame), "frame");
  EXPECT_STREQ(to_string(CanReadStatus::Timeout), "timeout");
  EXPECT_STREQ(to_string(CanReadStatus::EndOfStream), "end of stream");
  EXPECT_STREQ(to_string(CanReadStatus::Error), "error");
}

// ---------------------------------------------------------------------------------------------
// A real PF_CAN socket. vcan0 is used when it exists; as root it is created where the kernel
// allows. This machine's kernel has no AF_CAN: the test then skips, saying so.

bool kernel_has_af_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

TEST(SocketCanBus, RealVcanSocketCarriesFramesBetweenTwoSockets) {
  if (!kernel_has_af_can()) {
    CanOpenResult r = open_can_bus("can://vcan0", {});
    EXPECT_EQ(r.bus, nullptr);
    EXPECT_NE(r.error.find("this kernel has no AF_CAN"), std::string::npos) << r.error;
    GTEST_SKIP() << "this kernel has no AF_CAN (socket(PF_CAN) fails): " << r.error;
  }
  CanOpenResult probe = open_can_bus("can://vcan0", {});
  if (!probe.bus && ::geteuid() == 0) {
    (void)std::system("ip link add dev vcan0 type vcan 2>/dev/null; ip link set up vcan0 2>/dev/null");
    probe = open_can_bus("can://vcan0", {});
  }
  if (!probe.bus) GTEST_SKIP() << "no vcan0 and it cannot be created here: " << probe.error;
  probe.bus.reset();

  CanBusOptions o;
  o.filters = {{kEff | 0x003035E5u, kExactEff}, {0x123u, kExactSff}};
  CanOpenResult rx = open_can_bus("can://vcan0", o);
  CanOpenResult tx = open_can_bus("can://vcan0", {});  // own frames are not received: two sockets
  ASSERT_NE(rx.bus, nullptr) << rx.error;
  ASSERT_NE(tx.bus, nullptr) << tx.error;
  auto* rx_socket = dynamic_cast<SocketCanBus*>(rx.bus.get());
  ASSERT_NE(rx_socket, nullptr);
  EXPECT_TRUE(rx_socket->kernel_filtering());
  TimedFrame t;
  while (rx.bus->read(t, milliseconds(0)) == CanReadStatus::Frame) {
  }  // whatever else is on the bus

  const Frame wanted = frame(kEff | 0x003035E5u, {0, 0, 0x80, 0x3F});
  const double before = utc_now_s();
  ASSERT_TRUE(tx.bus->write(frame(kEff | 0x003035E6u, {1})));  // filtered by the kernel
  ASSERT_TRUE(tx.bus->write(wanted));
  ASSERT_TRUE(tx.bus->write(frame(0x123u, {})));
  ASSERT_EQ(rx.bus->read(t, milliseconds(1000)), CanReadStatus::Frame) << rx.bus->message();
  EXPECT_TRUE(same(t.frame, wanted));
  EXPECT_TRUE(rx_socket->kernel_timestamps());
  EXPECT_GE(t.stamp_s, before - 1e-3);
  EXPECT_LE(t.stamp_s, utc_now_s() + 1e-3);
  ASSERT_EQ(rx.bus->read(t, milliseconds(1000)), CanReadStatus::Frame);
  EXPECT_EQ(t.frame.can_id, 0x123u);
  EXPECT_EQ(rx.bus->read(t, milliseconds(50)), CanReadStatus::Timeout);
  EXPECT_EQ(tx.bus->read(t, milliseconds(50)), CanReadStatus::Timeout);  // no own frames
}

}  // namespace
}  // namespace tnr::drivers
