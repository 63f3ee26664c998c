// `tnr record` end to end: the built binary records the monterey capture replayed over UDP on
// 127.0.0.1 by a sender thread here, filters a mixed capture, stops cleanly on SIGINT, reports
// a silent sensor, and refuses bad input with exit 2.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "capture_builder.hpp"
#include "test_support.hpp"
#include "tnr/drivers/pcap_source.hpp"

namespace tnr {
namespace {

using drivers::LidarPacket;
using drivers::LidarPacketKind;
using std::chrono::milliseconds;

// Recordings keep the ports the datagrams were sent to, so reading one back names them.
std::vector<LidarPacket> read_capture(const std::filesystem::path& file, std::uint16_t data_port = 2368,
                                      std::uint16_t position_port = 8308) {
  drivers::SourceOptions options;
  options.data_port = data_port;
  options.position_port = position_port;
  drivers::PcapOpenResult r = drivers::PcapSource::open(file.string(), options);
  EXPECT_NE(r.source, nullptr) << r.error;
  std::vector<LidarPacket> packets;
  LidarPacket p;
  while (r.source && r.source->read(p, milliseconds(0)) == drivers::ReadStatus::Packet) packets.push_back(p);
  return packets;
}

int udp_socket(const char* ip, std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  ::inet_pton(AF_INET, ip, &a.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// `n` distinct free UDP ports: all held at once while asking, so no two are the same.
std::vector<std::uint16_t> free_ports(int n) {
  std::vector<int> fds;
  std::vector<std::uint16_t> ports;
  for (int i = 0; i < n; ++i) {
    const int fd = udp_socket("127.0.0.1", 0);
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    fds.push_back(fd);
    ports.push_back(ntohs(a.sin_port));
  }
  for (const int fd : fds) ::close(fd);
  return ports;
}
std::uint16_t free_port() { return free_ports(1)[0]; }

// Waits until some process has bound UDP `port`, read from /proc/net/udp: probing by binding
// the port ourselves would race with, and could block, the very bind we wait for.
bool wait_until_bound(std::uint16_t port, milliseconds limit) {
  char needle[16];
  std::snprintf(needle, sizeof needle, ":%04X ", port);
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    std::istringstream table(test::read_text("/proc/net/udp"));
    std::string line;
    while (std::getline(table, line)) {
      // "  sl  local_address rem_address ...": the local address is the second field.
      std::istringstream fields(line);
      std::string slot, local;
      fields >> slot >> local;
      if ((local + " ").find(needle) != std::string::npos) return true;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }
  return false;
}

void send_to(int fd, std::uint16_t port, const std::uint8_t* data, std::size_t n) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port);
  ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  ::sendto(fd, data, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
}

using test::run_shell;

TEST(TnrRecord, RecordsTheMontereyCaptureReplayedOverUdp) {
  const auto sent = read_capture(test::monterey_pcap());
  ASSERT_EQ(sent.size(), 3001u);
  const auto ports = free_ports(2);
  const std::uint16_t data_port = ports[0], position_port = ports[1];
  test::TempDir tmp;
  const auto out = tmp / "rec.pcap";

  bool bound = false;
  std::thread sender([&] {
    bound = wait_until_bound(position_port, milliseconds(10000));  // tnr binds data, then position
    if (!bound) return;
    const int sensor = udp_socket("127.0.0.1", 0), foreign = udp_socket("127.0.0.2", 0);
    for (std::size_t i = 0; i < sent.size(); ++i) {
      const LidarPacket& p = sent[i];
      send_to(sensor, p.kind == LidarPacketKind::Data ? data_port : position_port, p.bytes.data(), p.size);
      if (i % 32 == 31) std::this_thread::sleep_for(std::chrono::microseconds(500));
      if (i % 1000 == 0) {
        send_to(foreign, data_port, p.bytes.data(), 1206);  // another host: not recorded
        send_to(sensor, data_port, p.bytes.data(), 1000);   // wrong size: not recorded
      }
    }
    ::close(sensor);
    ::close(foreign);
  });
  const std::string uri = "udp://127.0.0.1:" + std::to_string(data_port) +
                          "?bind=127.0.0.1&position_port=" + std::to_string(position_port);
  const auto r = test::run_tnr("record --lidar " + test::shell_quote(uri) + " --out " + test::shell_quote(out.string()) +
                               " --seconds 3 --json");
  sender.join();
  ASSERT_TRUE(bound) << "tnr never bound its sockets; stderr: " << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["records"], 3001);
  EXPECT_EQ(j["data_packets"], 2702);
  EXPECT_EQ(j["position_packets"], 299);
  EXPECT_EQ(j["foreign_sender"], 4);
  EXPECT_EQ(j["wrong_size"], 4);
  EXPECT_EQ(j["kernel_drops"], 0);
  EXPECT_GE(j["seconds"].get<double>(), 2.9);
  EXPECT_LT(j["seconds"].get<double>(), 6.0);

  const auto got = read_capture(out, data_port, position_port);
  ASSERT_EQ(got.size(), sent.size());
  // Each port's stream arrives complete and in order. Across the two sockets the kernel's
  // receive stamps decide, and on a loaded machine two datagrams sent microseconds apart to
  // different sockets may be stamped in either order, so the interleaving is not compared.
  for (const LidarPacketKind kind : {LidarPacketKind::Data, LidarPacketKind::Position}) {
    std::vector<const LidarPacket*> a, b;
    for (const auto& p : sent)
      if (p.kind == kind) a.push_back(&p);
    for (const auto& p : got)
      if (p.kind == kind) b.push_back(&p);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(0, std::memcmp(b[i]->bytes.data(), a[i]->bytes.data(), a[i]->size)) << i;
      ASSERT_EQ(b[i]->source_ip, 0x7F000001u) << i;
      ASSERT_EQ(b[i]->dest_port, kind == LidarPacketKind::Data ? data_port : position_port) << i;
    }
  }
}

TEST(TnrRecord, FiltersAMixedCaptureToLidarTraffic) {
  const auto lidar = read_capture(test::monterey_pcap());
  ASSERT_GE(lidar.size(), 200u);
  test::CaptureBuilder b(test::CaptureFormat::PcapNg);
  std::size_t kept = 0, other = 0;
  for (std::size_t i = 0; i < 200; ++i) {
    const LidarPacket& p = lidar[i];
    const auto ns = static_cast<std::uint64_t>(std::llround(p.stamp_s * 1e6)) * 1000;
    test::UdpSpec spec;
    spec.src_port = spec.dst_port = p.dest_port;
    b.add(ns, test::ethernet(test::kEtherIpv4, test::ipv4_udp(spec, {p.bytes.data(), p.size})));
    ++kept;
    if (i % 10 == 0) {
      b.add(ns + 1000, test::ethernet(test::kEtherArp, test::arp_request()));
      b.add(ns + 2000, test::ethernet(test::kEtherIpv4, test::ipv4_tcp(22, {p.bytes.data(), 100})));
      spec.dst_port = 5353;
      b.add(ns + 3000, test::ethernet(test::kEtherIpv4, test::ipv4_udp(spec, {p.bytes.data(), 300})));
      other += 3;
    }
  }
  test::TempDir tmp;
  const auto mixed = tmp / "mixed.pcapng";
  const auto out = tmp / "lidar.pcap";
  test::write_bytes(mixed, b.bytes());
  const auto r = test::run_tnr("record --lidar " + test::shell_quote("pcap://" + mixed.string()) + " --out " +
                               test::shell_quote(out.string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["records"], kept);
  EXPECT_EQ(j["ignored"], other);
  EXPECT_EQ(j["frames"], kept + other);
  const auto got = read_capture(out);
  ASSERT_EQ(got.size(), kept);
  for (std::size_t i = 0; i < kept; ++i) {
    ASSERT_EQ(got[i].stamp_s, lidar[i].stamp_s) << i;
    ASSERT_EQ(0, std::memcmp(got[i].bytes.data(), lidar[i].bytes.data(), lidar[i].size)) << i;
  }

  // --seconds on a capture counts record time: 0.1 s of monterey holds about 181 data packets.
  const auto r2 = test::run_tnr("record --lidar " + test::shell_quote(test::monterey_pcap().string()) + " --out " +
                                test::shell_quote((tmp / "cut.pcap").string()) + " --seconds 0.1 --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto j2 = nlohmann::json::parse(r2.out);
  EXPECT_GT(j2["data_packets"].get<int>(), 170);
  EXPECT_LT(j2["data_packets"].get<int>(), 190);
  EXPECT_LT(j2["record_seconds"].get<double>(), 0.1);
}

TEST(TnrRecord, SigintFinishesTheFile) {
  const std::uint16_t port = free_port();
  test::TempDir tmp;
  const auto out = tmp / "rec.pcap";
  std::thread sender([&] {
    if (!wait_until_bound(port, milliseconds(10000))) return;
    const int sensor = udp_socket("127.0.0.1", 0);
    const std::vector<std::uint8_t> payload(1206, 0x5A);
    for (int i = 0; i < 10; ++i) send_to(sensor, port, payload.data(), payload.size());
    ::close(sensor);
  });
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_shell("timeout --preserve-status -s INT 1.5 " + test::shell_quote(tnr::test::cli_path()) + " record --lidar " +
                           test::shell_quote("udp://127.0.0.1:" + std::to_string(port) + "?position_port=0") + " --out " +
                           test::shell_quote(out.string()) + " --json");
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sender.join();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(took, 5.0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["records"], 10);
  EXPECT_EQ(read_capture(out, port, 0).size(), 10u);
}

TEST(TnrRecord, SilentSensorIsReportedAndFails) {
  test::TempDir tmp;
  const auto out = tmp / "rec.pcap";
  const auto r = test::run_tnr("record --lidar " + test::shell_quote("udp://127.0.0.1:" + std::to_string(free_port()) +
                                                          "?position_port=0") +
                               " --out " + test::shell_quote(out.string()) + " --seconds 1.5");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("sensor silent"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no lidar datagram received"), std::string::npos) << r.err;
  EXPECT_TRUE(read_capture(out).empty());  // still a valid (empty) pcap
}

TEST(TnrRecord, BadInputExitsTwoWithOneLine) {
  test::TempDir tmp;
  const std::string out = test::shell_quote((tmp / "x.pcap").string());
  for (const std::string& args :
       {"record --lidar udp://nonsense --out " + out, "record --lidar udp://127.0.0.1:2368?rate=9 --out " + out,
        "record --lidar pcap:///nonexistent/x.pcap --out " + out,
        "record --lidar " + test::shell_quote(test::data_path("kitware-veloview-monterey/PROVENANCE.md").string()) +
            " --out " + out,
        "record --out " + out, "record --lidar udp://127.0.0.1:2368 --out " + out + " --seconds -1"}) {
    const auto r = test::run_tnr(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

}  // namespace
}  // namespace tnr
