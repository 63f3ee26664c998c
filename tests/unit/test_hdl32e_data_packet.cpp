// The data packet layout on a real HDL-32E packet (foxglove/velodyne-cloud fixture, MIT):
// its field values are known from foxglove's RawPacket.test.ts and the data's PROVENANCE.md.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tnr/firmware_iface/hdl32e_data_packet.hpp"

namespace hdl = tnr::fw::hdl32e;

namespace {
std::vector<std::uint8_t> real_packet() {
  return tnr::test::read_bytes(tnr::test::data_path("foxglove-velodyne-cloud/HDL32E_PACKET1.derived.bin"));
}
}  // namespace

TEST(Hdl32eDataPacket, ParsesTheRealFoxglovePacket) {
  const auto bytes = real_packet();
  ASSERT_EQ(bytes.size(), hdl::kDataPacketSize);
  hdl::DataPacket p;
  ASSERT_EQ(hdl::parse_data_packet(bytes, p), hdl::DataPacketStatus::Ok);
  const std::array<std::uint16_t, 12> azimuths = {22288, 22321, 22355, 22389, 22422, 22456,
                                                  22490, 22523, 22557, 22591, 22625, 22659};
  for (std::size_t b = 0; b < 12; ++b) {
    EXPECT_EQ(p.blocks[b].flag, hdl::kBlockFlag);
    EXPECT_EQ(p.blocks[b].azimuth, azimuths[b]) << "block " << b;
  }
  EXPECT_EQ(p.blocks[0].distance[0], 1230);
  EXPECT_EQ(p.blocks[0].intensity[0], 9);
  EXPECT_EQ(p.blocks[0].distance[1], 2537);
  EXPECT_EQ(p.blocks[0].intensity[1], 4);
  EXPECT_EQ(p.blocks[1].distance[26], 0);  // the two no-returns of the packet
  EXPECT_EQ(p.blocks[2].distance[11], 0);
  EXPECT_EQ(p.timestamp_us, 757034951u);
  EXPECT_EQ(p.return_mode, static_cast<std::uint8_t>(hdl::ReturnMode::Strongest));
  EXPECT_EQ(p.product_id, hdl::kProductIdHdl32e);
  int zeros = 0;
  for (const auto& b : p.blocks)
    for (auto d : b.distance) zeros += d == 0;
  EXPECT_EQ(zeros, 2);
}

TEST(Hdl32eDataPacket, EncodeIsTheExactInverseOfParse) {
  const auto bytes = real_packet();
  hdl::DataPacket p;
  ASSERT_EQ(hdl::parse_data_packet(bytes, p), hdl::DataPacketStatus::Ok);
  std::vector<std::uint8_t> again(hdl::kDataPacketSize, 0xAB);
  hdl::encode_data_packet(p, std::span<std::uint8_t, hdl::kDataPacketSize>(again.data(), again.size()));
  EXPECT_EQ(again, bytes);
}

TEST(Hdl32eDataPacket, RefusesWrongSizesAndBadBlockFlags) {
  auto bytes = real_packet();
  hdl::DataPacket p;
  EXPECT_EQ(hdl::parse_data_packet(std::span(bytes).first(1205), p), hdl::DataPacketStatus::WrongSize);
  bytes.push_back(0);
  EXPECT_EQ(hdl::parse_data_packet(bytes, p), hdl::DataPacketStatus::WrongSize);
  bytes.pop_back();
  for (std::size_t b : {0u, 7u, 11u}) {
    auto bad = bytes;
    bad[100 * b] = 0xDD;  // 0xEEDD: an upper-block flag of the HDL-64, not the 32E's
    EXPECT_EQ(hdl::parse_data_packet(bad, p), hdl::DataPacketStatus::BadBlockFlag) << "block " << b;
  }
}

TEST(Hdl32eDataPacket, ReturnModeBytes) {
  EXPECT_TRUE(hdl::is_known_return_mode(0x37));
  EXPECT_TRUE(hdl::is_known_return_mode(0x38));
  EXPECT_TRUE(hdl::is_known_return_mode(0x39));
  EXPECT_FALSE(hdl::is_known_return_mode(0x00));
  EXPECT_FALSE(hdl::is_known_return_mode(0x3A));
  EXPECT_STREQ(hdl::to_string(hdl::ReturnMode::Dual), "dual");
  EXPECT_DOUBLE_EQ(hdl::kPacketPeriodUs, 552.96);
}
