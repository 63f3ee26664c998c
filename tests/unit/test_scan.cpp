#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "tnr/firmware_iface/scan.hpp"

using tnr::fw::Scan;
using tnr::fw::ScanPoint;

TEST(Scan, HoldsExactlyItsCapacity) {
  Scan s(3);
  ScanPoint p;
  for (int i = 0; i < 3; ++i) {
    p.x = static_cast<float>(i);
    p.time_s = 10.0 + i * 0.001;
    EXPECT_TRUE(s.push(p));
  }
  EXPECT_TRUE(s.full());
  EXPECT_FALSE(s.push(p));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_FLOAT_EQ(s.x()[2], 2.0f);
  EXPECT_DOUBLE_EQ(s.info().start_time_s, 10.0);
  EXPECT_DOUBLE_EQ(s.info().end_time_s, 10.002);
  EXPECT_NEAR(s.point(2).time_s, 10.002, 1e-9);
  EXPECT_NEAR(s.time_offset()[1], 0.001f, 1e-7);
}

TEST(Scan, ClearAndSwapNeverAllocate) {
  Scan a(1000), b(1000);
  ScanPoint p;
  p.z = 5;
  tnr::test::AllocationCounter allocations;
  for (int i = 0; i < 1000; ++i) a.push(p);
  a.swap(b);
  EXPECT_EQ(a.size(), 0u);
  EXPECT_EQ(b.size(), 1000u);
  EXPECT_FLOAT_EQ(b.z()[999], 5.0f);
  b.clear();
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.capacity(), 1000u);
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(a.footprint_bytes(), 1000u * 28u);
}

TEST(Scan, CompleteMeansCutToCut) {
  tnr::fw::ScanInfo info;
  info.starts_at_cut = true;
  info.end = tnr::fw::ScanEnd::Cut;
  EXPECT_TRUE(info.complete());
  info.end = tnr::fw::ScanEnd::EndOfStream;
  EXPECT_FALSE(info.complete());
  info.end = tnr::fw::ScanEnd::Cut;
  info.starts_at_cut = false;
  EXPECT_FALSE(info.complete());
}
