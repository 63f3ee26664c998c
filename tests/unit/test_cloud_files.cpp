// Cloud files for the offline tools: the real koide3 PCD, round trips through every encoding
// (files written byte by byte here, independently of the reader), malformed files refused with
// a reason, one scan of the real monterey capture through pcap://, and 4x4 transform files.
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Geometry>

#include "test_support.hpp"
#include "tnr/cloud_files.hpp"
#include "tnr/drivers/hdl32e_driver.hpp"
#include "tnr/lidar_settings.hpp"

using tnr::tools::read_cloud;
using tnr::tools::read_transform;

namespace {

using Bytes = std::vector<std::uint8_t>;

// The test cloud: five good points, one "no return" (0,0,0) and one NaN, which must be dropped.
struct P { float x, y, z; };
const std::vector<P> kPoints = {{1.5f, -2.25f, 0.125f}, {0, 0, 0}, {-3.0f, 4.0f, 5.5f},
                                {std::numeric_limits<float>::quiet_NaN(), 1, 2}, {1e-3f, 2e3f, -7.75f},
                                {0, 0, 1}, {100.5f, -0.5f, 0.0625f}};
constexpr std::size_t kValid = 5;

void expect_cloud(const tnr::tools::CloudFile& c, const std::string& format) {
  ASSERT_TRUE(c.ok()) << c.error;
  EXPECT_EQ(c.format, format);
  EXPECT_EQ(c.dropped_invalid, 2u);
  ASSERT_EQ(c.points.size(), kValid);
  std::size_t k = 0;
  for (const auto& p : kPoints) {
    if (std::isnan(p.x) || (p.x == 0 && p.y == 0 && p.z == 0)) continue;
    EXPECT_EQ(c.points[k].x(), p.x) << k;
    EXPECT_EQ(c.points[k].y(), p.y) << k;
    EXPECT_EQ(c.points[k].z(), p.z) << k;
    ++k;
  }
}

void put_text(Bytes& b, const std::string& s) { b.insert(b.end(), s.begin(), s.end()); }
template <class T>
void put(Bytes& b, T v, bool big_endian = false) {
  std::uint8_t raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof(T));
  if (big_endian) std::reverse(raw, raw + sizeof(T));
  b.insert(b.end(), raw, raw + sizeof(T));
}
std::string num(float v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
  return buf;
}

// A PLY with an element before the vertices (to be skipped, with a list property), the vertices
// with x, y, z between other properties, and a face element after.
Bytes make_ply(int encoding) {
  static const char* kNames[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  Bytes b;
  put_text(b, std::string("ply\nformat ") + kNames[encoding] + " 1.0\ncomment written by test_cloud_files\n"
              "element camera 1\nproperty list uchar int ids\nproperty double stamp\n"
              "element vertex " + std::to_string(kPoints.size()) + "\nproperty uchar intensity\n"
              "property float x\nproperty float y\nproperty double z\nproperty short ring\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n");
  const bool be = encoding == 2;
  if (encoding == 0) {
    put_text(b, "2 7 8 12.5\n");
    for (std::size_t i = 0; i < kPoints.size(); ++i)
      put_text(b, std::to_string(i) + " " + num(kPoints[i].x) + " " + num(kPoints[i].y) + " " + num(kPoints[i].z) + " -3\n");
    put_text(b, "3 0 1 2\n");
    return b;
  }
  put<std::uint8_t>(b, 2);
  put<std::int32_t>(b, 7, be);
  put<std::int32_t>(b, 8, be);
  put<double>(b, 12.5, be);
  for (std::size_t i = 0; i < kPoints.size(); ++i) {
    put<std::uint8_t>(b, static_cast<std::uint8_t>(i));
    put<float>(b, kPoints[i].x, be);
    put<float>(b, kPoints[i].y, be);
    put<double>(b, kPoints[i].z, be);
    put<std::int16_t>(b, -3, be);
  }
  put<std::uint8_t>(b, 3);
  for (int v : {0, 1, 2}) put<std::int32_t>(b, v, be);
  return b;
}

std::string pcd_header(const std::string& data, std::size_t points) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS intensity x y z ring\n"
         "SIZE 4 4 4 8 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " + data + "\n";
}

// One point as PCD binary lays it out: the fields in FIELDS order.
Bytes pcd_point(std::size_t i) {
  Bytes b;
  put<float>(b, static_cast<float>(i) * 0.5f);
  put<float>(b, kPoints[i].x);
  put<float>(b, kPoints[i].y);
  put<double>(b, kPoints[i].z);
  put<std::uint16_t>(b, static_cast<std::uint16_t>(i));
  return b;
}

