// `tnr elevation`: CSV columns and classes, the PNG, the JSON summary, bad input -> exit 2;
// and the mapper on real HDL-32E data (the koide3 scan, a monterey capture scan).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <sstream>

#include "test_support.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/elevation_settings.hpp"
#include "tnr/mapping/elevation_map.hpp"

namespace {

using tnr::mapping::PointClass;
using tnr::test::run_tnr;
using tnr::test::TempDir;

std::string koide_pcd() { return tnr::test::data_path("koide3-fast_gicp/251370668.pcd").string(); }
std::string monterey_scan(int n) { return "pcap://" + tnr::test::monterey_pcap().string() + "#" + std::to_string(n); }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string f;
  while (std::getline(in, f, ',')) out.push_back(f);
  return out;
}

// The real HDL-32E scan of koide3/fast_gicp, sensor frame, sensor level: the ground near the
// sensor must come out traversable.
TEST(ElevationRealData, KoideScanGroundNearTheSensorIsMostlyTraversable) {
  const auto cloud = tnr::tools::read_cloud(koide_pcd());
  ASSERT_TRUE(cloud.ok()) << cloud.error;
  ASSERT_EQ(cloud.points.size(), 69088u - 5032u);
  const auto settings = tnr::tools::load_elevation_settings(std::string(tnr::test::config_dir()) + "/elevation.yaml");
  tnr::mapping::ElevationMap map(settings.map);
  const auto st = map.insert(cloud.points, Eigen::Isometry3d::Identity());
  map.classify();
  EXPECT_GT(st.inserted, 60000u);
  // The ground: a plane z = a x + b y + c fitted to the cells within 4..10 m, refitted twice
  // to the cells within 0.3 m and then 0.1 m of it (cars and walls drop out); the ground cells
  // are the cells within 0.1 m of it.
  std::vector<Eigen::Vector3d> near;
  map.for_each_observed([&](const tnr::mapping::CellView& v) {
    const double d = v.centre.norm();
    if (d >= 4 && d <= 10 && v.cls != PointClass::Unknown) near.emplace_back(v.centre.x(), v.centre.y(), v.min_z);
  });
  ASSERT_GT(near.size(), 1000u);
  Eigen::Vector3d plane(0, 0, -1e9);  // a, b, c
  std::sort(near.begin(), near.end(), [](const auto& p, const auto& q) { return p.z() < q.z(); });
  plane.z() = near[near.size() / 4].z();  // start at the lower quartile: the ground is the lowest surface
  for (const double tol : {0.5, 0.3, 0.1}) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const auto& p : near) {
      if (std::abs(p.z() - (plane.x() * p.x() + plane.y() * p.y() + plane.z())) > tol) continue;
      const Eigen::Vector3d row(p.x(), p.y(), 1.0);
      A += row * row.transpose();
      b += row * p.z();
    }
    plane = A.ldlt().solve(b);
  }
  std::size_t ground = 0, traversable = 0;
  map.for_each_observed([&](const tnr::mapping::CellView& v) {
    const double d = v.centre.norm();
    if (d < 4 || d > 10 || v.cls == PointClass::Unknown) return;
    if (std::abs(v.height - (plane.x() * v.centre.x() + plane.y() * v.centre.y() + plane.z())) > 0.1) return;
    ++ground;
    if (v.cls == PointClass::Traversable) ++traversable;
  });
  const double share = static_cast<double>(traversable) / static_cast<double>(ground);
  std::printf("koide3 scan: ground plane tilt %.1f deg, %.2f m below the sensor; %zu of %zu ground cells within 4-10 m "
              "traversable (%.0f%%)\n",
              std::atan(std::hypot(plane.x(), plane.y())) * 180 / M_PI, -plane.z(), traversable, ground, 100 * share);
  ASSERT_GT(ground, 500u);
  EXPECT_GT(share, 0.7);
  const auto counts = map.class_counts();
  EXPECT_GT(counts[index_of(PointClass::Vertical)], 300u);  // walls and cars around
}

