// SlcanUdpBus over real UDP on 127.0.0.1 (ephemeral ports only): a connect() bus (the robot
// PC) and a serve() bus (the MCU) exchange frames both ways; the server sees the slcand
// open / close sequence; a robot side started before the MCU side waits instead of failing;
// malformed text is counted and dropped; read and write allocate nothing once warm; and the
// real closed loop: the base driver on the robot side drives the firmware model on the MCU
// side over the socket.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>

#include "alloc_counter.hpp"
#include "tnr/drivers/base_driver.hpp"
#include "tnr/drivers/can_bus.hpp"
#include "tnr/drivers/slcan_udp_bus.hpp"
#include "can_test_frames.hpp"
#include "tnr/firmware_iface/base_firmware_model.hpp"

namespace tnr::drivers {
namespace {

using fw::can::Frame;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using test::kEff;
using test::same;
using test::utc_now_s;
using test::frame;
constexpr const char* kLoopback = "127.0.0.1";




double steady_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

std::unique_ptr<SlcanUdpBus> serve_any_port() {
  std::string error;
  auto bus = SlcanUdpBus::serve(kLoopback, 0, error);
  EXPECT_NE(bus, nullptr) << error;
  return bus;
}

std::unique_ptr<SlcanUdpBus> connect_to(std::uint16_t port) {
  std::string error;
  auto bus = SlcanUdpBus::connect(kLoopback, port, error);
  EXPECT_NE(bus, nullptr) << error;
  return bus;
}

// Reads until a frame arrives or `timeout` passes.
bool read_frame(CanBus& bus, TimedFrame& out, std::chrono::milliseconds timeout = 1000ms) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (bus.read(out, 10ms) == CanReadStatus::Frame) return true;
  }
  return false;
}

// Lets the bus take in what has arrived (control lines, malformed text) without a frame.
void drain(CanBus& bus, std::chrono::milliseconds for_how_long = 50ms) {
  TimedFrame f;
  const auto end = Clock::now() + for_how_long;
  while (Clock::now() < end) bus.read(f, 5ms);
}

// A bare UDP socket, to send the server text no well-behaved peer would.
class RawSender {
 public:
  explicit RawSender(std::uint16_t port) : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    ::inet_pton(AF_INET, kLoopback, &to.sin_addr);
    EXPECT_EQ(::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to), 0);
  }
  ~RawSender() { ::close(fd_); }
  void send(std::string_view text) {
    EXPECT_EQ(::send(fd_, text.data(), text.size(), 0), static_cast<ssize_t>(text.size()));
  }

 private:
  int fd_;
};

TEST(SlcanUdpBus, AConnectedBusAndAServedBusExchangeFramesBothWays) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  EXPECT_NE(server->port(), 0);
  auto client = connect_to(server->port());
  ASSERT_NE(client, nullptr);
  EXPECT_EQ(client->uri(), "slcan+udp://127.0.0.1:" + std::to_string(server->port()));
  EXPECT_EQ(server->uri(), "slcan+udp://127.0.0.1:" + std::to_string(server->port()));

  const Frame demand = frame(kEff | 0x02020482, {0xF9, 0x64, 0xF2, 0x02});
  ASSERT_TRUE(client->write(demand));
  TimedFrame got;
  ASSERT_TRUE(read_frame(*server, got));
  EXPECT_TRUE(same(got.frame, demand));
  EXPECT_NEAR(got.stamp_s, utc_now_s(), 5.0);  // the receive time, UTC
  EXPECT_TRUE(server->has_peer());

  const Frame feedback = frame(0x123, {1, 2, 3, 4, 5, 6, 7, 8});
  ASSERT_TRUE(server->write(feedback));
  ASSERT_TRUE(read_frame(*client, got));
  EXPECT_TRUE(same(got.frame, feedback));
  EXPECT_NEAR(got.stamp_s, utc_now_s(), 5.0);

  EXPECT_EQ(client->counters().frames_out, 1u);
  EXPECT_EQ(client->counters().frames_in, 1u);
  EXPECT_EQ(server->counters().frames_in, 1u);
  EXPECT_EQ(server->counters().frames_out, 1u);
  EXPECT_EQ(client->counters().malformed + server->counters().malformed, 0u);
  EXPECT_EQ(client->refused(), 0u);
}

