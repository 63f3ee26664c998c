#include "serve_files.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

namespace tnr::sim {

std::unique_ptr<ServeFiles> ServeFiles::open(const std::filesystem::path& dir, std::string& error) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    error = "cannot create " + dir.string() + ": " + ec.message();
    return nullptr;
  }
  std::unique_ptr<ServeFiles> f(new ServeFiles(dir));
  const std::filesystem::path truth = dir / "groundtruth.csv";
  f->truth_ = std::fopen(truth.c_str(), "w");
  if (f->truth_ == nullptr) {
    error = "cannot write " + truth.string() + ": " + std::strerror(errno);
    return nullptr;
  }
  f->truth_ok_ = std::fputs("t,x,y,z,roll,pitch,yaw\n", f->truth_) >= 0;
  auto log = drivers::CandumpWriter::open((dir / "base.candump").string());
  if (!log.writer) {
    error = log.error;
    return nullptr;
  }
  f->candump_ = std::move(log.writer);
  auto pcap = drivers::PcapWriter::open((dir / "lidar.pcap").string());
  if (!pcap.writer) {
    error = pcap.error;
    return nullptr;
  }
  f->pcap_ = std::move(pcap.writer);
  return f;
}

ServeFiles::~ServeFiles() {
  if (truth_ != nullptr) std::fclose(truth_);
}

void ServeFiles::truth(const TruthSample& s) noexcept {
  // The columns and precision of `tnr sim`'s groundtruth.csv.
  truth_ok_ = std::fprintf(truth_, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", s.t, s.x, s.y, s.z, s.roll, s.pitch,
                           s.yaw) > 0 && truth_ok_;
  ++truth_rows_;
}

void ServeFiles::frame(const fw::can::Frame& f, double t_s) noexcept {
  // vcan0: the interface Clearpath's slcand makes of this bus on the robot PC.
  candump_ok_ = candump_->write(f, drivers::candump::to_log_time(t_s), "vcan0") && candump_ok_;
}

void ServeFiles::flush_physics() noexcept {
  truth_ok_ = std::fflush(truth_) == 0 && truth_ok_;
  candump_ok_ = candump_->flush() && candump_ok_;
}

void ServeFiles::packet(const drivers::LidarPacket& p) noexcept {
  pcap_ok_ = pcap_->write(p) == drivers::WriteStatus::Ok && pcap_ok_;
}

void ServeFiles::flush_lidar() noexcept { pcap_ok_ = pcap_->flush() == drivers::WriteStatus::Ok && pcap_ok_; }

bool ServeFiles::close(std::string& error) {
  const bool truth_closed = truth_ != nullptr && std::fclose(truth_) == 0;
  truth_ = nullptr;
  const bool candump_closed = candump_->close();
  const bool pcap_closed = pcap_->close() == drivers::WriteStatus::Ok;
  if (!truth_ok_ || !truth_closed) error = "cannot write " + (dir_ / "groundtruth.csv").string();
  else if (!candump_ok_ || !candump_closed) error = std::string(candump_->message());
  else if (!pcap_ok_ || !pcap_closed) error = std::string(pcap_->message());
  else return true;
  return false;
}

}  // namespace tnr::sim
