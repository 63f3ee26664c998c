// The validating config loader and the shipped HDL-32E settings: every mistake names the
// file, the key and what was expected.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "tnr/config/config_file.hpp"
#include "tnr/icp_settings.hpp"
#include "tnr/lidar_settings.hpp"

using tnr::config::ConfigError;
using tnr::config::ConfigFile;
using tnr::test::TempDir;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}
std::filesystem::path shipped(const char* name) { return std::filesystem::path(tnr::test::config_dir()) / name; }
}  // namespace

TEST(ConfigFile, ReadsTypedValuesWithDefaults) {
  auto cfg = ConfigFile::parse("a: 1.5\nb: 3\nc: true\nd: dual\nsub: {e: 2}\n", "t.yaml");
  auto& r = cfg.root();
  EXPECT_DOUBLE_EQ(r.real("a", std::nullopt, 0, 2), 1.5);
  EXPECT_EQ(r.integer("b", std::nullopt, 0, 5), 3);
  EXPECT_TRUE(r.flag("c", std::nullopt));
  EXPECT_EQ(r.choice("d", "auto", {"auto", "dual"}), "dual");
  EXPECT_DOUBLE_EQ(r.real("missing", 7.0, 0, 10), 7.0);
  auto sub = r.child("sub");
  EXPECT_EQ(sub.integer("e", std::nullopt, 0, 5), 2);
  sub.finish();
  EXPECT_NO_THROW(r.finish());
}

TEST(ConfigFile, ErrorsNameTheFileTheKeyAndTheExpectation) {
  EXPECT_EQ(error_of([] {
              auto c = ConfigFile::parse("decoder: {min_range: -1}\n", "x.yaml");
              c.root().child("decoder").real("min_range", 0.4, 0, 130);
            }),
            "x.yaml: decoder.min_range: expected a number in [0, 130], got \"-1\"");
  EXPECT_EQ(error_of([] {
              auto c = ConfigFile::parse("n: seven\n", "x.yaml");
              c.root().integer("n", 1, 0, 9);
            }),
            "x.yaml: n: expected an integer in [0, 9], got \"seven\"");
  EXPECT_EQ(error_of([] {
              auto c = ConfigFile::parse("mode: triple\n", "x.yaml");
              c.root().choice("mode", "auto", {"auto", "dual"});
            }),
            "x.yaml: mode: expected one of auto, dual, got \"triple\"");
  EXPECT_EQ(error_of([] {
              auto c = ConfigFile::parse("a: 1\nmin_rnage: 2\n", "x.yaml");
              c.root().integer("a", 1, 0, 9);
              c.root().finish();
            }),
            "x.yaml: min_rnage: unknown key");
  EXPECT_EQ(error_of([] {
              auto c = ConfigFile::parse("a: 1\n", "x.yaml");
              c.root().real("b", std::nullopt, 0, 1);
            }),
            "x.yaml: b: missing; expected a number in [0, 1]");
  EXPECT_NE(error_of([] { ConfigFile::parse("a: [1, 2\n", "x.yaml"); }).find("x.yaml: not valid YAML"),
            std::string::npos);
  EXPECT_EQ(error_of([] { ConfigFile::load("/nonexistent/tnr.yaml"); }),
            "/nonexistent/tnr.yaml: cannot open the file");
  // A key that is a list has no name: refused as a ConfigError (it threw yaml-cpp's own
  // conversion error past every loader's catch; found by fuzz_config_files' reach).
  EXPECT_NE(error_of([] {
              auto c = ConfigFile::parse("[a]: 1\n", "x.yaml");
              c.root().finish();
            }).find("x.yaml: a key that is not a name"),
            std::string::npos);
  // A calibration name too long for the filesystem is a file that cannot be opened.
  EXPECT_NE(error_of([] { tnr::tools::load_calibration(std::string(300, 'c') + ".yaml"); }).find("cannot open the file"),
            std::string::npos);
}

TEST(LidarSettings, TheShippedFileLoadsWithTheDocumentedDefaults) {
  const auto s = tnr::tools::load_lidar_settings(shipped("hdl32e.yaml"), tnr::test::config_dir());
  EXPECT_DOUBLE_EQ(s.decoder.min_range_m, 0.4);
  EXPECT_DOUBLE_EQ(s.decoder.max_range_m, 130.0);
  EXPECT_EQ(s.decoder.firing_timing, tnr::drivers::FiringTiming::Sequential);
  EXPECT_EQ(s.decoder.packet_stamp, tnr::drivers::PacketStamp::LastFiring);
  EXPECT_EQ(s.decoder.azimuth_interpolation, tnr::drivers::AzimuthInterpolation::Exact);
  EXPECT_EQ(s.decoder.return_mode, tnr::drivers::ReturnModeSetting::Auto);
  EXPECT_DOUBLE_EQ(s.assembler.cut_azimuth_deg, 0.0);
  EXPECT_EQ(s.default_source, "udp://192.168.1.201:2368");
  EXPECT_EQ(s.calibration_file.filename(), "hdl32e_calibration.yaml");
}