TEST(SlcanUdpBus, TheServerSeesTheSlcandOpenSequenceAndTheCloseOnExit) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  EXPECT_FALSE(server->channel_open());
  auto client = connect_to(server->port());
  ASSERT_NE(client, nullptr);
  drain(*server);
  EXPECT_TRUE(server->channel_open());
  EXPECT_EQ(server->parser_counters().control, 3u);  // C, S8, O
  EXPECT_EQ(server->counters().frames_in, 0u);
  client.reset();
  drain(*server);
  EXPECT_FALSE(server->channel_open());
  EXPECT_EQ(server->parser_counters().control, 4u);
}

TEST(SlcanUdpBus, AClientStartedBeforeTheServerWaitsInsteadOfFailing) {
  std::uint16_t port = 0;
  {
    auto probe = serve_any_port();  // a port just free, so nothing listens on it now
    ASSERT_NE(probe, nullptr);
    port = probe->port();
  }
  auto client = connect_to(port);
  ASSERT_NE(client, nullptr);
  TimedFrame got;
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(client->read(got, 20ms), CanReadStatus::Timeout);
    EXPECT_TRUE(client->write(frame(0x100, {static_cast<std::uint8_t>(i)})));
  }
  EXPECT_GT(client->refused(), 0u);
  EXPECT_EQ(client->counters().write_failures, 0u);
  EXPECT_NE(client->message().find("refused"), std::string_view::npos) << client->message();

  // The MCU side comes up: it hears the frames and, once the retry is due, the open sequence.
  std::string error;
  auto server = SlcanUdpBus::serve(kLoopback, port, error);
  ASSERT_NE(server, nullptr) << error;
  const auto end = Clock::now() + 2s;
  std::uint64_t frames = 0;
  while (Clock::now() < end && !(server->channel_open() && frames > 0)) {
    client->write(frame(0x200, {}));
    if (server->read(got, 20ms) == CanReadStatus::Frame) ++frames;
  }
  EXPECT_GT(frames, 0u);
  EXPECT_TRUE(server->channel_open());
  ASSERT_TRUE(server->write(frame(0x300, {7})));
  ASSERT_TRUE(read_frame(*client, got));
  EXPECT_EQ(got.frame.can_id, 0x300u);
}

// `tnr base status` only reads: the repeated open sequence is what makes a late MCU side
// learn where to send.
TEST(SlcanUdpBus, AReadOnlyClientStartedEarlyIsHeardOnceTheServerComesUp) {
  std::uint16_t port = 0;
  {
    auto probe = serve_any_port();
    ASSERT_NE(probe, nullptr);
    port = probe->port();
  }
  auto client = connect_to(port);
  ASSERT_NE(client, nullptr);
  TimedFrame got;
  EXPECT_EQ(client->read(got, 50ms), CanReadStatus::Timeout);
  EXPECT_GT(client->refused(), 0u);
  std::string error;
  auto server = SlcanUdpBus::serve(kLoopback, port, error);
  ASSERT_NE(server, nullptr) << error;
  const auto end = Clock::now() + 2s;
  while (Clock::now() < end && !server->channel_open()) {
    EXPECT_EQ(client->read(got, 100ms), CanReadStatus::Timeout);  // long reads still retry on time
    server->read(got, 0ms);
  }
  EXPECT_TRUE(server->has_peer());
  EXPECT_TRUE(server->channel_open());
  EXPECT_EQ(client->counters().frames_out, 0u);  // it sent no frame, only the slcand sequence
}

TEST(SlcanUdpBus, AMalformedDatagramIsCountedAndDropped) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  RawSender raw(server->port());
  raw.send("tXYZ0\r");
  raw.send("t12\rt1230\r");  // a bad line, then a good one in the same datagram
  TimedFrame got;
  ASSERT_TRUE(read_frame(*server, got));
  EXPECT_EQ(got.frame.can_id, 0x123u);
  EXPECT_EQ(server->counters().malformed, 2u);
  EXPECT_NE(server->message().find("malformed slcan line 't12'"), std::string_view::npos) << server->message();
  // A line cut across two datagrams is one frame.
  raw.send("T12AB");
  raw.send("CDEF1FF\r");
  ASSERT_TRUE(read_frame(*server, got));
  EXPECT_TRUE(same(got.frame, frame(kEff | 0x12ABCDEF, {0xFF})));
  EXPECT_EQ(server->counters().malformed, 2u);
  EXPECT_EQ(server->counters().frames_in, 2u);
}

