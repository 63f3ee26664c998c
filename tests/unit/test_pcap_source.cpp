// PcapSource against the real monterey and foxglove captures, and against synthetic captures
// written by tests/support/capture_builder (an independent writer of the file formats).
#include <gtest/gtest.h>
#include <pcap/dlt.h>

#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "capture_builder.hpp"
#include "test_support.hpp"
#include "tnr/drivers/lidar_source.hpp"
#include "tnr/drivers/pcap_source.hpp"

namespace tnr::drivers {
namespace {

using std::chrono::milliseconds;
using test::Bytes;
using test::CaptureBuilder;
using test::CaptureFormat;
using test::LinkType;

constexpr std::size_t kMontereyRecords = 3001;

std::unique_ptr<PcapSource> open_file(const std::filesystem::path& file, const SourceOptions& options = {}) {
  PcapOpenResult r = PcapSource::open(file.string(), options);
  EXPECT_NE(r.source, nullptr) << r.error;
  return std::move(r.source);
}

std::unique_ptr<PcapSource> open_bytes(const Bytes& bytes, const SourceOptions& options = {}) {
  PcapOpenResult r = PcapSource::open_memory(bytes, options);
  EXPECT_NE(r.source, nullptr) << r.error;
  return std::move(r.source);
}

std::vector<LidarPacket> read_all(LidarSource& source, ReadStatus* last = nullptr) {
  std::vector<LidarPacket> packets;
  LidarPacket p;
  ReadStatus s;
  while ((s = source.read(p, milliseconds(1000))) == ReadStatus::Packet) packets.push_back(p);
  if (last != nullptr) *last = s;
  return packets;
}

// An independent walk over a classic little-endian µs pcap: the offset of each record header.
std::vector<std::size_t> record_offsets(const Bytes& file) {
  std::vector<std::size_t> offsets;
  std::size_t at = 24;
  while (at + 16 <= file.size()) {
    offsets.push_back(at);
    std::uint32_t caplen;
    std::memcpy(&caplen, &file[at + 8], 4);
    at += 16 + caplen;
  }
  return offsets;
}

Bytes lidar_frame(std::uint16_t port, std::size_t size, std::uint32_t index) {
  test::UdpSpec spec;
  spec.src_port = port;
  spec.dst_port = port;
  return test::ipv4_udp(spec, test::numbered_payload(size, index));
}

// ---- the real captures ----

TEST(PcapSource, MontereyCountsAreExact) {
  auto source = open_file(test::monterey_pcap());
  ASSERT_NE(source, nullptr);
  EXPECT_EQ(source->link_type(), DLT_EN10MB);
  ReadStatus last;
  const auto packets = read_all(*source, &last);
  EXPECT_EQ(last, ReadStatus::EndOfStream);
  const SourceCounters& c = source->counters();
  EXPECT_EQ(c.frames, kMontereyRecords);
  EXPECT_EQ(c.data_packets, 2702u);
  EXPECT_EQ(c.position_packets, 299u);
  EXPECT_EQ(c.wrong_size, 0u);
  EXPECT_EQ(c.ignored, 0u);
  EXPECT_EQ(c.snapped, 0u);
  EXPECT_FALSE(c.truncated);
  EXPECT_TRUE(source->message().empty()) << source->message();
  EXPECT_EQ(packets.size(), kMontereyRecords);
  // The stream stays ended.
  LidarPacket p;
  EXPECT_EQ(source->read(p, milliseconds(0)), ReadStatus::EndOfStream);
}

TEST(PcapSource, MontereyPacketsEqualTheFileBytesAndAreInOrder) {
  const Bytes file = test::read_bytes(test::monterey_pcap());
  const auto offsets = record_offsets(file);
  ASSERT_EQ(offsets.size(), kMontereyRecords);
  auto source = open_file(test::monterey_pcap());
  const auto packets = read_all(*source);
  ASSERT_EQ(packets.size(), kMontereyRecords);

  // The first record: 24-byte file header, 16-byte record header, 42 bytes of Ethernet/IPv4/UDP.
  ASSERT_EQ(offsets[0], 24u);
  EXPECT_EQ(packets[0].kind, LidarPacketKind::Data);
  ASSERT_EQ(packets[0].size, 1206u);
  EXPECT_EQ(0, std::memcmp(packets[0].bytes.data(), &file[24 + 16 + 42], 1206));
  EXPECT_DOUBLE_EQ(packets[0].stamp_s, 1355263594.123168);  // 2012-12-11 22:06:34.123168 UTC
  EXPECT_EQ(packets[0].source_ip, test::ipv4(192, 168, 1, 201));
  EXPECT_EQ(packets[0].dest_ip, test::ipv4(255, 255, 255, 255));
  EXPECT_EQ(packets[0].source_port, 2368);
  EXPECT_EQ(packets[0].dest_port, 2368);

  for (std::size_t i = 0; i < packets.size(); ++i) {
    const std::size_t at = offsets[i];
    const std::uint16_t port = static_cast<std::uint16_t>((file[at + 16 + 36] << 8) | file[at + 16 + 37]);
    const auto& p = packets[i];
    ASSERT_EQ(p.dest_port, port) << "record " << i;
    ASSERT_EQ(p.kind, port == 2368 ? LidarPacketKind::Data : LidarPacketKind::Position) << "record " << i;
    ASSERT_EQ(0, std::memcmp(p.bytes.data(), &file[at + 16 + 42], p.size)) << "record " << i;
    if (i > 0) {
      ASSERT_GE(p.stamp_s, packets[i - 1].stamp_s) << "record " << i;
    }
  }
  EXPECT_NEAR(packets.back().stamp_s - packets.front().stamp_s, 1.493631, 1e-6);  // 22:06:35.616799
}

TEST(PcapSource, FoxgloveOnePacketCapture) {
  auto source = open_file(test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.derived.pcap"));
  ReadStatus last;
  const auto packets = read_all(*source, &last);
  EXPECT_EQ(last, ReadStatus::EndOfStream);
  ASSERT_EQ(packets.size(), 1u);
  const Bytes payload = test::read_bytes(test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.derived.bin"));
  ASSERT_EQ(payload.size(), 1206u);
  EXPECT_EQ(0, std::memcmp(packets[0].bytes.data(), payload.data(), 1206));
  EXPECT_DOUBLE_EQ(packets[0].stamp_s, 757.034951);
  EXPECT_EQ(source->counters().frames, 1u);
}

TEST(PcapSource, MontereyFromMemoryMatchesTheFile) {
  const Bytes file = test::read_bytes(test::monterey_pcap());
  auto memory = open_bytes(file);
  auto disk = open_file(test::monterey_pcap());
  const auto a = read_all(*memory);
  const auto b = read_all(*disk);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].stamp_s, b[i].stamp_s);
    ASSERT_EQ(0, std::memcmp(a[i].bytes.data(), b[i].bytes.data(), a[i].size));
  }
  EXPECT_EQ(memory->uri(), "memory");
}

TEST(PcapSource, NoAllocationPerPacket) {
  auto source = open_file(test::monterey_pcap());
  LidarPacket p;
  ASSERT_EQ(source->read(p, milliseconds(0)), ReadStatus::Packet);  // buffers are set up by now
  std::uint64_t n = 1;
  test::AllocationCounter allocations;
  while (source->read(p, milliseconds(0)) == ReadStatus::Packet) ++n;
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(n, kMontereyRecords);
}

// ---- file formats and link types ----

struct FormatCase {
  const char* name;
  CaptureFormat format;
  LinkType link;
  bool nanoseconds;
};

class PcapFormats : public ::testing::TestWithParam<FormatCase> {};

Bytes wrap(LinkType link, const Bytes& ip) {
  switch (link) {
    case LinkType::Ethernet: return test::ethernet(test::kEtherIpv4, ip);
    case LinkType::LinuxSll: return test::linux_sll(test::kEtherIpv4, ip);
    case LinkType::LinuxSll2: return test::linux_sll2(test::kEtherIpv4, ip);
    case LinkType::Null: return test::bsd_loopback(ip);
    case LinkType::Raw:
    case LinkType::Ipv4: return ip;
  }
  return ip;
}

TEST_P(PcapFormats, DeliversEveryLidarDatagramWithItsStamp) {
  const FormatCase& fc = GetParam();
  CaptureBuilder b(fc.format, fc.link);
  const std::uint64_t t0 = 1'700'000'000'123'456'789ull;
  for (std::uint32_t i = 0; i < 6; ++i) {
    const bool data = i % 3 != 2;
    b.add(t0 + i * 1'000'123ull, wrap(fc.link, lidar_frame(data ? 2368 : 8308, data ? 1206 : 512, i)));
  }
  auto source = open_bytes(b.bytes());
  ASSERT_NE(source, nullptr);
  ReadStatus last;
  const auto packets = read_all(*source, &last);
  EXPECT_EQ(last, ReadStatus::EndOfStream) << source->message();
  ASSERT_EQ(packets.size(), 6u);
  for (std::uint32_t i = 0; i < 6; ++i) {
    const bool data = i % 3 != 2;
    const Bytes expected = test::numbered_payload(data ? 1206 : 512, i);
    EXPECT_EQ(packets[i].kind, data ? LidarPacketKind::Data : LidarPacketKind::Position);
    ASSERT_EQ(packets[i].size, expected.size());
    EXPECT_EQ(0, std::memcmp(packets[i].bytes.data(), expected.data(), expected.size())) << i;
    std::uint64_t ns = t0 + i * 1'000'123ull;
    if (!fc.nanoseconds) ns = ns / 1000 * 1000;
    EXPECT_DOUBLE_EQ(packets[i].stamp_s, static_cast<double>(ns / 1'000'000'000) + (ns % 1'000'000'000) * 1e-9) << i;
    EXPECT_EQ(packets[i].source_ip, test::ipv4(192, 168, 1, 201));
  }
  EXPECT_EQ(source->counters().data_packets, 4u);
  EXPECT_EQ(source->counters().position_packets, 2u);
  EXPECT_EQ(source->counters().ignored, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    All, PcapFormats,
    ::testing::Values(FormatCase{"pcap_us", CaptureFormat::PcapMicro, LinkType::Ethernet, false},
                      FormatCase{"pcap_ns", CaptureFormat::PcapNano, LinkType::Ethernet, true},
                      FormatCase{"pcap_us_big_endian", CaptureFormat::PcapMicroBigEndian, LinkType::Ethernet, false},
                      FormatCase{"pcapng_us", CaptureFormat::PcapNg, LinkType::Ethernet, false},
                      FormatCase{"pcapng_ns", CaptureFormat::PcapNgNano, LinkType::Ethernet, true},
                      FormatCase{"sll", CaptureFormat::PcapMicro, LinkType::LinuxSll, false},
                      FormatCase{"sll2", CaptureFormat::PcapMicro, LinkType::LinuxSll2, false},
                      FormatCase{"pcapng_sll2", CaptureFormat::PcapNg, LinkType::LinuxSll2, false},
                      FormatCase{"raw", CaptureFormat::PcapMicro, LinkType::Raw, false},
                      FormatCase{"ipv4", CaptureFormat::PcapMicro, LinkType::Ipv4, false},
                      FormatCase{"bsd_loopback", CaptureFormat::PcapMicro, LinkType::Null, false}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(PcapSource, VlanAndQinQTaggedFramesAreUnwrapped) {
  CaptureBuilder b(CaptureFormat::PcapMicro);
  b.add(1'000'000'000, test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1206, 1), {0x8100}));
  b.add(2'000'000'000, test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1206, 2), {0x88A8, 0x8100}));
  b.add(3'000'000'000, test::ethernet(test::kEtherIpv4, lidar_frame(8308, 512, 3), {0x9100, 0x8100}));
  auto source = open_bytes(b.bytes());
  const auto packets = read_all(*source);
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].bytes[0], 1);
  EXPECT_EQ(packets[1].bytes[0], 2);
  EXPECT_EQ(packets[2].kind, LidarPacketKind::Position);
  EXPECT_EQ(source->counters().ignored, 0u);
}

TEST(PcapSource, OtherTrafficIsCountedNotDelivered) {
  CaptureBuilder b(CaptureFormat::PcapMicro);
  std::uint64_t t = 1'000'000'000;
  const Bytes data = test::numbered_payload(1206, 9);
  auto add = [&](const Bytes& frame, std::optional<std::size_t> captured = std::nullopt) {
    b.add(t += 1000, frame, captured);
  };
  add(test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1206, 0)));                 // delivered
  add(test::ethernet(test::kEtherArp, test::arp_request()));                         // ignored
  add(test::ethernet(test::kEtherIpv4, test::ipv4_tcp(2368, data)));                 // ignored: TCP
  add(test::ethernet(test::kEtherIpv6, test::ipv6_udp(2368, data)));                 // ignored: IPv6
  add(test::ethernet(test::kEtherIpv4, lidar_frame(53, 1206, 0)));                   // ignored: port 53
  test::UdpSpec frag;
  frag.flags_fragment = 0x2000;  // first fragment, more to come
  add(test::ethernet(test::kEtherIpv4, test::ipv4_udp(frag, data)));                 // ignored: fragment
  frag.flags_fragment = 0x0010;  // a later fragment (offset 128 B)
  add(test::ethernet(test::kEtherIpv4, test::ipv4_udp(frag, data)));                 // ignored: fragment
  add(test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1000, 0)));                 // wrong_size
  add(test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1207, 0)));                 // wrong_size
  add(test::ethernet(test::kEtherIpv4, lidar_frame(8308, 511, 0)));                  // wrong_size
  add(test::ethernet(test::kEtherIpv4, lidar_frame(8308, 1206, 0)));                 // wrong_size (data size on position port)
  test::UdpSpec longer;
  longer.udp_length = 8 + 1206;  // claims more than the frame holds: cut to the 1000 B there
  add(test::ethernet(test::kEtherIpv4, test::ipv4_udp(longer, test::numbered_payload(1000, 0))));  // wrong_size
  add(test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1206, 1)), 600);            // snapped
  test::UdpSpec bad_total;
  bad_total.src_port = bad_total.dst_port = 8308;
  bad_total.ip_total_length = 20 + 8 + 500;  // wrong IPv4 total length; the UDP length is right
  add(test::ethernet(test::kEtherIpv4, test::ipv4_udp(bad_total, test::numbered_payload(512, 2))));  // delivered
  Bytes padded = test::ethernet(test::kEtherIpv4, lidar_frame(8308, 512, 3));
  padded.insert(padded.end(), 4, 0xAB);  // trailing Ethernet padding / FCS
  add(padded);                                                                       // delivered
  add(test::ethernet(test::kEtherIpv4, Bytes{0x45, 0, 0}));                          // ignored: runt
  add(Bytes{1, 2, 3});                                                               // ignored: runt frame

  auto source = open_bytes(b.bytes());
  ReadStatus last;
  const auto packets = read_all(*source, &last);
  EXPECT_EQ(last, ReadStatus::EndOfStream);
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].kind, LidarPacketKind::Data);
  EXPECT_EQ(packets[1].kind, LidarPacketKind::Position);
  EXPECT_EQ(packets[1].bytes[0], 2);
  EXPECT_EQ(packets[2].bytes[0], 3);
  const SourceCounters& c = source->counters();
  EXPECT_EQ(c.frames, b.records());
  EXPECT_EQ(c.data_packets, 1u);
  EXPECT_EQ(c.position_packets, 2u);
  EXPECT_EQ(c.ignored, 8u);
  EXPECT_EQ(c.wrong_size, 5u);
  EXPECT_EQ(c.snapped, 1u);
  // Every record lands in exactly one bucket.
  EXPECT_EQ(c.frames, c.data_packets + c.position_packets + c.ignored + c.wrong_size + c.snapped);
}