TEST(ElevationCli, WritesOneRowPerObservedCellWithTheDocumentedColumns) {
  TempDir dir;
  const auto r = run_tnr("elevation --cloud " + koide_pcd() + " --out " + (dir / "grid.csv").string() +
                         " --png " + (dir / "map.png").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::ifstream csv(dir / "grid.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const auto header = split(line);
  ASSERT_GE(header.size(), 6u);
  EXPECT_EQ((std::vector<std::string>(header.begin(), header.begin() + 6)),
            (std::vector<std::string>{"x", "y", "class", "height", "variance", "lowest"}));
  std::map<std::string, std::size_t> per_class;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    const auto f = split(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    ASSERT_TRUE(tnr::mapping::parse_point_class(f[2])) << f[2];
    ++per_class[f[2]];
    ++rows;
    // Cell centres on the 10 cm lattice, inside the 40 m grid.
    const double x = std::stod(f[0]), y = std::stod(f[1]);
    EXPECT_LE(std::abs(x), 20.0);
    EXPECT_LE(std::abs(y), 20.0);
    EXPECT_NEAR(std::fmod(std::abs(x) + 1e-6, 0.1), 0.05, 1e-3);
    EXPECT_GE(std::stod(f[4]), 0.0);
  }
  EXPECT_EQ(rows, j["observed_cells"].get<std::size_t>());
  for (const auto& [name, count] : per_class) EXPECT_EQ(j["classes"][name].get<std::size_t>(), count) << name;
  EXPECT_GT(per_class["traversable"], 1000u);
  EXPECT_GT(per_class["vertical"], 300u);
  EXPECT_GT(j["footprint_bytes"].get<std::size_t>(), 400u * 400u * 40u);
  EXPECT_EQ(j["cells_per_side"].get<int>(), 400);
  EXPECT_GE(j["time_ms"].get<double>(), 0.0);

  // The PNG: signature, IHDR width/height (map 400 cells x 2 px + margins and legend panel).
  const auto png = tnr::test::read_bytes(dir / "map.png");
  ASSERT_GT(png.size(), 33u);
  const std::vector<std::uint8_t> sig = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  EXPECT_TRUE(std::equal(sig.begin(), sig.end(), png.begin()));
  EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  const auto be32 = [&](std::size_t at) {
    return (std::uint32_t{png[at]} << 24) | (std::uint32_t{png[at + 1]} << 16) | (std::uint32_t{png[at + 2]} << 8) | png[at + 3];
  };
  EXPECT_EQ(be32(16), 800u + 150u + 20u);
  EXPECT_EQ(be32(20), 800u + 20u);
}

TEST(ElevationCli, MontereyCaptureScanResolutionSizeOriginAndPose) {
  TempDir dir;
  const auto r = run_tnr("elevation --scan '" + monterey_scan(2) + "' --resolution 0.2 --size 30 --origin 1,2,1.5 --out " +
                         (dir / "g.csv").string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "pcap-scan");
  EXPECT_EQ(j["cells_per_side"].get<int>(), 150);
  EXPECT_GT(j["inserted"].get<std::size_t>(), 30000u);
  EXPECT_GT(j["classes"]["traversable"].get<std::size_t>(), 500u);
  // The sensor at (1, 2, 1.5): the grid is centred there.
  std::ifstream csv(dir / "g.csv");
  std::string line;
  std::getline(csv, line);
  double xmin = 1e9, xmax = -1e9;
  while (std::getline(csv, line)) {
    const double x = std::stod(split(line)[0]);
    xmin = std::min(xmin, x), xmax = std::max(xmax, x);
  }
  EXPECT_GE(xmin, 1.0 - 15.1);
  EXPECT_LE(xmax, 1.0 + 15.1);

  // The same with --pose: the identity rotation and the same translation give the same map.
  tnr::test::write_text(dir / "pose.txt", "1 0 0 1\n0 1 0 2\n0 0 1 1.5\n0 0 0 1\n");
  const auto p = run_tnr("elevation --scan '" + monterey_scan(2) + "' --resolution 0.2 --size 30 --pose " +
                         (dir / "pose.txt").string() + " --out " + (dir / "p.csv").string() + " --json");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(tnr::test::read_text(dir / "g.csv"), tnr::test::read_text(dir / "p.csv"));
}

// A sensor at UTM scale (4e6 m east, 5e6 m north) gives the map it gives at the origin, shifted:
// the translation went to float whole and lost the cell (248 of 1527 cells were left).
TEST(ElevationCli, AtUtmScaleTheMapIsTheSameMapShifted) {
  TempDir dir;
  auto run = [&](const std::string& origin, const std::string& file) {
    const auto r = run_tnr("elevation --scan '" + monterey_scan(2) + "' --resolution 0.2 --size 30 --origin " + origin +
                           " --out " + (dir / file).string() + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const auto near = run("0.05,0.05,1.5", "near.csv");
  const auto utm = run("4000000.05,5000000.05,1.5", "utm.csv");
  EXPECT_EQ(near["observed_cells"], utm["observed_cells"]);
  EXPECT_EQ(near["classes"], utm["classes"]);
  EXPECT_GT(near["observed_cells"].get<int>(), 1000);
  std::ifstream a(dir / "near.csv"), b(dir / "utm.csv");
  std::string la, lb;
  std::getline(a, la), std::getline(b, lb);
  std::size_t rows = 0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    const auto fa = split(la), fb = split(lb);
    ASSERT_EQ(fa.size(), fb.size());
    EXPECT_NEAR(std::stod(fb[0]) - std::stod(fa[0]), 4e6, 2e-3) << la << " / " << lb;
    EXPECT_NEAR(std::stod(fb[1]) - std::stod(fa[1]), 5e6, 2e-3) << la << " / " << lb;
    for (std::size_t k = 2; k < fa.size(); ++k) EXPECT_EQ(fa[k], fb[k]) << la << " / " << lb;
    ++rows;
  }
  EXPECT_EQ(rows, near["observed_cells"].get<std::size_t>());
}

TEST(ElevationCli, BadInputIsOneLineAndExitTwo) {
  TempDir dir;
  const std::string out = " --out " + (dir / "g.csv").string();
  tnr::test::write_text(dir / "bad.yaml", "grid:\n  resolutoin: 0.1\n");
  tnr::test::write_text(dir / "pose.txt", "1 0 0\n0 1 0\n");
  const std::vector<std::string> bad = {
      "elevation" + out,                                                   // no input
      "elevation --cloud " + koide_pcd() + " --scan '" + monterey_scan(0) + "'" + out,  // two inputs
      "elevation --cloud " + (dir / "missing.pcd").string() + out,
      "elevation --cloud " + koide_pcd() + " --origin 1,2" + out,
      "elevation --cloud " + koide_pcd() + " --origin 1,x,3" + out,
      "elevation --cloud " + koide_pcd() + " --resolution 0" + out,
      "elevation --cloud " + koide_pcd() + " --size -3" + out,
      "elevation --cloud " + koide_pcd() + " --size 400 --resolution 0.02" + out,
      "elevation --cloud " + koide_pcd() + " --pose " + (dir / "pose.txt").string() + out,
      "elevation --cloud " + koide_pcd() + " --config " + (dir / "bad.yaml").string() + out,
      "elevation --cloud " + koide_pcd() + " --no-such-flag" + out,
      "elevation --cloud " + koide_pcd(),  // no --out
      "elevation --scan " + koide_pcd() + out,  // not pcap://
  };
  for (const auto& args : bad) {
    const auto r = run_tnr(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  const auto cfg = run_tnr("elevation --cloud " + koide_pcd() + " --config " + (dir / "bad.yaml").string() + out);
  EXPECT_NE(cfg.err.find("grid.resolutoin"), std::string::npos) << cfg.err;
}

TEST(ElevationSettings, ShippedFileLoadsAndMatchesTheDefaults) {
  const auto s = tnr::tools::load_elevation_settings(std::string(tnr::test::config_dir()) + "/elevation.yaml");
  const tnr::mapping::ElevationMapConfig d;
  EXPECT_EQ(s.map.resolution_m, d.resolution_m);
  EXPECT_EQ(s.map.size_m, d.size_m);
  EXPECT_EQ(s.map.traversable_normal_deg, 83.0);
  EXPECT_EQ(s.map.edge_height_m, 0.20);
  EXPECT_EQ(s.map.interval_join_m, 0.10);
  EXPECT_EQ(s.map.features_per_class, 1000);
  EXPECT_EQ(s.map.max_intervals, d.max_intervals);
  EXPECT_EQ(s.map.variance_per_m_m2, d.variance_per_m_m2);
  EXPECT_EQ(s.feature_seed, 1u);
}

TEST(ElevationSettings, OutOfRangeAndUnknownKeysNameTheKey) {
  const auto parse = [](const std::string& yaml) {
    auto f = tnr::config::ConfigFile::parse(yaml, "e.yaml");
    return tnr::tools::read_elevation_settings(f.root());
  };
  EXPECT_NO_THROW(parse("classes:\n  robot_height: 1.2\n"));
  EXPECT_EQ(parse("classes:\n  robot_height: 1.2\n").map.robot_height_m, 1.2);
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"grid:\n  resolution: 0\n", "grid.resolution"},
           {"grid:\n  size: 400\n  resolution: 0.05\n", "grid.size"},
           {"classes:\n  max_intervals: 1\n", "classes.max_intervals"},
           {"classes:\n  traversable_normal_deg: 95\n", "classes.traversable_normal_deg"},
           {"sensor_model:\n  min_range: 5\n  max_range: 2\n", "sensor_model.max_range"},
           {"features:\n  per_class: many\n", "features.per_class"},
           {"surprise: 1\n", "surprise"}}) {
    try {
      parse(yaml);
      ADD_FAILURE() << yaml;
    } catch (const tnr::config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
