#pragma once
// What a robot serve leaves in its folder, written as it runs: groundtruth.csv and
// base.candump by the physics thread, lidar.pcap by the lidar thread (each writer is used by
// one thread only, so none needs a lock), each flushed by its thread about once a second, so
// a crash or a kill loses at most the last second. meta.json is replaced atomically.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "route_sim.hpp"
#include "tnr/atomic_file.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "tnr/drivers/pcap_writer.hpp"

namespace tnr::sim {

class ServeFiles {
 public:
  // Creates `dir` and the three files; null with a one-line `error` on failure.
  static std::unique_ptr<ServeFiles> open(const std::filesystem::path& dir, std::string& error);
  ~ServeFiles();
  ServeFiles(const ServeFiles&) = delete;
  ServeFiles& operator=(const ServeFiles&) = delete;

  // Physics thread.
  void truth(const TruthSample& s) noexcept;                  // one groundtruth.csv row
  void frame(const fw::can::Frame& f, double t_s) noexcept;  // one base.candump line
  void flush_physics() noexcept;
  // Lidar thread.
  void packet(const drivers::LidarPacket& p) noexcept;  // one lidar.pcap record
  void flush_lidar() noexcept;

  // Closes everything; false with `error` naming the first file that failed.
  bool close(std::string& error);
  std::uint64_t truth_rows() const noexcept { return truth_rows_; }
  const std::filesystem::path& dir() const noexcept { return dir_; }

 private:
  explicit ServeFiles(std::filesystem::path dir) : dir_(std::move(dir)) {}

  std::filesystem::path dir_;
  std::FILE* truth_ = nullptr;
  bool truth_ok_ = true;
  std::uint64_t truth_rows_ = 0;
  std::unique_ptr<drivers::CandumpWriter> candump_;
  bool candump_ok_ = true;
  std::unique_ptr<drivers::PcapWriter> pcap_;
  bool pcap_ok_ = true;
};

}  // namespace tnr::sim
