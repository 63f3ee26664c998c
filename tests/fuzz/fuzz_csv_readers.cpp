// libFuzzer target for the readers `tnr eval` (and `tnr envelope data`) judge a repeat run with
// (tools/tnr/repeat_records.cpp): the simulator's groundtruth.csv and repeat's TRAJ.csv. The
// first byte picks the reader, the rest is the file, written to /tmp/tnr_fuzz_csv_<pid>.csv (the
// readers take a path). What eval then does with the rows runs too: the truth's nearest-row
// pose, the taught path built from it and followed row by row, each TRAJ row's pose. A failure
// is a crash, an out-of-bounds access or UB (ASan/UBSan: a float-to-integer cast out of range
// included), an exception (the readers report errors as text), a hang, a refusal without a
// reason, or an accepted truth with fewer than two rows.
//   ./fuzz_csv_readers -max_len=8192 -dict=fuzz_csv_readers.dict corpus/
//   (seeds: tests/fuzz/corpus/fuzz_csv_readers)
#include <unistd.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tnr/localisation/taught_path.hpp"
#include "tnr/map_sources.hpp"
#include "tnr/repeat_records.hpp"

#include "fuzz_input_file.hpp"

namespace {

const std::string& temp_path() {
  static const std::string path = "/tmp/tnr_fuzz_csv_" + std::to_string(::getpid()) + ".csv";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tnr::tools;
  if (size == 0) return 0;
  const std::string& path = temp_path();
  if (!tnr::fuzz::write_input(path.c_str(), data + 1, size - 1)) std::abort();  // the harness itself failed
  std::string error;
  if (data[0] % 2 == 0) {
    GroundTruth truth;
    const bool ok = read_ground_truth(path, truth, error);
    std::remove(path.c_str());
    if (!ok) {
      if (error.empty()) std::abort();
      return 0;
    }
    if (truth.rows.size() < 2) std::abort();
    // As open_judged_run and run_eval use it (identity extrinsic).
    std::vector<Eigen::Vector2d> taught;
    for (const auto& r : truth.rows)
      taught.push_back(extrinsic_transform({r[1], r[2], r[3], r[4], r[5], r[6]}).translation().head<2>());
    const tnr::loc::TaughtPath true_path(taught);
    double along = 0;
    for (const auto& r : truth.rows) {
      const Eigen::Isometry3d T = truth.base_at(r[0]);
      along = true_path.locate_near(T.translation().head<2>(), along).along_track;
    }
    return 0;
  }
  std::vector<TrajRow> traj;
  const bool ok = read_traj(path, traj, error);
  std::remove(path.c_str());
  if (!ok) {
    if (error.empty()) std::abort();
    return 0;
  }
  for (const TrajRow& r : traj) (void)r.T_node_sensor();
  return 0;
}