TEST(SlcanUdpBus, WritesThatCannotBeSentAreRefusedAndCounted) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  EXPECT_FALSE(server->write(frame(0x100, {})));  // no peer has spoken yet
  EXPECT_EQ(server->counters().write_failures, 1u);
  EXPECT_NE(server->message().find("no peer"), std::string_view::npos);
  auto client = connect_to(server->port());
  ASSERT_NE(client, nullptr);
  EXPECT_FALSE(client->write(frame(fw::can::kErrFlag | 0x40, {0, 0, 0, 0, 0, 0, 0, 0})));  // no slcan text
  EXPECT_EQ(client->counters().write_failures, 1u);
  EXPECT_EQ(client->counters().frames_out, 0u);
}

TEST(SlcanUdpBus, TheServerAnswersTheNewestSender) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  auto first = connect_to(server->port());
  ASSERT_NE(first, nullptr);
  drain(*server);
  auto second = connect_to(server->port());
  ASSERT_NE(second, nullptr);
  drain(*server);
  EXPECT_EQ(server->peer_changes(), 1u);
  ASSERT_TRUE(server->write(frame(0x321, {})));
  TimedFrame got;
  ASSERT_TRUE(read_frame(*second, got));
  EXPECT_EQ(got.frame.can_id, 0x321u);
  EXPECT_EQ(first->read(got, 50ms), CanReadStatus::Timeout);
}

TEST(SlcanUdpBus, TheUriOpensAConnectedBusAndItsFiltersApplyOnRead) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  CanBusOptions options;
  options.filters.push_back({kEff | 0x100, fw::can::kEffMask | kEff});
  CanOpenResult r = open_can_bus("slcan+udp://127.0.0.1:" + std::to_string(server->port()), options);
  ASSERT_NE(r.bus, nullptr) << r.error;
  drain(*server);  // learns the peer from the open sequence
  ASSERT_TRUE(server->write(frame(kEff | 0x200, {1})));
  ASSERT_TRUE(server->write(frame(kEff | 0x100, {2})));
  TimedFrame got;
  ASSERT_TRUE(read_frame(*r.bus, got));
  EXPECT_EQ(got.frame.can_id, kEff | 0x100u);
  auto* bus = dynamic_cast<SlcanUdpBus*>(r.bus.get());
  ASSERT_NE(bus, nullptr);
  EXPECT_EQ(bus->filtered(), 1u);
  EXPECT_EQ(bus->counters().frames_in, 1u);
}

TEST(SlcanUdpBus, BadSlcanUrisAreRefusedAsBadInputWithOneLine) {
  for (const char* uri : {"slcan+udp://", "slcan+udp://192.168.131.2", "slcan+udp://:11412", "slcan+udp://1.2.3.4:",
                          "slcan+udp://1.2.3.4:0", "slcan+udp://1.2.3.4:65536", "slcan+udp://1.2.3.4:12x",
                          "slcan+udp://1.2.3.4:-1", "slcan+udp://[::1]:11412", "slcan+udp://1.2.3.4:11412?foo=1",
                          "slcan+udp://1.2.3.4:11412?local_port=70000"}) {
    CanOpenResult r = open_can_bus(uri, {});
    EXPECT_EQ(r.bus, nullptr) << uri;
    EXPECT_TRUE(r.bad_input) << uri;
    EXPECT_NE(r.error.find(uri), std::string::npos) << r.error;
    EXPECT_EQ(r.error.find('\n'), std::string::npos) << uri;
  }
  std::string error;
  EXPECT_EQ(SlcanUdpBus::connect("no-such-host.invalid", 11412, error), nullptr);
  EXPECT_NE(error.find("cannot resolve"), std::string::npos) << error;
}