// A small LZF compressor (greedy, brute-force match search): literal runs and back references,
// both long (len >= 9, extended byte) and short, so the reader's decompressor meets every case.
Bytes lzf_compress(const Bytes& in) {
  Bytes out;
  std::size_t i = 0, lit_start = 0;
  auto flush_literals = [&](std::size_t end) {
    while (lit_start < end) {
      const std::size_t run = std::min<std::size_t>(32, end - lit_start);
      out.push_back(static_cast<std::uint8_t>(run - 1));
      out.insert(out.end(), in.begin() + static_cast<long>(lit_start), in.begin() + static_cast<long>(lit_start + run));
      lit_start += run;
    }
  };
  while (i < in.size()) {
    std::size_t best_len = 0, best_off = 0;
    for (std::size_t off = 1; off <= std::min<std::size_t>(i, 2048) && best_len < 264; ++off) {
      std::size_t len = 0;
      while (i + len < in.size() && len < 264 && in[i + len - off] == in[i + len]) ++len;
      if (len > best_len) { best_len = len; best_off = off; }
    }
    if (best_len < 3) { ++i; continue; }
    flush_literals(i);
    const std::size_t l = best_len - 2, o = best_off - 1;
    if (l < 7) {
      out.push_back(static_cast<std::uint8_t>((l << 5) | (o >> 8)));
    } else {
      out.push_back(static_cast<std::uint8_t>((7 << 5) | (o >> 8)));
      out.push_back(static_cast<std::uint8_t>(l - 7));
    }
    out.push_back(static_cast<std::uint8_t>(o & 0xff));
    i += best_len;
    lit_start = i;
  }
  flush_literals(in.size());
  return out;
}

Bytes make_pcd(const std::string& data) {
  Bytes b;
  put_text(b, pcd_header(data, kPoints.size()));
  if (data == "ascii") {
    for (std::size_t i = 0; i < kPoints.size(); ++i)
      put_text(b, num(static_cast<float>(i) * 0.5f) + " " + num(kPoints[i].x) + " " + num(kPoints[i].y) + " " +
                      num(kPoints[i].z) + " " + std::to_string(i) + "\n");
  } else if (data == "binary") {
    for (std::size_t i = 0; i < kPoints.size(); ++i) {
      const Bytes p = pcd_point(i);
      b.insert(b.end(), p.begin(), p.end());
    }
  } else {  // binary_compressed: each field's array in turn, then LZF
    Bytes soa;
    const std::size_t offsets[] = {0, 4, 8, 12, 20, 22};
    for (int f = 0; f < 5; ++f)
      for (std::size_t i = 0; i < kPoints.size(); ++i) {
        const Bytes p = pcd_point(i);
        soa.insert(soa.end(), p.begin() + static_cast<long>(offsets[f]), p.begin() + static_cast<long>(offsets[f + 1]));
      }
    const Bytes packed = lzf_compress(soa);
    put<std::uint32_t>(b, static_cast<std::uint32_t>(packed.size()));
    put<std::uint32_t>(b, static_cast<std::uint32_t>(soa.size()));
    b.insert(b.end(), packed.begin(), packed.end());
  }
  return b;
}

std::string make_csv() {
  std::string s = "time,X,y,z,intensity\n";
  for (std::size_t i = 0; i < kPoints.size(); ++i)
    s += std::to_string(i) + "," + num(kPoints[i].x) + ", " + num(kPoints[i].y) + "," + num(kPoints[i].z) + ",9\n";
  return s;
}

std::string write(const tnr::test::TempDir& dir, const std::string& name, const Bytes& b) {
  tnr::test::write_bytes(dir / name, b);
  return (dir / name).string();
}

}  // namespace

