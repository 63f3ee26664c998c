#pragma once
// Point clouds from files, as `tnr elevation` and `tnr icp` read them: PLY (ascii,
// binary_little_endian, binary_big_endian), PCD (ascii, binary, binary_compressed), CSV with a
// header naming x,y,z (other columns ignored), or one scan of a capture, `pcap://FILE#N` (N from
// 0, in assembly order, decoded with the shipped HDL-32E config). Points that are not finite or
// lie exactly at (0,0,0) (the drivers' "no return") are invalid: dropped and counted.
// Offline tools only: this allocates freely and reports errors as text, never throws.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace tnr::tools {

struct CloudFile {
  std::vector<Eigen::Vector3f> points;  // valid points, in file order
  std::size_t dropped_invalid = 0;      // non-finite or exactly (0,0,0)
  std::string format;                   // "ply-ascii", "pcd-binary", "csv", "pcap-scan", ...
  std::string error;                    // empty on success; else why the file was refused
  bool ok() const noexcept { return error.empty(); }
};

// `lidar_config`: the HDL-32E YAML used for `pcap://` sources (empty: the shipped one).
CloudFile read_cloud(const std::string& source, const std::string& lidar_config = {});

// A 4x4 homogeneous matrix in text (16 numbers, row-major, whitespace or commas; small_gicp's
// T_target_source.txt format). Error text when malformed or not a rigid transform.
struct TransformFile {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  std::string error;
  bool ok() const noexcept { return error.empty(); }
};
TransformFile read_transform(const std::string& path);
std::string format_transform(const Eigen::Matrix4d& T);  // 4 lines of 4 numbers, %.9g

}  // namespace tnr::tools