TEST(LidarSettings, ABadValueNamesTheFileAndKey) {
  TempDir dir;
  const auto file = dir / "lidar.yaml";
  tnr::test::write_text(file, "calibration: " + shipped("hdl32e_calibration.yaml").string() +
                                  "\ndecoder:\n  firing_timing: staggered\n");
  const std::string e = error_of([&] { tnr::tools::load_lidar_settings(file, tnr::test::config_dir()); });
  EXPECT_EQ(e, file.string() + ": decoder.firing_timing: expected one of sequential, paired, got \"staggered\"");
  tnr::test::write_text(file, "calibration: " + shipped("hdl32e_calibration.yaml").string() +
                                  "\nassembler:\n  cut_angle: 90\n");
  EXPECT_EQ(error_of([&] { tnr::tools::load_lidar_settings(file, tnr::test::config_dir()); }), file.string() + ": assembler.cut_angle: unknown key");
  tnr::test::write_text(file, "decoder: {min_range: 5, max_range: 2}\n");
  EXPECT_NE(error_of([&] { tnr::tools::load_lidar_settings(file, tnr::test::config_dir()); }).find("must be greater than min_range"),
            std::string::npos);
}

TEST(Calibration, TheShippedYamlIsTheManualsTable) {
  const auto cal = tnr::tools::load_calibration(shipped("hdl32e_calibration.yaml"));
  const auto nominal = tnr::drivers::Hdl32eCalibration::nominal();
  for (std::size_t j = 0; j < 32; ++j) {
    EXPECT_NEAR(cal.lasers[j].vertical_deg, nominal.lasers[j].vertical_deg, 1e-6) << "laser " << j;
    EXPECT_EQ(cal.lasers[j].rotation_deg, 0.0);
    EXPECT_EQ(cal.lasers[j].distance_m, 0.0);
  }
  EXPECT_NEAR(cal.lasers[0].vertical_deg, -30.67, 1e-6);
  EXPECT_NEAR(cal.lasers[31].vertical_deg, 10.67, 1e-6);
}

TEST(Calibration, VeloViewsXmlGivesTheSameTableWithZeroCorrections) {
  const auto cal = tnr::tools::load_calibration(tnr::test::data_path("kitware-veloview-monterey/HDL-32.xml"));
  const auto nominal = tnr::drivers::Hdl32eCalibration::nominal();
  for (std::size_t j = 0; j < 32; ++j) {
    EXPECT_NEAR(cal.lasers[j].vertical_deg, nominal.lasers[j].vertical_deg, 1e-6) << "laser " << j;
    EXPECT_EQ(cal.lasers[j].rotation_deg, 0.0) << "laser " << j;
    EXPECT_EQ(cal.lasers[j].distance_m, 0.0) << "laser " << j;
  }
}

TEST(Calibration, RefusesCorrectionsItWouldNotApplyAndBrokenFiles) {
  TempDir dir;
  std::string yaml = tnr::test::read_text(shipped("hdl32e_calibration.yaml"));
  const auto pos = yaml.find("focal_slope: 0.0", yaml.find("laser_id: 5,"));
  ASSERT_NE(pos, std::string::npos);
  std::string focal = yaml;
  focal.replace(pos, 16, "focal_slope: 1.2");
  tnr::test::write_text(dir / "focal.yaml", focal);
  EXPECT_NE(error_of([&] { tnr::tools::load_calibration(dir / "focal.yaml"); })
                .find("lasers[5].focal_slope: must be 0: tnr does not apply this correction"),
            std::string::npos);

  std::string twice = yaml;
  twice.replace(twice.find("laser_id: 7,"), 12, "laser_id: 6,");
  tnr::test::write_text(dir / "twice.yaml", twice);
  EXPECT_NE(error_of([&] { tnr::tools::load_calibration(dir / "twice.yaml"); }).find("laser 6 appears twice"),
            std::string::npos);

  tnr::test::write_text(dir / "broken.xml", "<boost_serialization><DB><points_><item><px><id_>0</id_>");
  EXPECT_NE(error_of([&] { tnr::tools::load_calibration(dir / "broken.xml"); }).find("not valid XML"),
            std::string::npos);
  EXPECT_NE(error_of([&] { tnr::tools::load_calibration(dir / "missing.yaml"); }).find("cannot open the file"),
            std::string::npos);
}

// In range but wrong: a voxel of 1e-8 m passed [0, 10] and piled every point into the voxel
// key's edge cells. Below 1 mm it is refused with the reason; 0 still turns the grid off.
TEST(IcpSettings, AVoxelBelowAMillimetreIsRefusedWithTheReasonAndZeroTurnsTheGridOff) {
  TempDir dir;
  tnr::test::write_text(dir / "tiny.yaml", "input:\n  voxel: 1.0e-8\n");
  EXPECT_NE(error_of([&] { tnr::tools::load_icp_settings(dir / "tiny.yaml"); })
                .find("tiny.yaml: input.voxel: at least 0.001 m, or 0 to turn the grid off"),
            std::string::npos);
  tnr::test::write_text(dir / "off.yaml", "input:\n  voxel: 0\n");
  EXPECT_EQ(tnr::tools::load_icp_settings(dir / "off.yaml").voxel_m, 0.0);
  tnr::test::write_text(dir / "mm.yaml", "input:\n  voxel: 0.001\n");
  EXPECT_EQ(tnr::tools::load_icp_settings(dir / "mm.yaml").voxel_m, 0.001);
}
