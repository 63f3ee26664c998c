// The slcan codec: exact text for each kind of frame (the kernel's slcan driver's examples
// among them), lowercase hex read as the kernel reads it, malformed lines counted with the
// parser back in step at the next '\r', a byte stream cut anywhere, and random frames
// through encode and parse unchanged.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "can_test_frames.hpp"
#include "tnr/drivers/slcan.hpp"

namespace tnr::drivers::slcan {
namespace {

using fw::can::Frame;
using test::kEff;
using test::frame;
using test::kRtr;
using test::kErr;


std::string text(const Frame& f) {
  std::array<char, kMaxEncodedLength> out{};
  return std::string(out.data(), encode(f, out));
}

void expect_same(const Frame& a, const Frame& b) {
  EXPECT_EQ(a.can_id, b.can_id);
  EXPECT_EQ(a.len, b.len);
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
}

// Feeds all of `stream` (draining the queue whenever it fills) and returns every frame.
std::vector<Frame> parse_all(Parser& p, std::string_view stream) {
  std::vector<Frame> frames;
  Frame f;
  while (!stream.empty()) {
    stream.remove_prefix(p.feed(stream));
    while (p.next(f)) frames.push_back(f);
  }
  return frames;
}

TEST(Slcan, AStandardFrameIsThreeHexDigitsOfIdThenTheLengthThenTheBytes) {
  EXPECT_EQ(text(frame(0x456, {0x11, 0x22, 0x33})), "t4563112233\r");  // the kernel's example
  EXPECT_EQ(text(frame(0x00A, {0xDE, 0xAD})), "t00A2DEAD\r");
}

TEST(Slcan, AnExtendedFrameIsEightHexDigitsOfIdThenTheLengthThenTheBytes) {
  EXPECT_EQ(text(frame(kEff | 0x12ABCDEF, {0xAA, 0x55})), "T12ABCDEF2AA55\r");  // the kernel's example
  EXPECT_EQ(text(frame(kEff | 0x0000007F, {0x01})), "T0000007F101\r");
}

TEST(Slcan, ARemoteRequestCarriesItsLengthButNoBytes) {
  EXPECT_EQ(text(frame(kRtr | 0x123, {})), "r1230\r");  // the kernel's example
  Frame asks_for_eight = frame(kRtr | kEff | 0x1ABCDEF0, {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(text(asks_for_eight), "R1ABCDEF08\r");
  const Line l = parse_line("R1ABCDEF08");
  ASSERT_EQ(l.kind, LineKind::Frame);
  EXPECT_EQ(l.frame.can_id, kRtr | kEff | 0x1ABCDEF0u);
  EXPECT_EQ(l.frame.len, 8);
  EXPECT_EQ(l.frame.data, (std::array<std::uint8_t, 8>{}));
}

TEST(Slcan, LengthZeroAndLengthEightAreTheEnds) {
  EXPECT_EQ(text(frame(0x7FF, {})), "t7FF0\r");
  EXPECT_EQ(text(frame(kEff | 0x1FFFFFFF, {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF})),
            "T1FFFFFFF80123456789ABCDEF\r");
  EXPECT_EQ(text(frame(kEff | 0x1FFFFFFF, {0, 0, 0, 0, 0, 0, 0, 0})).size(), kMaxEncodedLength);
  EXPECT_EQ(parse_line("t0000").frame.len, 0);
  EXPECT_EQ(parse_line("t00080123456789ABCDEF").frame.data[7], 0xEF);
}

TEST(Slcan, EncodeRefusesErrorFramesLongFramesAndShortBuffers) {
  std::array<char, kMaxEncodedLength> out{};
  EXPECT_EQ(encode(frame(kErr | 0x40, {0, 0, 0, 0, 0, 0, 0, 0}), out), 0u);
  Frame nine = frame(0x100, {});
  nine.len = 9;
  EXPECT_EQ(encode(nine, out), 0u);
  const Frame f = frame(0x123, {1, 2});
  std::array<char, 10> exact{};  // "t1232" "0102" "\r"
  EXPECT_EQ(encode(f, exact), 10u);
  EXPECT_EQ(std::string_view(exact.data(), exact.size()), "t12320102\r");
  EXPECT_EQ(encode(f, std::span<char>(exact.data(), 9)), 0u);
  EXPECT_EQ(encode(f, std::span<char>()), 0u);
}

TEST(Slcan, AStandardIdIsItsLowElevenBitsOnTheWayOut) {
  EXPECT_EQ(text(frame(0xFFF, {})), "t7FF0\r");  // as the kernel writes it: can_id & CAN_SFF_MASK
}

TEST(Slcan, LowercaseHexIsReadAsTheKernelReadsIt) {
  Line l = parse_line("t1ab2ff0a");
  ASSERT_EQ(l.kind, LineKind::Frame);
  expect_same(l.frame, frame(0x1AB, {0xFF, 0x0A}));
  l = parse_line("T1abcdef011c");
  ASSERT_EQ(l.kind, LineKind::Frame);
  expect_same(l.frame, frame(kEff | 0x1ABCDEF0, {0x1C}));
}

TEST(Slcan, EachMalformedLineSaysWhatIsWrong) {
  for (const char* bad : {"tXYZ0", "t12", "t1233112", "t123311223344", "t1239", "t123A", "t80000", "T2000000000",
                          "r1231AA", "t1231G0", "x1230", "O1", "C0", "S9", "S", "S10", "z0", "\nt1230"}) {
    const Line l = parse_line(bad);
    EXPECT_EQ(l.kind, LineKind::Malformed) << bad;
    EXPECT_NE(l.why, nullptr) << bad;
  }
  EXPECT_STREQ(parse_line("t1239").why, "the DLC is not a digit 0-8");
  EXPECT_STREQ(parse_line("q").why, "unknown command letter");
  EXPECT_STREQ(parse_line("t8000").why, "the id is over 11 bits (> 7FF)");
}

TEST(Slcan, MalformedLinesAreCountedAndTheParserResynchronisesAtTheNextCarriageReturn) {
  Parser p;
  const std::string stream = "tXYZ0\r"                                  // bad hex in the id
                             "t1233112\r"                               // wrong length
                             "t1239\r"                                  // DLC 9
                             "x1230\r"                                  // unknown command letter
                             + std::string(40, '7') + "\r"              // over-long
                             + "t1230\r";
  const std::vector<Frame> frames = parse_all(p, stream);
  ASSERT_EQ(frames.size(), 1u);
  expect_same(frames[0], frame(0x123, {}));
  EXPECT_EQ(p.counters().malformed, 5u);
  EXPECT_EQ(p.counters().overlong, 1u);
  EXPECT_EQ(p.counters().frames, 1u);
  EXPECT_EQ(p.counters().control, 0u);
  EXPECT_EQ(p.last_malformed(), std::string(kMaxLineLength, '7'));  // kept cut at the longest line
}

TEST(Slcan, AnOverlongRunIsCountedOnceAndTheNextLineParses) {
  Parser p;
  EXPECT_EQ(parse_all(p, std::string(1000, 'T')).size(), 0u);
  EXPECT_EQ(p.counters().malformed, 1u);  // counted when it outgrew the line, not at its end
  const std::vector<Frame> frames = parse_all(p, "more garbage\rt0011FF\r");
  ASSERT_EQ(frames.size(), 1u);
  expect_same(frames[0], frame(0x001, {0xFF}));
  EXPECT_EQ(p.counters().malformed, 1u);
}

TEST(Slcan, ControlLinesAndRepliesAreCountedApartFromFrames) {
  Parser p;
  EXPECT_FALSE(p.channel_open());
  EXPECT_EQ(p.bit_rate_code(), -1);
  // slcand -c -s8 -o, then an adapter's OK, its error reply and its "queued" replies.
  EXPECT_TRUE(parse_all(p, "C\rS8\rO\r\r\az\rZ\r").empty());
  EXPECT_EQ(p.counters().control, 7u);
  EXPECT_EQ(p.counters().error_replies, 1u);
  EXPECT_EQ(p.counters().malformed, 0u);
  EXPECT_TRUE(p.channel_open());
  EXPECT_EQ(p.bit_rate_code(), 8);
  parse_all(p, "C\r");
  EXPECT_FALSE(p.channel_open());
}

TEST(Slcan, BelEndsALineAndCountsAnErrorReply) {
  Parser p;
  const std::vector<Frame> frames = parse_all(p, "t1230\a");
  ASSERT_EQ(frames.size(), 1u);  // the kernel ends a line at BEL as at '\r'
  EXPECT_EQ(p.counters().error_replies, 1u);
  EXPECT_EQ(p.counters().control, 1u);
}

TEST(Slcan, ALineSplitAcrossTwoFeedsIsParsedOnce) {
  Parser p;
  Frame f;
  EXPECT_EQ(p.feed(std::string_view("T12ABC")), 6u);
  EXPECT_FALSE(p.next(f));
  EXPECT_EQ(p.feed(std::string_view("DEF2AA55\r")), 9u);
  ASSERT_TRUE(p.next(f));
  expect_same(f, frame(kEff | 0x12ABCDEF, {0xAA, 0x55}));
  EXPECT_FALSE(p.next(f));
}

TEST(Slcan, SeveralLinesInOneFeedComeOutInOrder) {
  Parser p;
  const std::vector<Frame> frames = parse_all(p, "t1000\rt2001AA\rO\rT000003002BBCC\r");
  ASSERT_EQ(frames.size(), 3u);
  expect_same(frames[0], frame(0x100, {}));
  expect_same(frames[1], frame(0x200, {0xAA}));
  expect_same(frames[2], frame(kEff | 0x300, {0xBB, 0xCC}));
  EXPECT_EQ(p.counters().control, 1u);
}

TEST(Slcan, AFullQueueStopsTheFeedWithoutLosingALine) {
  std::string stream;
  for (std::uint32_t i = 0; i < 3 * Parser::kQueueCapacity; ++i) {
    stream += text(frame(i, {static_cast<std::uint8_t>(i)}));
  }
  Parser p;
  const std::size_t first = p.feed(stream);
  EXPECT_LT(first, stream.size());
  EXPECT_EQ(p.queued(), Parser::kQueueCapacity);
  EXPECT_EQ(p.feed(std::string_view(stream).substr(first)), 0u);  // nothing more until drained
  Parser q;
  const std::vector<Frame> frames = parse_all(q, stream);
  ASSERT_EQ(frames.size(), 3 * Parser::kQueueCapacity);
  for (std::uint32_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].can_id, i);
}

TEST(Slcan, AnUnfinishedLineIsDroppedWhenTheSenderChanges) {
  Parser p;
  p.feed(std::string_view("t12"));
  p.discard_partial_line();
  EXPECT_EQ(p.counters().malformed, 1u);
  const std::vector<Frame> frames = parse_all(p, "30\r");  // would have been t1230 without the cut
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(p.counters().malformed, 2u);
}

TEST(Slcan, RandomFramesSurviveEncodeAndAStreamCutAtRandomPoints) {
  std::mt19937 rng(20240611);
  std::vector<Frame> sent;
  std::string stream;
  for (int i = 0; i < 5000; ++i) {
    Frame f;
    const bool extended = rng() % 2 == 0, remote = rng() % 8 == 0;
    f.can_id = (extended ? (rng() & fw::can::kEffMask) | kEff : rng() & fw::can::kSffMask) | (remote ? kRtr : 0u);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    if (!remote) {
      for (std::size_t b = 0; b < f.len; ++b) f.data[b] = static_cast<std::uint8_t>(rng());
    }
    sent.push_back(f);
    const std::string line = text(f);
    ASSERT_FALSE(line.empty());
    stream += line;
  }
  Parser p;
  std::vector<Frame> got;
  Frame f;
  std::string_view rest = stream;
  while (!rest.empty()) {
    std::string_view chunk = rest.substr(0, 1 + rng() % 64);  // one datagram
    while (!chunk.empty()) {
      const std::size_t n = p.feed(chunk);
      chunk.remove_prefix(n);
      rest.remove_prefix(n);
      while (p.next(f)) got.push_back(f);
    }
  }
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) expect_same(got[i], sent[i]);
  EXPECT_EQ(p.counters().malformed, 0u);
}

}  // namespace
}  // namespace tnr::drivers::slcan
