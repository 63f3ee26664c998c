// A pass that did not read its whole input is a failure, said so, and loses nothing: teach and
// repeat over captures damaged part-way (a record header, a cut file), base logs whose controller
// goes silent or whose clock steps back, a replay stopped by a signal; and a map with a damaged
// node refused before the pass. Each case exits 1 (2 for the map), names what and where on one
// stderr line, says so in the JSON, and leaves the old map at --out (issue #20, class 1 and 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tnr/mapping/map_store.hpp"

namespace {

using tnr::test::q;
using tnr::test::run_tnr;
using tnr::test::TempDir;

nlohmann::json pass_json(const tnr::test::CommandResult& r) { return nlohmann::json::parse(r.out); }

// The byte offset of each pcap record header (after the 24-byte file header).
std::vector<std::size_t> record_offsets(const std::vector<std::uint8_t>& pcap) {
  std::vector<std::size_t> offsets;
  for (std::size_t off = 24; off + 16 <= pcap.size();) {
    offsets.push_back(off);
    std::uint32_t incl = 0;
    std::memcpy(&incl, pcap.data() + off + 8, 4);
    off += 16 + incl;
  }
  return offsets;
}

// The base log's lines, as `keep(time since the first line, line)` keeps or rewrites them.
std::string edit_log(const std::string& log, const std::function<bool(double, std::string&)>& keep) {
  std::istringstream in(log);
  std::string line, out;
  double t0 = -1;
  while (std::getline(in, line)) {
    const double t = std::stod(line.substr(1, line.find(')') - 1));
    if (t0 < 0) t0 = t;
    if (keep(t - t0, line)) out += line + '\n';
  }
  return out;
}

class PassIntegrity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const auto r = tnr::test::simulate_and_teach(dir_->path(), "hallway", 6, "good.tnrmap");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::filesystem::path p(std::string_view name) { return *dir_ / name; }
  // Teaches from `lidar` and `base` over a copy of the good map at --out.
  static tnr::test::CommandResult teach(const std::filesystem::path& lidar, const std::filesystem::path& base,
                                        const std::string& out, const std::string& extra = "") {
    std::filesystem::copy_file(p("good.tnrmap"), p(out), std::filesystem::copy_options::overwrite_existing);
    return run_tnr("teach --lidar " + q(lidar) + " --base " + q(base) + " --out " + q(p(out)) + " --json " + extra);
  }
  static bool unchanged(const std::string& map) {
    return tnr::test::read_bytes(p(map)) == tnr::test::read_bytes(p("good.tnrmap"));
  }
  static TempDir* dir_;
};
TempDir* PassIntegrity::dir_ = nullptr;

