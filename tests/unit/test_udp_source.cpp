// UdpSource over real sockets on the loopback interface: the monterey capture is replayed
// datagram by datagram from a sender bound to 127.0.0.1; 127.0.0.2 plays a foreign host.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <ctime>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "test_support.hpp"
#include "tnr/drivers/pcap_source.hpp"
#include "tnr/drivers/udp_source.hpp"

namespace tnr::drivers {
namespace {

using std::chrono::milliseconds;
constexpr std::uint32_t kLoopback = 0x7F000001;   // 127.0.0.1
constexpr std::uint32_t kLoopback2 = 0x7F000002;  // 127.0.0.2: same interface, another "host"

// A plain BSD socket bound to `ip`: an independent sender, no Asio involved.
class Sender {
 public:
  explicit Sender(std::uint32_t ip) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(ip);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << std::strerror(errno);
  }
  ~Sender() { ::close(fd_); }
  Sender(const Sender&) = delete;
  Sender& operator=(const Sender&) = delete;
  bool send(std::uint16_t port, const std::uint8_t* data, std::size_t n) const {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(kLoopback);
    to.sin_port = htons(port);
    return ::sendto(fd_, data, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(n);
  }
  bool send(std::uint16_t port, std::size_t n, std::uint8_t fill) const {
    std::vector<std::uint8_t> b(n, fill);
    return send(port, b.data(), n);
  }

 private:
  int fd_;
};

std::unique_ptr<UdpSource> open_loopback(std::uint32_t sensor = kLoopback, bool position = true) {
  UdpSourceConfig config;
  config.sensor_ip = sensor;
  config.bind_ip = kLoopback;
  config.data_port = 0;  // free ports, chosen by the kernel: no clash with a parallel test
  config.position_port = 0;
  config.listen_position = position;
  UdpOpenResult r = UdpSource::open(config, "udp://test");
  EXPECT_NE(r.source, nullptr) << r.error;
  return std::move(r.source);
}

std::vector<LidarPacket> monterey_packets() {
  PcapOpenResult r = PcapSource::open(test::monterey_pcap().string(), {});
  std::vector<LidarPacket> packets;
  LidarPacket p;
  while (r.source && r.source->read(p, milliseconds(0)) == ReadStatus::Packet) packets.push_back(p);
  return packets;
}

double utc_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

TEST(UdpSource, MontereyOverLoopbackArrivesIdenticalAndInOrderWithoutAllocating) {
  const auto sent = monterey_packets();
  ASSERT_EQ(sent.size(), 3001u);
  auto source = open_loopback();
  ASSERT_NE(source, nullptr);
  ASSERT_NE(source->data_port(), 0);
  ASSERT_NE(source->position_port(), 0);
  EXPECT_GT(source->granted_receive_buffer_bytes(), 0);

  // The sender only calls sendto() and sleeps: it allocates nothing while the count runs.
  std::atomic<bool> sender_ok{true};
  const std::uint16_t data_port = source->data_port(), position_port = source->position_port();
  std::thread sender([&] {
    Sender s(kLoopback);
    for (std::size_t i = 0; i < sent.size(); ++i) {
      const LidarPacket& p = sent[i];
      if (!s.send(p.kind == LidarPacketKind::Data ? data_port : position_port, p.bytes.data(), p.size)) {
        sender_ok = false;
      }
      if (i % 32 == 31) std::this_thread::sleep_for(std::chrono::microseconds(300));  // ~55 MB/s
    }
  });

  std::vector<LidarPacket> received(sent.size());
  std::size_t n = 0;
  ReadStatus s = source->read(received[n], milliseconds(2000));
  if (s == ReadStatus::Packet) ++n;
  test::AllocationCounter allocations;
  while (n < received.size() && (s = source->read(received[n], milliseconds(2000))) == ReadStatus::Packet) ++n;
  const std::uint64_t allocated = allocations.count();
  sender.join();

  EXPECT_TRUE(sender_ok);
  EXPECT_EQ(allocated, 0u);
  ASSERT_EQ(n, sent.size()) << "last status " << to_string(s) << ", kernel drops " << source->kernel_drops();
  EXPECT_EQ(source->kernel_drops(), 0u);
  const double now = utc_now_s();
  // Each stream arrives identical and in order. Between the two sockets the send order is not
  // guaranteed: loopback queues a datagram on the sending CPU's backlog, so when the sender
  // moves between cores a packet can reach its socket after one sent later reached the other
  // (a NIC's receive queues, data and position being separate flows, can do the same); the
  // source merges the two by the stamps of what is queued, which is all a reader can see, and
  // consumers use each stream on its own (scans from data packets, time from position
  // packets). Nor are kernel receive stamps monotone: on this 2-vCPU VM, even idle, about one
  // run in five has a stamp 11-13.5 ms before its predecessor's in the same stream (they are
  // taken on whichever CPU queues the packet). So a stamp may step back, but only by less than
  // kStampSlack_s: a wrong clock or unit would be off by far more.
  constexpr double kStampSlack_s = 0.05;
  double last_data_stamp = 0.0, last_position_stamp = 0.0;
  std::vector<std::size_t> sent_data, sent_position;
  for (std::size_t i = 0; i < sent.size(); ++i)
    (sent[i].kind == LidarPacketKind::Data ? sent_data : sent_position).push_back(i);
  std::size_t next_data = 0, next_position = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const LidarPacket& b = received[i];
    const bool data = b.kind == LidarPacketKind::Data;
    auto& next = data ? next_data : next_position;
    const auto& of_kind = data ? sent_data : sent_position;
    ASSERT_LT(next, of_kind.size()) << i;
    const LidarPacket& a = sent[of_kind[next++]];
    ASSERT_EQ(a.size, b.size) << i;
    ASSERT_EQ(0, std::memcmp(a.bytes.data(), b.bytes.data(), a.size)) << i;
    ASSERT_EQ(b.source_ip, kLoopback);
    ASSERT_EQ(b.dest_ip, kLoopback);
    ASSERT_EQ(b.dest_port, a.kind == LidarPacketKind::Data ? data_port : position_port);
    double& last_stamp = data ? last_data_stamp : last_position_stamp;
    ASSERT_GT(b.stamp_s, last_stamp - kStampSlack_s) << i;
    last_stamp = std::max(last_stamp, b.stamp_s);
  }
  EXPECT_TRUE(source->kernel_timestamps());
  EXPECT_NEAR(received.front().stamp_s, now, 10.0);  // UTC seconds, not a monotonic clock
  const SourceCounters& c = source->counters();
  EXPECT_EQ(c.frames, 3001u);
  EXPECT_EQ(c.data_packets, 2702u);
  EXPECT_EQ(c.position_packets, 299u);
  EXPECT_EQ(c.foreign_sender + c.wrong_size, 0u);
}

TEST(UdpSource, ForeignSenderIsRejectedAndCounted) {
  auto source = open_loopback(kLoopback);
  Sender foreign(kLoopback2), sensor(kLoopback);
  ASSERT_TRUE(foreign.send(source->data_port(), 1206, 0xAA));
  ASSERT_TRUE(foreign.send(source->position_port(), 512, 0xAA));
  ASSERT_TRUE(sensor.send(source->data_port(), 1206, 0x55));
  LidarPacket p;
  ASSERT_EQ(source->read(p, milliseconds(1000)), ReadStatus::Packet);
  EXPECT_EQ(p.bytes[0], 0x55);
  EXPECT_EQ(p.source_ip, kLoopback);
  EXPECT_EQ(source->read(p, milliseconds(100)), ReadStatus::Timeout);
  EXPECT_EQ(source->counters().foreign_sender, 2u);
  EXPECT_EQ(source->counters().frames, 3u);
}

TEST(UdpSource, AnySenderWhenTheSensorAddressIsZero) {
  auto source = open_loopback(0);
  Sender other(kLoopback2);
  ASSERT_TRUE(other.send(source->data_port(), 1206, 0x11));
  LidarPacket p;
  ASSERT_EQ(source->read(p, milliseconds(1000)), ReadStatus::Packet);
  EXPECT_EQ(p.source_ip, kLoopback2);
  EXPECT_EQ(source->counters().foreign_sender, 0u);
}

TEST(UdpSource, SilentSensorTimesOutOnTime) {
  auto source = open_loopback();
  LidarPacket p;
  for (const int ms : {0, 150}) {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_EQ(source->read(p, milliseconds(ms)), ReadStatus::Timeout);
    const auto took = std::chrono::steady_clock::now() - start;
    EXPECT_GE(took, milliseconds(ms));
    EXPECT_LT(took, milliseconds(ms + 300));
  }
}

TEST(UdpSource, WrongSizesAreCountedAndDropped) {
  auto source = open_loopback();
  Sender sensor(kLoopback);
  ASSERT_TRUE(sensor.send(source->data_port(), 1000, 1));      // short
  ASSERT_TRUE(sensor.send(source->data_port(), 1400, 2));      // longer than the buffer: MSG_TRUNC
  ASSERT_TRUE(sensor.send(source->position_port(), 1206, 3));  // data size on the position port
  ASSERT_TRUE(sensor.send(source->position_port(), 512, 4));
  LidarPacket p;
  ASSERT_EQ(source->read(p, milliseconds(1000)), ReadStatus::Packet);
  EXPECT_EQ(p.kind, LidarPacketKind::Position);
  EXPECT_EQ(p.size, 512);
  EXPECT_EQ(p.bytes[0], 4);
  EXPECT_EQ(source->read(p, milliseconds(50)), ReadStatus::Timeout);
  EXPECT_EQ(source->counters().wrong_size, 3u);
  EXPECT_EQ(source->counters().position_packets, 1u);
}

TEST(UdpSource, PositionSocketCanBeLeftOut) {
  auto source = open_loopback(kLoopback, false);
  EXPECT_EQ(source->position_port(), 0);
  Sender sensor(kLoopback);
  ASSERT_TRUE(sensor.send(source->data_port(), 1206, 7));
  LidarPacket p;
  ASSERT_EQ(source->read(p, milliseconds(1000)), ReadStatus::Packet);
  EXPECT_EQ(p.kind, LidarPacketKind::Data);
}

// ---- open_lidar_source with udp:// ----

std::uint16_t free_port() {
  auto probe = open_loopback(kLoopback, false);
  return probe->data_port();  // closed again when `probe` goes; reused right away below
}

TEST(OpenLidarSource, UdpUriWithQuery) {
  const std::uint16_t port = free_port();
  const std::string uri =
      "udp://127.0.0.1:" + std::to_string(port) + "?bind=127.0.0.1&position_port=0&rcvbuf=262144";
  OpenResult r = open_lidar_source(uri, {});
  ASSERT_NE(r.source, nullptr) << r.error;
  EXPECT_EQ(r.source->uri(), uri);
  auto* udp = dynamic_cast<UdpSource*>(r.source.get());
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->data_port(), port);
  EXPECT_EQ(udp->position_port(), 0);
  EXPECT_EQ(udp->requested_receive_buffer_bytes(), 262144);
  EXPECT_GE(udp->granted_receive_buffer_bytes(), 262144);  // under rmem_max (4 MiB here), or forced
  Sender sensor(kLoopback);
  ASSERT_TRUE(sensor.send(port, 1206, 9));
  LidarPacket p;
  ASSERT_EQ(r.source->read(p, milliseconds(1000)), ReadStatus::Packet);
  EXPECT_EQ(p.bytes[0], 9);
}