TEST(CloudFiles, RealKoidePcd) {
  const auto c = read_cloud(tnr::test::data_path("koide3-fast_gicp/251370668.pcd").string());
  ASSERT_TRUE(c.ok()) << c.error;
  EXPECT_EQ(c.format, "pcd-binary");
  EXPECT_EQ(c.points.size(), 64056u);
  EXPECT_EQ(c.dropped_invalid, 5032u);
  // Values read independently (Python struct.unpack '<4f' on the data section).
  EXPECT_FLOAT_EQ(c.points[0].x(), 0.0031398916617035866f);
  EXPECT_FLOAT_EQ(c.points[0].y(), 2.570034980773926f);
  EXPECT_FLOAT_EQ(c.points[0].z(), -1.5241568088531494f);
  EXPECT_FLOAT_EQ(c.points[100].x(), 0.025763800367712975f);
  EXPECT_FLOAT_EQ(c.points[100].y(), 2.635910749435425f);
  EXPECT_FLOAT_EQ(c.points[100].z(), -0.30826395750045776f);
  EXPECT_FLOAT_EQ(c.points.back().x(), -0.004370204173028469f);
  EXPECT_FLOAT_EQ(c.points.back().y(), 1.9261064529418945f);
  EXPECT_FLOAT_EQ(c.points.back().z(), 0.3628981113433838f);
}

TEST(CloudFiles, PlyRoundTripsInEveryEncoding) {
  tnr::test::TempDir dir;
  expect_cloud(read_cloud(write(dir, "a.ply", make_ply(0))), "ply-ascii");
  expect_cloud(read_cloud(write(dir, "le.ply", make_ply(1))), "ply-binary_little_endian");
  expect_cloud(read_cloud(write(dir, "be.ply", make_ply(2))), "ply-binary_big_endian");
}

TEST(CloudFiles, PcdRoundTripsInEveryEncoding) {
  tnr::test::TempDir dir;
  expect_cloud(read_cloud(write(dir, "a.pcd", make_pcd("ascii"))), "pcd-ascii");
  expect_cloud(read_cloud(write(dir, "b.pcd", make_pcd("binary"))), "pcd-binary");
  expect_cloud(read_cloud(write(dir, "c.pcd", make_pcd("binary_compressed"))), "pcd-binary_compressed");
}

TEST(CloudFiles, PcdCompressedWithLongBackReferences) {
  // 3000 points on a repeating pattern: the compressor emits long and short back references.
  tnr::test::TempDir dir;
  const std::size_t n = 3000;
  Bytes soa;
  for (int axis = 0; axis < 3; ++axis)
    for (std::size_t i = 0; i < n; ++i) put<float>(soa, static_cast<float>(1 + (i % 7)) * (axis == 2 ? -1.0f : 1.0f));
  const Bytes packed = lzf_compress(soa);
  ASSERT_LT(packed.size(), soa.size() / 4);
  Bytes b;
  put_text(b, "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH " + std::to_string(n) +
                  "\nHEIGHT 1\nPOINTS " + std::to_string(n) + "\nDATA binary_compressed\n");
  put<std::uint32_t>(b, static_cast<std::uint32_t>(packed.size()));
  put<std::uint32_t>(b, static_cast<std::uint32_t>(soa.size()));
  b.insert(b.end(), packed.begin(), packed.end());
  const auto c = read_cloud(write(dir, "long.pcd", b));
  ASSERT_TRUE(c.ok()) << c.error;
  ASSERT_EQ(c.points.size(), n);
  for (std::size_t i = 0; i < n; i += 97) {
    const float v = static_cast<float>(1 + (i % 7));
    EXPECT_EQ(c.points[i], Eigen::Vector3f(v, v, -v)) << i;
  }
}

TEST(CloudFiles, CsvRoundTrip) {
  tnr::test::TempDir dir;
  tnr::test::write_text(dir / "a.csv", make_csv());
  expect_cloud(read_cloud((dir / "a.csv").string()), "csv");
}

