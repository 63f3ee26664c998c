#include "tnr/drivers/pcap_writer.hpp"

#include <pcap/pcap.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>

#include "udp_frame.hpp"

namespace tnr::drivers {
namespace {

constexpr int kSnapLength = 65535;  // the classic default; every reader accepts it

static_assert(std::tuple_size_v<decltype(LidarPacket{}.bytes)> == fw::hdl32e::kDataPacketSize);

// stamp_s -> (seconds, microseconds), rounded to the nearest microsecond so a stamp read from
// a microsecond pcap is written back bit for bit. Negative or non-finite stamps become 0.
timeval to_timeval(double stamp_s) noexcept {
  timeval tv{};
  if (!(stamp_s > 0) || !std::isfinite(stamp_s)) return tv;
  const long long us = std::llround(stamp_s * 1e6);
  tv.tv_sec = static_cast<time_t>(us / 1'000'000);
  tv.tv_usec = static_cast<suseconds_t>(us % 1'000'000);
  return tv;
}

}  // namespace

PcapWriter::PcapWriter(std::string path) noexcept : path_(std::move(path)) {}

PcapWriter::~PcapWriter() {
  close();
  if (dead_ != nullptr) pcap_close(dead_);
}

PcapWriterOpenResult PcapWriter::open(const std::string& path) {
  PcapWriterOpenResult r;
  std::unique_ptr<PcapWriter> w(new PcapWriter(path));
  w->dead_ = pcap_open_dead_with_tstamp_precision(DLT_EN10MB, kSnapLength, PCAP_TSTAMP_PRECISION_MICRO);
  if (w->dead_ == nullptr) {
    r.error = path + ": libpcap could not create a dump handle";
    return r;
  }
  w->dumper_ = pcap_dump_open(w->dead_, path.c_str());
  if (w->dumper_ == nullptr) {
    r.error = path + ": cannot create: " + pcap_geterr(w->dead_);
    return r;
  }
  r.writer = std::move(w);
  return r;
}

WriteStatus PcapWriter::fail(const char* what) noexcept {
  std::snprintf(message_.data(), message_.size(), "%s: %s after %llu records", path_.c_str(), what,
                static_cast<unsigned long long>(records_));
  return WriteStatus::Error;
}

WriteStatus PcapWriter::write(const LidarPacket& packet) noexcept {
  if (dumper_ == nullptr) return fail("write after close");
  if (packet.size > packet.bytes.size()) return fail("packet larger than a data packet");
  const std::size_t length = detail::build_ethernet_udp_frame(
      packet, static_cast<std::uint16_t>(records_), std::span<std::uint8_t, detail::kMaxFrameSize>(frame_));
  pcap_pkthdr header{};
  header.ts = to_timeval(packet.stamp_s);
  header.caplen = static_cast<bpf_u_int32>(length);
  header.len = static_cast<bpf_u_int32>(length);
  pcap_dump(reinterpret_cast<u_char*>(dumper_), &header, frame_.data());
  // pcap_dump() returns nothing; the stdio error flag is how a full disk shows up.
  if (std::ferror(pcap_dump_file(dumper_)) != 0) return fail(std::strerror(errno));
  ++records_;
  return WriteStatus::Ok;
}

WriteStatus PcapWriter::flush() noexcept {
  if (dumper_ == nullptr) return fail("flush after close");
  if (pcap_dump_flush(dumper_) != 0) return fail(std::strerror(errno));
  return WriteStatus::Ok;
}

WriteStatus PcapWriter::close() noexcept {
  if (dumper_ == nullptr) return WriteStatus::Ok;
  // pcap_dump_close() drops fclose()'s result, so flush first to see any write error.
  const bool flushed = pcap_dump_flush(dumper_) == 0;
  const int saved_errno = errno;
  pcap_dump_close(dumper_);
  dumper_ = nullptr;
  if (!flushed) return fail(std::strerror(saved_errno));
  return WriteStatus::Ok;
}

}  // namespace tnr::drivers