TEST_F(PassIntegrity, ACaptureDamagedPartWayFailsTheTeachNamingTheRecordAndKeepsTheOldMap) {
  std::vector<std::uint8_t> pcap = tnr::test::read_bytes(p("teach/lidar.pcap"));
  const auto records = record_offsets(pcap);
  ASSERT_GT(records.size(), 1000u);
  const std::size_t half = records.size() / 2;
  const std::uint32_t huge = 0x7fffffff;  // a record length past any snap length
  std::memcpy(pcap.data() + records[half] + 8, &huge, 4);
  tnr::test::write_bytes(p("damaged.pcap"), pcap);

  auto r = teach(p("damaged.pcap"), p("teach/base.candump"), "damaged.tnrmap");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("tnr teach: the pass ended early: lidar: capture read failed after " + std::to_string(half) + " records"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("left as it was"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
  const auto j = pass_json(r);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_FALSE(j["written"].get<bool>());
  EXPECT_NE(j["incomplete"].get<std::string>().find("last scan ending at t ="), std::string::npos);
  EXPECT_TRUE(unchanged("damaged.tnrmap"));

  // --keep-partial asks for the part: a valid map of the first half, exit 0, the reason kept.
  r = teach(p("damaged.pcap"), p("teach/base.candump"), "part.tnrmap", "--keep-partial");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: the pass ended early"), std::string::npos) << r.err;
  const int part_nodes = pass_json(r)["nodes"].get<int>();
  const auto i = run_tnr("inspect " + q(p("part.tnrmap")) + " --json");
  ASSERT_EQ(i.exit_code, 0) << i.err;
  EXPECT_EQ(pass_json(i)["nodes"].get<int>(), part_nodes);
  const auto g = run_tnr("inspect " + q(p("good.tnrmap")) + " --json");
  EXPECT_LT(part_nodes, pass_json(g)["nodes"].get<int>() * 3 / 4);

  // Repeat over the same capture: TRAJ.csv keeps the scans up to the damage, the exit says so.
  r = run_tnr("repeat --map " + q(p("good.tnrmap")) + " --lidar " + q(p("damaged.pcap")) + " --base " +
              q(p("teach/base.candump")) + " --out " + q(p("damaged.csv")) + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto rj = pass_json(r);
  EXPECT_FALSE(rj["complete"].get<bool>());
  EXPECT_NE(r.err.find("holds the " + std::to_string(rj["scans"].get<int>()) + " scans up to there"), std::string::npos) << r.err;
  const std::string csv = tnr::test::read_text(p("damaged.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), rj["scans"].get<int>() + 1);
}

TEST_F(PassIntegrity, ACaptureCutOffEndsTheTeachWithExitOne) {
  const std::vector<std::uint8_t> pcap = tnr::test::read_bytes(p("teach/lidar.pcap"));
  tnr::test::write_bytes(p("cut.pcap"), {pcap.begin(), pcap.begin() + static_cast<long>(pcap.size() / 2)});
  const auto r = teach(p("cut.pcap"), p("teach/base.candump"), "cut.tnrmap");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("lidar capture: capture truncated after"), std::string::npos) << r.err;
  EXPECT_TRUE(pass_json(r)["lidar"]["truncated"].get<bool>());
  EXPECT_TRUE(unchanged("cut.tnrmap"));
}

TEST_F(PassIntegrity, ABaseLogWhoseControllerGoesSilentLosesTheOdometryAndFailsThePass) {
  const std::string log = tnr::test::read_text(p("teach/base.candump"));
  // Wheel 1's controller (Lynx node 102: ids ending 66 and E6) stops reporting at 3 s of 6.
  tnr::test::write_text(p("silent.candump"), edit_log(log, [](double t, std::string& line) {
                          const std::string id = line.substr(line.find(' ', line.find(')') + 2) + 1, 8);
                          return !(t > 3.0 && (id.substr(6) == "66" || id.substr(6) == "E6"));
                        }));
  const auto r = teach(p("teach/lidar.pcap"), p("silent.candump"), "silent.tnrmap");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("the odometry ended at t = "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("feedback_lost"), std::string::npos) << r.err;
  const auto j = pass_json(r);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["base_faults"], nlohmann::json::array({"feedback_lost"}));
  EXPECT_TRUE(unchanged("silent.tnrmap"));
}

TEST_F(PassIntegrity, ABaseLogWhoseClockStepsBackFailsThePassNamingTheFrame) {
  const std::string log = tnr::test::read_text(p("teach/base.candump"));
  tnr::test::write_text(p("jump.candump"), edit_log(log, [](double t, std::string& line) {
                          if (t > 3.0) {  // an NTP step on the recording PC: 2 s back
                            const std::size_t close = line.find(')');
                            char stamp[32];
                            std::snprintf(stamp, sizeof stamp, "(%.6f", std::stod(line.substr(1, close - 1)) - 2.0);
                            line = stamp + line.substr(close);
                          }
                          return true;
                        }));
  auto r = teach(p("teach/lidar.pcap"), p("jump.candump"), "jump.tnrmap");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("base: the log's clock steps back 1.98"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at frame "), std::string::npos) << r.err;
  EXPECT_TRUE(unchanged("jump.tnrmap"));
  r = run_tnr("odom " + q(p("jump.candump")));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("steps back"), std::string::npos) << r.err;
}

TEST_F(PassIntegrity, AReplayStoppedBySignalIsAFailureAndLeavesTheOldMap) {
  // At its recorded pace (as a live pass arrives), SIGINT after 3 s of the 6 s route.
  const std::string cmd = "timeout --preserve-status -s INT 3 " + tnr::test::quoted_tnr_path() + " teach --lidar " +
                          q(p("teach/lidar.pcap")) + " --base " + q(p("teach/base.candump")) + " --speed 1 --json --out ";
  std::filesystem::copy_file(p("good.tnrmap"), p("stopped.tnrmap"), std::filesystem::copy_options::overwrite_existing);
  auto r = tnr::test::run_shell(cmd + q(p("stopped.tnrmap")));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("the replay was stopped by a signal after"), std::string::npos) << r.err;
  EXPECT_TRUE(pass_json(r)["stopped"].get<bool>());
  EXPECT_TRUE(unchanged("stopped.tnrmap"));
}

TEST_F(PassIntegrity, RepeatRefusesAMapWithADamagedNodeBeforeThePassNamingTheNode) {
  std::vector<std::uint8_t> map = tnr::test::read_bytes(p("good.tnrmap"));
  // The last node blob's header ("TNRN"): a byte of its points flipped, its checksum now wrong.
  const std::uint8_t magic[4] = {'T', 'N', 'R', 'N'};
  std::size_t last = std::string::npos;
  for (std::size_t i = 0; i + 4 <= map.size(); ++i)
    if (std::memcmp(map.data() + i, magic, 4) == 0) last = i;
  ASSERT_NE(last, std::string::npos);
  map[last + 64] ^= 0x5a;
  tnr::test::write_bytes(p("bad_node.tnrmap"), map);
  const auto r = run_tnr("repeat --map " + q(p("bad_node.tnrmap")) + " --lidar " + q(p("teach/lidar.pcap")) + " --base " +
                         q(p("teach/base.candump")) + " --out " + q(p("bad_node.csv")));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(p("bad_node.tnrmap").string() + ": corrupt map: node "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("refused before the pass"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(p("bad_node.csv")));
}

// Serial noise on the GPS line: a byte that is not UTF-8 in every GPRMC sentence. The summary is
// printed with the byte written \xHH, never thrown on after the map was written (class 5).
TEST_F(PassIntegrity, ANonUtf8ByteInTheGprmcSentenceIsPrintedEscapedAndTheExitTellsTheTruth) {
  std::vector<std::uint8_t> pcap = tnr::test::read_bytes(p("teach/lidar.pcap"));
  const std::string needle = "$GPRMC,";
  int noisy = 0;
  for (auto it = pcap.begin(); (it = std::search(it, pcap.end(), needle.begin(), needle.end())) != pcap.end(); ++noisy)
    *(it += static_cast<long>(needle.size())) = 0xff;
  ASSERT_GT(noisy, 0);
  tnr::test::write_bytes(p("noisy.pcap"), pcap);
  const auto r = teach(p("noisy.pcap"), p("teach/base.candump"), "noisy.tnrmap");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = pass_json(r);
  EXPECT_EQ(j["lidar"]["last_position"]["nmea"].get<std::string>().rfind("$GPRMC,\\xff", 0), 0u);
  EXPECT_EQ(j["lidar"]["gprmc_invalid"].get<int>(), noisy);
  EXPECT_TRUE(j["written"].get<bool>());
  EXPECT_EQ(run_tnr("inspect " + q(p("noisy.tnrmap"))).exit_code, 0);
}

// Survived, but said: a packet the assembler cannot use is counted by reason in the JSON and
// warned of on stderr; the pass is still whole (class 2: every degradation counter reported).
TEST_F(PassIntegrity, AnUndecodablePacketIsCountedAndWarnedOfAndThePassStaysWhole) {
  std::vector<std::uint8_t> pcap = tnr::test::read_bytes(p("teach/lidar.pcap"));
  const auto records = record_offsets(pcap);
  std::size_t damaged = 0;
  for (std::size_t k = records.size() / 3; damaged < 3 && k < records.size(); ++k) {
    std::uint32_t incl = 0;
    std::memcpy(&incl, pcap.data() + records[k] + 8, 4);
    if (incl != 1248) continue;  // a data packet: Ethernet + IP + UDP headers (42 bytes), then block 0's 0xFFEE
    pcap[records[k] + 16 + 42] = 0x00;
    ++damaged;
  }
  ASSERT_EQ(damaged, 3u);
  tnr::test::write_bytes(p("bad_block.pcap"), pcap);
  const auto r = teach(p("bad_block.pcap"), p("teach/base.candump"), "bad_block.tnrmap");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = pass_json(r);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["lidar"]["dropped_by_reason"]["bad_block_flag"].get<int>(), 3);
  EXPECT_NE(r.err.find("tnr teach: warning: 3 lidar packets dropped as undecodable"), std::string::npos) << r.err;
}

// A map whose recorded acquisition ellipsoid is not a number is refused, the key named, never
// replaced by the default (its checksums are right: the writer was given the bad value).
TEST_F(PassIntegrity, RepeatRefusesAMapWhosePruneEllipsoidIsNotAFinitePositiveNumber) {
  tnr::mapping::TopometricMap map;
  ASSERT_TRUE(tnr::mapping::read_map(p("good.tnrmap"), map).ok());
  map.metadata.extra["prune.y"] = "inf";
  ASSERT_TRUE(tnr::mapping::write_map(p("inf_y.tnrmap"), map).ok());
  const auto r = run_tnr("repeat --map " + q(p("inf_y.tnrmap")) + " --lidar " + q(p("teach/lidar.pcap")) + " --base " +
                         q(p("teach/base.candump")) + " --out " + q(p("inf_y.csv")));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("metadata prune.y: not a finite positive number: \"inf\""), std::string::npos) << r.err;
}

}  // namespace