TEST(CloudFiles, MalformedFilesAreRefusedWithAReason) {
  tnr::test::TempDir dir;
  auto refused = [&](const std::string& name, const Bytes& b, const std::string& reason) {
    const auto c = read_cloud(write(dir, name, b));
    EXPECT_FALSE(c.ok()) << name;
    EXPECT_NE(c.error.find(reason), std::string::npos) << name << ": " << c.error;
    EXPECT_TRUE(c.points.empty()) << name;
  };
  auto cut = [](Bytes b, std::size_t drop) { b.resize(b.size() - drop); return b; };
  auto text = [](const std::string& s) { return Bytes(s.begin(), s.end()); };
  auto replace = [](Bytes b, const std::string& from, const std::string& to) {
    std::string s(b.begin(), b.end());
    s.replace(s.find(from), from.size(), to);
    return Bytes(s.begin(), s.end());
  };

  EXPECT_NE(read_cloud((dir / "missing.pcd").string()).error.find("cannot open"), std::string::npos);
  refused("le.ply", cut(make_ply(1), 3), "truncated");
  refused("be.ply", cut(make_ply(2), 20), "truncated");
  refused("a.ply", cut(make_ply(0), 20), "truncated");
  refused("noend.ply", text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"), "end_header");
  refused("nofmt.ply", text("ply\nelement vertex 0\nproperty float x\nend_header\n"), "no format");
  refused("noz.ply", text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n"),
          "x, y or z");
  refused("badtype.ply", replace(make_ply(1), "property short ring", "property half ring"), "bad property");
  refused("lie.ply", replace(make_ply(1), "element vertex 7", "element vertex 4000000000"), "more than the data holds");
  refused("word.ply", replace(make_ply(0), "-3\n", "abc\n"), "non-numeric");
  refused("magic.ply", text("hello\n"), "magic");

  refused("b.pcd", cut(make_pcd("binary"), 1), "truncated");
  refused("a.pcd", cut(make_pcd("ascii"), 12), "");
  refused("c.pcd", cut(make_pcd("binary_compressed"), 2), "truncated");
  refused("nodata.pcd", text("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n"), "no DATA");
  refused("noz.pcd", text("VERSION .7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n"), "no x, y or z");
  refused("count.pcd", replace(make_pcd("binary"), "POINTS 7", "POINTS 9"), "not WIDTH x HEIGHT");
  refused("size.pcd", replace(make_pcd("binary"), "SIZE 4 4 4 8 2", "SIZE 4 4 4 8"), "different numbers");
  refused("type.pcd", replace(make_pcd("binary"), "TYPE F F F F U", "TYPE F F F X U"), "unknown TYPE");
  refused("enc.pcd", replace(make_pcd("binary"), "DATA binary", "DATA zip"), "unknown DATA");
  refused("big.pcd", replace(replace(make_pcd("binary"), "WIDTH 7", "WIDTH 7000000"), "POINTS 7", "POINTS 7000000"),
          "truncated");
  {
    // A back reference before the start of the output: a corrupt LZF stream.
    Bytes b = text(pcd_header("binary_compressed", 1));
    put<std::uint32_t>(b, 3);
    put<std::uint32_t>(b, 22);
    for (std::uint8_t v : {0x20, 0x05, 0x00}) b.push_back(v);
    refused("lzf.pcd", b, "before the start");
    Bytes s = text(pcd_header("binary_compressed", 1));
    put<std::uint32_t>(s, 2);
    put<std::uint32_t>(s, 27);  // 22 bytes per point
    for (std::uint8_t v : {0x00, 0x41}) s.push_back(v);
    refused("usize.pcd", s, "uncompressed size");
  }

  // Found by reading the fuzz target's reach (tests/fuzz/fuzz_cloud_readers.cpp): a "nan" list
  // count (undefined as a cast), and a 3.6 GB uncompressed claim in a 113-byte file (it was
  // allocated before the stream was read).
  refused("nanlist.ply",
          text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
               "property list uchar int l\nend_header\n1 2 3 nan\n"),
          "bad list");
  {
    Bytes b = text(pcd_header("binary_compressed", 1));
    put<std::uint32_t>(b, 2);
    put<std::uint32_t>(b, 3600000000u);
    for (std::uint8_t v : {0x00, 0x41}) b.push_back(v);
    refused("liar.pcd", b, "impossible for the compressed size");
  }
  {
    // An element without properties takes no bytes: 10^14 of them are read at once, not looped.
    const auto c = read_cloud(write(dir, "junk.ply",
                                    text("ply\nformat ascii 1.0\nelement junk 100000000000000\nelement vertex 1\n"
                                         "property float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n")));
    ASSERT_TRUE(c.ok()) << c.error;
    ASSERT_EQ(c.points.size(), 1u);
    EXPECT_EQ(c.points[0].z(), 3.0f);
  }

  refused("noxyz.csv", text("a,b,c\n1,2,3\n"), "no x, y or z");
  refused("cols.csv", text("x,y,z\n1,2,3\n1,2\n"), "line 3 has 2 columns");
  refused("nan.csv", text("x,y,z\n1,2,zz\n"), "line 2: not a number");
  refused("empty.csv", text(""), "empty");
  refused("what.xyz", text("1 2 3\n"), "unknown cloud format");
}

namespace {
class CountScans final : public tnr::drivers::ScanSink {
 public:
  void on_scan(tnr::fw::Scan& scan) override { sizes.push_back(scan.size()); }
  std::vector<std::size_t> sizes;
};
}  // namespace