TEST(OpenLidarSource, BadUdpUrisAreBadInputWithOneLine) {
  for (const char* uri : {"udp://", "udp://127.0.0.1", "udp://127.0.0.1:", "udp://127.0.0.1:0",
                          "udp://127.0.0.1:70000", "udp://127.0.0.1:2368x", "udp://lidar.local:2368",
                          "udp://:2368", "udp://127.0.0.1:2368?bind=nowhere", "udp://127.0.0.1:2368?colour=red",
                          "udp://127.0.0.1:2368?position_port=2368", "udp://127.0.0.1:2368?rcvbuf=0",
                          "udp://127.0.0.1:2368?rcvbuf=1&rcvbuf=2", "udp://127.0.0.1:2368?bind",
                          "udp://127.0.0.1:2368?position_port=-1"}) {
    const OpenResult r = open_lidar_source(uri, {});
    EXPECT_EQ(r.source, nullptr) << uri;
    EXPECT_TRUE(r.bad_input) << uri;
    EXPECT_NE(r.error.find(uri), std::string::npos) << r.error;
    EXPECT_EQ(r.error.find('\n'), std::string::npos) << r.error;
  }
}

TEST(OpenLidarSource, UnbindableAddressIsARuntimeFailure) {
  // 192.0.2.1 (TEST-NET-1) is on no interface of this host: bind fails, the URI is well formed.
  const OpenResult r = open_lidar_source("udp://192.0.2.1:2368?bind=192.0.2.1", {});
  EXPECT_EQ(r.source, nullptr);
  EXPECT_FALSE(r.bad_input);
  EXPECT_NE(r.error.find("bind"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace tnr::drivers
