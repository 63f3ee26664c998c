// PcapWriter: what it writes reads back through PcapSource unchanged, and tcpdump (an
// independent reader) sees valid Ethernet/IPv4/UDP frames with correct header checksums.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "test_support.hpp"
#include "tnr/drivers/pcap_source.hpp"
#include "tnr/drivers/pcap_writer.hpp"

namespace tnr::drivers {
namespace {

using std::chrono::milliseconds;

std::vector<LidarPacket> read_capture(const std::filesystem::path& file, SourceCounters* counters = nullptr) {
  PcapOpenResult r = PcapSource::open(file.string(), {});
  EXPECT_NE(r.source, nullptr) << r.error;
  std::vector<LidarPacket> packets;
  if (!r.source) return packets;
  LidarPacket p;
  while (r.source->read(p, milliseconds(0)) == ReadStatus::Packet) packets.push_back(p);
  if (counters != nullptr) *counters = r.source->counters();
  return packets;
}

std::unique_ptr<PcapWriter> open_writer(const std::filesystem::path& file) {
  PcapWriterOpenResult r = PcapWriter::open(file.string());
  EXPECT_NE(r.writer, nullptr) << r.error;
  return std::move(r.writer);
}

// Where tcpdump is, or empty.
std::string find_tcpdump() {
  for (const char* p : {"/usr/sbin/tcpdump", "/usr/bin/tcpdump", "/sbin/tcpdump"}) {
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}

std::string run_and_capture(const std::string& command) {
  std::string out;
  if (FILE* f = ::popen(command.c_str(), "r")) {
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) out.append(buf.data(), n);
    ::pclose(f);
  }
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(PcapWriter, MontereyRoundTripsThroughPcapSource) {
  const auto original = read_capture(test::monterey_pcap());
  ASSERT_EQ(original.size(), 3001u);
  test::TempDir tmp;
  const auto file = tmp / "copy.pcap";
  auto writer = open_writer(file);
  for (const LidarPacket& p : original) ASSERT_EQ(writer->write(p), WriteStatus::Ok) << writer->message();
  EXPECT_EQ(writer->records(), 3001u);
  ASSERT_EQ(writer->close(), WriteStatus::Ok) << writer->message();

  SourceCounters c;
  const auto copy = read_capture(file, &c);
  ASSERT_EQ(copy.size(), original.size());
  EXPECT_EQ(c.ignored + c.wrong_size + c.snapped, 0u);
  for (std::size_t i = 0; i < copy.size(); ++i) {
    const LidarPacket& a = original[i];
    const LidarPacket& b = copy[i];
    ASSERT_EQ(a.kind, b.kind) << i;
    ASSERT_EQ(a.stamp_s, b.stamp_s) << i;  // microseconds in, microseconds out: bit for bit
    ASSERT_EQ(a.source_ip, b.source_ip) << i;
    ASSERT_EQ(a.dest_ip, b.dest_ip) << i;
    ASSERT_EQ(a.source_port, b.source_port) << i;
    ASSERT_EQ(a.dest_port, b.dest_port) << i;
    ASSERT_EQ(a.size, b.size) << i;
    ASSERT_EQ(0, std::memcmp(a.bytes.data(), b.bytes.data(), a.size)) << i;
  }
  // Same frame sizes as the sensor's own (42 header bytes + payload), so the same file size.
  EXPECT_EQ(std::filesystem::file_size(file), std::filesystem::file_size(test::monterey_pcap()));
}

TEST(PcapWriter, HeaderChecksumsAreValid) {
  test::TempDir tmp;
  const auto file = tmp / "one.pcap";
  auto writer = open_writer(file);
  LidarPacket p;
  p.kind = LidarPacketKind::Position;
  p.size = 512;
  p.source_ip = 0xC0A801C9;  // 192.168.1.201
  p.dest_ip = 0xC0A80164;    // 192.168.1.100: unicast -> 02:00:<ip> MAC
  p.source_port = 8308;
  p.dest_port = 8308;
  p.stamp_s = 1700000000.25;
  for (std::size_t i = 0; i < p.size; ++i) p.bytes[i] = static_cast<std::uint8_t>(i);
  ASSERT_EQ(writer->write(p), WriteStatus::Ok);
  ASSERT_EQ(writer->close(), WriteStatus::Ok);
  const auto bytes = test::read_bytes(file);
  ASSERT_EQ(bytes.size(), 24u + 16u + 42u + 512u);
  // Global header: classic µs magic, v2.4, snaplen 65535, LINKTYPE_ETHERNET.
  const std::uint8_t header[] = {0xD4, 0xC3, 0xB2, 0xA1, 2, 0, 4, 0};
  EXPECT_EQ(0, std::memcmp(bytes.data(), header, sizeof header));
  EXPECT_EQ(bytes[16] | (bytes[17] << 8) | (bytes[18] << 16), 65535);
  EXPECT_EQ(bytes[20], 1);
  // Record time.
  EXPECT_EQ(bytes[24] | (bytes[25] << 8) | (bytes[26] << 16) | (static_cast<std::uint32_t>(bytes[27]) << 24),
            1700000000u);
  EXPECT_EQ(bytes[28] | (bytes[29] << 8) | (bytes[30] << 16), 250000);
  const std::uint8_t* frame = bytes.data() + 40;
  const std::uint8_t dst_mac[] = {0x02, 0x00, 192, 168, 1, 100};
  EXPECT_EQ(0, std::memcmp(frame, dst_mac, 6));
  EXPECT_EQ((frame[12] << 8) | frame[13], 0x0800);
  std::uint32_t sum = 0;  // a valid IPv4 header sums to 0xFFFF (RFC 1071)
  for (int i = 0; i < 20; i += 2) sum += static_cast<std::uint32_t>((frame[14 + i] << 8) | frame[15 + i]);
  while (sum > 0xFFFF) sum = (sum & 0xFFFF) + (sum >> 16);
  EXPECT_EQ(sum, 0xFFFFu);
  EXPECT_EQ((frame[16] << 8) | frame[17], 20 + 8 + 512);  // IPv4 total length
  EXPECT_EQ((frame[38] << 8) | frame[39], 8 + 512);       // UDP length
  EXPECT_EQ(0, std::memcmp(frame + 42, p.bytes.data(), 512));
}

TEST(PcapWriter, TcpdumpReadsTheRecording) {
  const std::string tcpdump = find_tcpdump();
  if (tcpdump.empty()) GTEST_SKIP() << "tcpdump not installed (looked in /usr/sbin, /usr/bin, /sbin)";
  test::TempDir tmp;
  const auto file = tmp / "copy.pcap";
  {
    auto writer = open_writer(file);
    for (const LidarPacket& p : read_capture(test::monterey_pcap())) ASSERT_EQ(writer->write(p), WriteStatus::Ok);
  }  // the destructor closes the file
  const std::string out = run_and_capture("'" + tcpdump + "' -nn -vv -r '" + file.string() + "' 2>&1");
  EXPECT_EQ(count(out, "192.168.1.201.2368 > 255.255.255.255.2368: [no cksum] UDP, length 1206"), 2702u)
      << out.substr(0, 2000);
  EXPECT_EQ(count(out, "192.168.1.201.8308 > 255.255.255.255.8308: [no cksum] UDP, length 512"), 299u);
  EXPECT_EQ(count(out, "bad cksum"), 0u);
  EXPECT_EQ(count(out, "truncated"), 0u);
  EXPECT_EQ(count(out, "proto UDP (17)"), 3001u);
}

TEST(PcapWriter, StampsRoundToTheMicrosecond) {
  test::TempDir tmp;
  const auto file = tmp / "stamps.pcap";
  auto writer = open_writer(file);
  LidarPacket p;
  p.size = 1206;
  p.dest_port = 2368;
  for (const double stamp : {1.0000004, 1.9999996, -5.0, 1355263594.123168}) {
    p.stamp_s = stamp;
    ASSERT_EQ(writer->write(p), WriteStatus::Ok);
  }
  ASSERT_EQ(writer->close(), WriteStatus::Ok);
  const auto back = read_capture(file);
  ASSERT_EQ(back.size(), 4u);
  EXPECT_DOUBLE_EQ(back[0].stamp_s, 1.0);
  EXPECT_DOUBLE_EQ(back[1].stamp_s, 2.0);
  EXPECT_DOUBLE_EQ(back[2].stamp_s, 0.0);  // before 1970: clamped
  EXPECT_DOUBLE_EQ(back[3].stamp_s, 1355263594.123168);
}

TEST(PcapWriter, ErrorsAreStatusesWithAReason) {
  const PcapWriterOpenResult bad = PcapWriter::open("/nonexistent-dir/x.pcap");
  EXPECT_EQ(bad.writer, nullptr);
  EXPECT_NE(bad.error.find("/nonexistent-dir/x.pcap"), std::string::npos) << bad.error;

  test::TempDir tmp;
  auto writer = open_writer(tmp / "x.pcap");
  LidarPacket p;
  p.size = 1207;  // larger than any lidar datagram
  EXPECT_EQ(writer->write(p), WriteStatus::Error);
  EXPECT_FALSE(writer->message().empty());
  p.size = 512;
  EXPECT_EQ(writer->write(p), WriteStatus::Ok);
  EXPECT_EQ(writer->close(), WriteStatus::Ok);
  EXPECT_EQ(writer->close(), WriteStatus::Ok);  // twice is harmless
  EXPECT_EQ(writer->write(p), WriteStatus::Error);
  EXPECT_EQ(writer->records(), 1u);
}

TEST(PcapWriter, FullDiskIsReported) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  auto writer = open_writer("/dev/full");
  ASSERT_NE(writer, nullptr);
  LidarPacket p;
  p.size = 1206;
  WriteStatus s = WriteStatus::Ok;
  for (int i = 0; i < 100 && s == WriteStatus::Ok; ++i) s = writer->write(p);  // fills the stdio buffer
  if (s == WriteStatus::Ok) s = writer->flush();
  EXPECT_EQ(s, WriteStatus::Error);
  EXPECT_NE(writer->message().find("No space left"), std::string_view::npos) << writer->message();
}

TEST(PcapWriter, NoAllocationPerPacket) {
  test::TempDir tmp;
  auto writer = open_writer(tmp / "x.pcap");
  LidarPacket p;
  p.size = 1206;
  ASSERT_EQ(writer->write(p), WriteStatus::Ok);
  test::AllocationCounter allocations;
  for (int i = 0; i < 2000; ++i) {
    p.stamp_s = i * 0.001;
    if (writer->write(p) != WriteStatus::Ok) break;
  }
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(writer->records(), 2001u);
}

}  // namespace
}  // namespace tnr::drivers