TEST(SlcanUdpBus, TheLocalPortCanBeFixedAsClearpathsSocatBindsIt) {
  std::uint16_t fixed = 0;
  {
    auto probe = serve_any_port();
    ASSERT_NE(probe, nullptr);
    fixed = probe->port();
  }
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  CanOpenResult r = open_can_bus(
      "slcan+udp://127.0.0.1:" + std::to_string(server->port()) + "?local_port=" + std::to_string(fixed), {});
  ASSERT_NE(r.bus, nullptr) << r.error;
  EXPECT_EQ(dynamic_cast<SlcanUdpBus&>(*r.bus).port(), fixed);
}

TEST(SlcanUdpBus, ReadAndWriteAllocateNothingOnceWarm) {
  auto server = serve_any_port();
  ASSERT_NE(server, nullptr);
  auto client = connect_to(server->port());
  ASSERT_NE(client, nullptr);
  TimedFrame got;
  const Frame f = frame(kEff | 0x1ABCDEF0, {1, 2, 3, 4, 5, 6, 7, 8});
  auto exchange = [&](int n) {
    int ok = 0;
    for (int i = 0; i < n; ++i) {
      ok += client->write(f) ? 1 : 0;
      ok += server->read(got, 1000ms) == CanReadStatus::Frame ? 1 : 0;
      ok += server->write(f) ? 1 : 0;
      ok += client->read(got, 1000ms) == CanReadStatus::Frame ? 1 : 0;
    }
    return ok;
  };
  ASSERT_EQ(exchange(10), 40);
  tnr::test::AllocationCounter allocations;
  const int ok = exchange(200);
  const std::uint64_t count = allocations.count();
  EXPECT_EQ(ok, 800);
  EXPECT_EQ(count, 0u);
}

// The robot PC's base driver (Lynx, the A300's protocol) and the MCU's firmware model, pumped
// in one thread on the real clock, meet only through the two UDP sockets.
TEST(SlcanUdpBus, TheBaseDriverDrivesTheFirmwareModelOverTheSocket) {
  auto mcu = serve_any_port();
  ASSERT_NE(mcu, nullptr);
  auto robot = connect_to(mcu->port());
  ASSERT_NE(robot, nullptr);
  BaseDriverConfig driver_config;
  BaseDriver driver(driver_config);
  fw::BaseFirmwareModel model(fw::BaseModelConfig{});

  std::array<Frame, BaseDriver::kMaxFramesPerTick> out{};
  auto next_tick = Clock::now();
  auto pump = [&](double seconds, double v_m_s) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    TimedFrame f;
    while (Clock::now() < end) {
      while (mcu->read(f, 0ms) == CanReadStatus::Frame) model.receive(f.frame, steady_s());
      model.advance(steady_s());
      Frame reply;
      while (model.pop(reply)) mcu->write(reply);
      while (robot->read(f, 1ms) == CanReadStatus::Frame) driver.on_frame(f.frame, steady_s());
      if (Clock::now() >= next_tick) {
        const double t = steady_s();
        if (std::isfinite(v_m_s)) driver.command(v_m_s, 0.0, t);
        const std::size_t n = driver.tick(t, out);
        for (std::size_t i = 0; i < n; ++i) robot->write(out[i]);
        next_tick += 20ms;
      }
    }
  };
  bool resumed = false;
  for (int i = 0; i < 100 && !resumed; ++i) {
    pump(0.02, NAN);
    resumed = driver.resume(steady_s()) == ResumeStatus::Running;
  }
  ASSERT_TRUE(resumed) << "faults " << driver.status().faults;
  pump(1.5, 0.5);
  EXPECT_EQ(driver.status().state, BaseState::Running);
  const double wheel_rad_s = 0.5 / driver_config.geometry.wheel_radius_m;
  for (std::size_t w = 0; w < 4; ++w) EXPECT_NEAR(model.wheel_speed(w), wheel_rad_s, 0.05 * wheel_rad_s) << w;
  EXPECT_GT(driver.odometry().pose().x, 0.4);
  EXPECT_TRUE(mcu->channel_open());
  EXPECT_EQ(robot->counters().malformed + mcu->counters().malformed, 0u);
  EXPECT_EQ(robot->counters().write_failures, 0u);
  EXPECT_GT(robot->counters().frames_in, 1000u);  // 1.5 s of feedback and status from four nodes
}

}  // namespace
}  // namespace tnr::drivers