TEST(PcapSource, ConfiguredPortsAreTheLidarPorts) {
  CaptureBuilder b(CaptureFormat::PcapMicro);
  b.add(1'000'000'000, test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1206, 0)));
  b.add(1'000'001'000, test::ethernet(test::kEtherIpv4, lidar_frame(2370, 1206, 1)));
  b.add(1'000'002'000, test::ethernet(test::kEtherIpv4, lidar_frame(8308, 512, 2)));
  SourceOptions options;
  options.data_port = 2370;
  options.position_port = 0;  // not recognised at all
  auto source = open_bytes(b.bytes(), options);
  const auto packets = read_all(*source);
  ASSERT_EQ(packets.size(), 1u);
  EXPECT_EQ(packets[0].bytes[0], 1);
  EXPECT_EQ(source->counters().ignored, 2u);
}

// ---- damaged and wrong files ----

TEST(PcapSource, TruncatedLastRecordEndsTheReplayCleanly) {
  const Bytes file = test::read_bytes(test::monterey_pcap());
  const auto offsets = record_offsets(file);
  test::TempDir tmp;
  struct Cut {
    std::size_t records_before;
    std::size_t into_record;  // bytes of the cut record kept (< 16: inside its header)
  };
  for (const Cut cut : {Cut{1000, 16 + 500}, Cut{2999, 16 + 41}, Cut{1500, 9}}) {
    const std::size_t end = offsets[cut.records_before] + cut.into_record;
    const auto path = tmp / ("cut-" + std::to_string(end) + ".pcap");
    test::write_bytes(path, Bytes(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(end)));
    auto source = open_file(path);
    ASSERT_NE(source, nullptr);
    ReadStatus last;
    const auto packets = read_all(*source, &last);
    EXPECT_EQ(last, ReadStatus::EndOfStream) << source->message();
    EXPECT_TRUE(source->counters().truncated);
    EXPECT_EQ(packets.size(), cut.records_before);
    EXPECT_EQ(source->counters().frames, cut.records_before);
    EXPECT_NE(source->message().find("truncated"), std::string_view::npos) << source->message();
    EXPECT_NE(source->message().find(std::to_string(cut.records_before)), std::string_view::npos)
        << source->message();
    // All records before the cut arrive intact.
    const std::size_t at = offsets[cut.records_before - 1];
    EXPECT_EQ(0, std::memcmp(packets.back().bytes.data(), &file[at + 16 + 42], packets.back().size));
  }
}

TEST(PcapSource, FilesThatAreNotCapturesAreRefusedWithTheReason) {
  test::TempDir tmp;
  test::write_text(tmp / "notes.txt", "this is a text file, not a capture\n");
  test::write_text(tmp / "empty.pcap", "");
  for (const char* name : {"notes.txt", "empty.pcap", "missing.pcap"}) {
    const std::string path = (tmp / name).string();
    const PcapOpenResult r = PcapSource::open(path, {});
    EXPECT_EQ(r.source, nullptr) << name;
    EXPECT_TRUE(r.bad_input) << name;
    EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
    EXPECT_GT(r.error.size(), path.size() + 25) << "no reason given: " << r.error;
    EXPECT_EQ(r.error.find('\n'), std::string::npos) << "one line: " << r.error;
  }
  const PcapOpenResult m = PcapSource::open_memory({}, {});
  EXPECT_EQ(m.source, nullptr);
  EXPECT_TRUE(m.bad_input);
  const Bytes text = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '!', '!', '!', '!', '!',
                      '!', '!', '!', '!', '!', '!', '!', '!', '!', '!', '!', '!'};
  const PcapOpenResult t = PcapSource::open_memory(text, {});
  EXPECT_EQ(t.source, nullptr);
  EXPECT_TRUE(t.bad_input);
  EXPECT_NE(t.error.find("cannot read as a capture"), std::string::npos) << t.error;
}

TEST(PcapSource, UnsupportedLinkTypeIsRefused) {
  CaptureBuilder b(CaptureFormat::PcapMicro, static_cast<LinkType>(105));  // IEEE 802.11
  b.add(1'000'000'000, Bytes(64, 0));
  const PcapOpenResult r = PcapSource::open_memory(b.bytes(), {});
  EXPECT_EQ(r.source, nullptr);
  EXPECT_TRUE(r.bad_input);
  EXPECT_NE(r.error.find("unsupported link type"), std::string::npos) << r.error;
}

// ---- replay pacing ----

Bytes paced_capture(int packets, std::uint64_t spacing_ns) {
  CaptureBuilder b(CaptureFormat::PcapMicro);
  for (int i = 0; i < packets; ++i) {
    b.add(1'000'000'000'000'000'000ull + static_cast<std::uint64_t>(i) * spacing_ns,
          test::ethernet(test::kEtherIpv4, lidar_frame(2368, 1206, static_cast<std::uint32_t>(i))));
  }
  return b.bytes();
}

double replay_seconds(const Bytes& capture, double speed) {
  SourceOptions options;
  options.replay.speed = speed;
  auto source = open_bytes(capture, options);
  const auto start = std::chrono::steady_clock::now();
  const auto packets = read_all(*source);
  EXPECT_EQ(packets.size(), 11u);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(PcapSource, ReplayPacingFollowsTheRecordedTime) {
  const Bytes capture = paced_capture(11, 40'000'000);  // 0.4 s recorded
  const double fast = replay_seconds(capture, 0);
  const double real = replay_seconds(capture, 1);
  const double ten = replay_seconds(capture, 10);
  EXPECT_LT(fast, 0.05);
  EXPECT_GE(real, 0.39);
  EXPECT_LT(real, 0.8);
  EXPECT_GE(ten, 0.039);
  EXPECT_LT(ten, 0.2);
}

TEST(PcapSource, PacedReadReturnsTimeoutAndKeepsThePacket) {
  SourceOptions options;
  options.replay.speed = 1;
  auto source = open_bytes(paced_capture(2, 300'000'000), options);
  LidarPacket p;
  ASSERT_EQ(source->read(p, milliseconds(50)), ReadStatus::Packet);
  EXPECT_EQ(p.bytes[0], 0);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(source->read(p, milliseconds(50)), ReadStatus::Timeout);
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(49));
  ASSERT_EQ(source->read(p, milliseconds(1000)), ReadStatus::Packet);
  EXPECT_EQ(p.bytes[0], 1);
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(290));
  EXPECT_EQ(source->read(p, milliseconds(50)), ReadStatus::EndOfStream);
}

// ---- open_lidar_source with captures ----

TEST(OpenLidarSource, PcapUriAndBarePathOpenTheCapture) {
  const std::string path = test::monterey_pcap().string();
  for (const std::string& uri : {"pcap://" + path, path}) {
    OpenResult r = open_lidar_source(uri, {});
    ASSERT_NE(r.source, nullptr) << r.error;
    EXPECT_EQ(r.source->uri(), uri);
    LidarPacket p;
    EXPECT_EQ(r.source->read(p, milliseconds(0)), ReadStatus::Packet);
  }
}

TEST(OpenLidarSource, BadCaptureUrisAreBadInput) {
  SourceOptions negative;
  negative.replay.speed = -1;
  const std::pair<std::string, SourceOptions> cases[] = {
      {"pcap://", {}},
      {"", {}},
      {"http://example.com/x.pcap", {}},
      {"pcap:///nonexistent/dir/x.pcap", {}},
      {"pcap://" + test::monterey_pcap().string(), negative},
  };
  for (const auto& [uri, options] : cases) {
    const OpenResult r = open_lidar_source(uri, options);
    EXPECT_EQ(r.source, nullptr) << uri;
    EXPECT_TRUE(r.bad_input) << uri;
    EXPECT_FALSE(r.error.empty()) << uri;
    EXPECT_EQ(r.error.find('\n'), std::string::npos) << r.error;
  }
}

TEST(OpenLidarSource, ReadStatusNames) {
  EXPECT_STREQ(to_string(ReadStatus::Packet), "packet");
  EXPECT_STREQ(to_string(ReadStatus::EndOfStream), "end of stream");
  EXPECT_STREQ(to_string(ReadStatus::Timeout), "timeout");
  EXPECT_STREQ(to_string(ReadStatus::Error), "error");
}

}  // namespace
}  // namespace tnr::drivers
