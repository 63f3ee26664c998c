// The onboard lidar path runs in fixed memory: once the source and the driver are built,
// replaying a whole real capture (read, decode, assemble, hand scans out) allocates nothing.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "synthetic_packets.hpp"
#include "test_support.hpp"
#include "tnr/drivers/hdl32e_driver.hpp"

using namespace std::chrono_literals;

namespace {
class CountingSink final : public tnr::drivers::ScanSink {
 public:
  void on_scan(tnr::fw::Scan& scan) override {
    ++scans;
    points += scan.size();
  }
  std::size_t scans = 0, points = 0;
};
}  // namespace

TEST(FixedMemory, ReplayingTheMontereyCaptureAllocatesNothingPerPacketOrScan) {
  tnr::drivers::DecoderSettings decoder;
  decoder.min_range_m = 0;
  tnr::drivers::AssemblerSettings assembler;
  auto opened = tnr::drivers::open_lidar_source("pcap://" + tnr::test::monterey_pcap().string(), {});
  ASSERT_TRUE(opened.source) << opened.error;
  tnr::drivers::Hdl32eDriver driver(*opened.source, decoder, assembler);
  CountingSink sink;

  tnr::test::AllocationCounter allocations;
  while (driver.poll(sink, 100ms) == tnr::drivers::DriverStep::Scans) {
  }
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(sink.scans, 19u);
  EXPECT_EQ(sink.points, 872800u);
  EXPECT_EQ(driver.position().packets, 299u);
  std::printf("scan buffer: %zu points, %.1f MiB\n", driver.scan_capacity(),
              driver.assembler().footprint_bytes() / 1048576.0);
}

TEST(FixedMemory, DualReturnAssemblyAllocatesNothing) {
  tnr::test::SyntheticStream stream;
  stream.mode = tnr::fw::hdl32e::ReturnMode::Dual;
  stream.second = [](std::uint64_t, int j) { return static_cast<std::uint16_t>(1000 + j); };
  std::vector<std::vector<std::uint8_t>> packets;
  std::vector<double> stamps;
  for (int i = 0; i < 2000; ++i) {
    double s = 0;
    packets.push_back(stream.next(&s));
    stamps.push_back(s);
  }
  tnr::drivers::ScanAssembler a(tnr::drivers::DecoderSettings{}, tnr::drivers::AssemblerSettings{});
  CountingSink sink;
  tnr::test::AllocationCounter allocations;
  for (std::size_t i = 0; i < packets.size(); ++i) a.push(packets[i], stamps[i], sink);
  a.flush(sink);
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(sink.points, 2000u * 6u * 64u);
  EXPECT_GE(sink.scans, 5u);
}
