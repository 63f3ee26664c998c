// libFuzzer target for the offline tools' cloud and transform readers (tools/tnr/cloud_files.cpp,
// transform_file.cpp): PLY (ascii, binary little/big endian), PCD (ascii, binary,
// binary_compressed with its LZF decoder), CSV, and the 4x4 transform text. The first byte picks
// the file's extension (.ply, .pcd, .csv: the content still decides where it can, so a PLY magic
// reaches the PLY reader from any of them; or the transform reader), the rest is the file,
// written to /tmp/tnr_fuzz_cloud_<pid>.<ext> (the readers take a path). A failure is a crash, an
// out-of-bounds access or UB (ASan/UBSan), an exception (the readers never throw), a hang or an
// allocation past -rss_limit_mb, or a result that breaks the header's promises: a refused file
// holds no points, an accepted one only finite points other than (0,0,0), a transform only a
// rigid one.
//   ./fuzz_cloud_readers -max_len=16384 -dict=fuzz_cloud_readers.dict corpus/
//   (seeds: tests/fuzz/corpus/fuzz_cloud_readers)
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tnr/cloud_files.hpp"

#include "fuzz_input_file.hpp"

namespace {

const std::string& temp_base() {
  static const std::string base = "/tmp/tnr_fuzz_cloud_" + std::to_string(::getpid());
  return base;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tnr::tools;
  if (size == 0) return 0;
  static constexpr const char* kExtensions[] = {".ply", ".pcd", ".csv", ".txt"};
  const unsigned pick = data[0] % 4u;
  const std::string path = temp_base() + kExtensions[pick];
  if (!tnr::fuzz::write_input(path.c_str(), data + 1, size - 1)) std::abort();  // the harness itself failed

  if (pick == 3) {
    const TransformFile t = read_transform(path);
    std::remove(path.c_str());
    if (!t.ok()) return 0;
    if (!t.T.allFinite() || t.T(3, 0) != 0 || t.T(3, 1) != 0 || t.T(3, 2) != 0 || t.T(3, 3) != 1) std::abort();
    const Eigen::Matrix3d R = t.T.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0) std::abort();
    return 0;
  }

  const CloudFile c = read_cloud(path);
  std::remove(path.c_str());
  if (!c.ok()) {
    if (!c.points.empty()) std::abort();  // a refused file gives no points
    return 0;
  }
  if (c.format.empty()) std::abort();
  const bool ply = c.format.rfind("ply-", 0) == 0, pcd = c.format.rfind("pcd-", 0) == 0;
  if (!ply && !pcd && c.format != "csv") std::abort();
  for (const Eigen::Vector3f& p : c.points)
    if (!p.allFinite() || (p.x() == 0.0f && p.y() == 0.0f && p.z() == 0.0f)) std::abort();
  return 0;
}