TEST(CloudFiles, MontereyScanThroughPcapUri) {
  // The same decode, pumped here directly with the shipped settings: read_cloud must give scan N.
  const auto settings =
      tnr::tools::load_lidar_settings(std::filesystem::path(tnr::test::config_dir()) / "hdl32e.yaml", tnr::test::config_dir());
  auto opened = tnr::drivers::open_lidar_source("pcap://" + tnr::test::monterey_pcap().string(), settings.source);
  ASSERT_TRUE(opened.source) << opened.error;
  tnr::drivers::Hdl32eDriver driver(*opened.source, settings.decoder, settings.assembler);
  CountScans sink;
  while (driver.poll(sink, std::chrono::milliseconds(100)) == tnr::drivers::DriverStep::Scans) {
  }
  // test_monterey: 19 frames; the full frames hold ~49.5k points with min_range 0 (VeloView),
  // a few fewer with the shipped 0.4 m minimum range.
  ASSERT_EQ(sink.sizes.size(), 19u);
  EXPECT_LE(sink.sizes[8], 49737u);
  EXPECT_GT(sink.sizes[8], 45000u);

  const std::string uri = "pcap://" + tnr::test::monterey_pcap().string();
  for (std::size_t n : {0u, 8u, 18u}) {
    const auto c = read_cloud(uri + "#" + std::to_string(n));
    ASSERT_TRUE(c.ok()) << c.error;
    EXPECT_EQ(c.format, "pcap-scan");
    EXPECT_EQ(c.points.size() + c.dropped_invalid, sink.sizes[n]) << n;
    EXPECT_GT(c.points.size(), 0u);
    for (const auto& p : c.points) ASSERT_TRUE(p.allFinite());
  }
  const auto far = read_cloud(uri + "#19");
  EXPECT_FALSE(far.ok());
  EXPECT_NE(far.error.find("out of range: the capture has 19 scans"), std::string::npos) << far.error;
  EXPECT_NE(read_cloud(uri).error.find("pcap://FILE#N"), std::string::npos);
  EXPECT_NE(read_cloud(uri + "#x").error.find("pcap://FILE#N"), std::string::npos);
  EXPECT_FALSE(read_cloud("pcap:///nonexistent.pcap#0").ok());
  EXPECT_FALSE(read_cloud(uri + "#0", "/nonexistent/hdl32e.yaml").ok());
}

TEST(CloudFiles, TransformFiles) {
  const auto t = read_transform(tnr::test::data_path("koide3-fast_gicp/small_gicp_T_target_source.txt").string());
  ASSERT_TRUE(t.ok()) << t.error;
  EXPECT_DOUBLE_EQ(t.T(0, 3), 0.488882);
  EXPECT_DOUBLE_EQ(t.T(1, 0), -0.0121523);
  EXPECT_DOUBLE_EQ(t.T(2, 2), 0.999996);
  EXPECT_EQ(t.T.row(3), Eigen::RowVector4d(0, 0, 0, 1));

  tnr::test::TempDir dir;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(1.25, -2.5, 0.125);
  tnr::test::write_text(dir / "t.txt", tnr::tools::format_transform(T));
  const auto back = read_transform((dir / "t.txt").string());
  ASSERT_TRUE(back.ok()) << back.error;
  EXPECT_LT((back.T - T).cwiseAbs().maxCoeff(), 1e-8);

  tnr::test::write_text(dir / "c.txt", "1,0,0,1\n0,1,0,2\n0,0,1,3\n0,0,0,1\n");
  EXPECT_TRUE(read_transform((dir / "c.txt").string()).ok());

  auto refused = [&](const std::string& text, const std::string& reason) {
    tnr::test::write_text(dir / "bad.txt", text);
    const auto r = read_transform((dir / "bad.txt").string());
    EXPECT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error.find(reason), std::string::npos) << r.error;
  };
  refused("1 0 0 0\n0 1 0 0\n0 0 1 0\n", "found 12");
  refused("2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "not orthonormal");
  refused("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n", "last row");
  refused("1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n", "reflection");
  refused("1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n", "finite");
  refused("1 0 0 0\n0 1 0 0\n0 0 1 q\n0 0 0 1\n", "finite");
  EXPECT_NE(read_transform((dir / "none.txt").string()).error.find("cannot open"), std::string::npos);
}
