#include "tnr/drivers/pcap_source.hpp"

#include <pcap/pcap.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <thread>
#include <utility>

#include "udp_frame.hpp"

namespace tnr::drivers {
namespace {

using Clock = std::chrono::steady_clock;

// Every record time is asked for in nanoseconds: libpcap scales microsecond files up exactly,
// so one code path serves both precisions without losing digits.
double record_stamp_s(const pcap_pkthdr& h) noexcept {
  return static_cast<double>(h.ts.tv_sec) + static_cast<double>(h.ts.tv_usec) * 1e-9;
}

}  // namespace

PcapSource::PcapSource(const SourceOptions& options, std::string uri) noexcept
    : options_(options), uri_(std::move(uri)) {}

PcapSource::~PcapSource() {
  if (pcap_ != nullptr) {
    pcap_close(pcap_);  // also closes memory_file_
  } else if (memory_file_ != nullptr) {
    std::fclose(memory_file_);
  }
}

PcapOpenResult PcapSource::finish_open(std::unique_ptr<PcapSource> source, pcap* handle, std::string_view what) {
  PcapOpenResult r;
  source->pcap_ = handle;
  source->link_type_ = pcap_datalink(handle);
  if (!detail::is_supported_link_type(source->link_type_)) {
    const char* name = pcap_datalink_val_to_name(source->link_type_);
    r.error = std::string(what) + ": unsupported link type " + (name != nullptr ? name : "?") + " (" +
              std::to_string(source->link_type_) +
              "); expected Ethernet, Linux cooked (SLL, SLL2), raw IPv4 or BSD loopback";
    r.bad_input = true;
    return r;  // `source` closes the handle
  }
  r.source = std::move(source);
  return r;
}

PcapOpenResult PcapSource::open(const std::string& path, const SourceOptions& options, std::string uri) {
  std::unique_ptr<PcapSource> source(new PcapSource(options, uri.empty() ? "pcap://" + path : std::move(uri)));
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* handle = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (handle == nullptr) {
    PcapOpenResult r;
    // A missing, unreadable or non-capture file is the caller's input, hence bad_input.
    r.error = path + ": cannot read as a capture: " + errbuf;
    r.bad_input = true;
    return r;
  }
  return finish_open(std::move(source), handle, path);
}

PcapOpenResult PcapSource::open_memory(std::span<const std::uint8_t> bytes, const SourceOptions& options,
                                       std::string uri) {
  PcapOpenResult r;
  r.bad_input = true;
  if (bytes.empty()) {
    r.error = uri + ": cannot read as a capture: empty";
    return r;
  }
  std::unique_ptr<PcapSource> source(new PcapSource(options, std::move(uri)));
  source->memory_.assign(bytes.begin(), bytes.end());
  source->memory_file_ = fmemopen(source->memory_.data(), source->memory_.size(), "rb");
  if (source->memory_file_ == nullptr) {
    r.error = source->uri_ + ": fmemopen failed: " + std::strerror(errno);
    r.bad_input = false;
    return r;
  }
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* handle =
      pcap_fopen_offline_with_tstamp_precision(source->memory_file_, PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (handle == nullptr) {  // libpcap leaves the FILE open on failure; ~PcapSource closes it
    r.error = source->uri_ + ": cannot read as a capture: " + errbuf;
    return r;
  }
  const std::string what = source->uri_;
  return finish_open(std::move(source), handle, what);
}

ReadStatus PcapSource::end(ReadStatus status) noexcept {
  ended_ = true;
  end_status_ = status;
  return status;
}

ReadStatus PcapSource::next_lidar_packet(LidarPacket& out) noexcept {
  for (;;) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(pcap_, &header, &data);
    if (rc == PCAP_ERROR_BREAK) return end(ReadStatus::EndOfStream);  // clean end of file
    if (rc == 0) continue;                                            // live-capture timeout: not offline
    if (rc != 1) {
      const char* why = pcap_geterr(pcap_);
      // libpcap says "truncated dump file" (or "truncated pcapng dump file") when the last
      // record was cut off, e.g. by a recorder that died mid-write: keep what came before.
      if (std::strstr(why, "truncated") != nullptr) {
        counters_.truncated = true;
        std::snprintf(message_.data(), message_.size(), "capture truncated after %llu complete records: %s",
                      static_cast<unsigned long long>(counters_.frames), why);
        return end(ReadStatus::EndOfStream);
      }
      std::snprintf(message_.data(), message_.size(), "capture read failed after %llu records: %s",
                    static_cast<unsigned long long>(counters_.frames), why);
      return end(ReadStatus::Error);
    }

    ++counters_.frames;
    const double stamp_s = record_stamp_s(*header);
    if (!started_) {
      started_ = true;
      first_stamp_s_ = stamp_s;
      first_steady_ = Clock::now();
    }
    if (header->caplen < header->len) {  // cut by the snap length: never hand on a partial packet
      ++counters_.snapped;
      continue;
    }
    detail::UdpDatagram d;
    if (!detail::parse_udp_frame(link_type_, {data, header->caplen}, d)) {
      ++counters_.ignored;
      continue;
    }
    LidarPacketKind kind;
    std::size_t expected = 0;
    if (d.dest_port == options_.data_port) {
      kind = LidarPacketKind::Data;
      expected = fw::hdl32e::kDataPacketSize;
    } else if (options_.position_port != 0 && d.dest_port == options_.position_port) {
      kind = LidarPacketKind::Position;
      expected = fw::hdl32e::kPositionPacketSize;
    } else {
      ++counters_.ignored;
      continue;
    }
    if (d.payload.size() != expected) {
      ++counters_.wrong_size;
      continue;
    }
    out.kind = kind;
    out.stamp_s = stamp_s;
    out.source_ip = d.source_ip;
    out.dest_ip = d.dest_ip;
    out.source_port = d.source_port;
    out.dest_port = d.dest_port;
    out.size = static_cast<std::uint16_t>(expected);
    std::memcpy(out.bytes.data(), d.payload.data(), expected);
    if (kind == LidarPacketKind::Data) {
      ++counters_.data_packets;
    } else {
      ++counters_.position_packets;
    }
    return ReadStatus::Packet;
  }
}

bool PcapSource::due(std::chrono::milliseconds timeout) noexcept {
  // Sleeps are measured from the first record, not chained packet to packet, so the
  // oversleep of each one does not add up over a long replay.
  const double offset_s = (pending_.stamp_s - first_stamp_s_) / options_.replay.speed;
  const auto due_at = first_steady_ + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(std::max(offset_s, 0.0)));
  const auto now = Clock::now();
  if (due_at <= now) return true;
  if (due_at - now > timeout) {
    std::this_thread::sleep_for(timeout);
    return false;
  }
  std::this_thread::sleep_until(due_at);
  return true;
}

ReadStatus PcapSource::read(LidarPacket& out, std::chrono::milliseconds timeout) noexcept {
  if (ended_ && !has_pending_) return end_status_;
  if (!(options_.replay.speed > 0)) return next_lidar_packet(out);  // as fast as possible: no copy
  if (!has_pending_) {
    const ReadStatus s = next_lidar_packet(pending_);
    if (s != ReadStatus::Packet) return s;
    has_pending_ = true;
  }
  if (!due(timeout)) return ReadStatus::Timeout;
  out = pending_;
  has_pending_ = false;
  return ReadStatus::Packet;
}

}  // namespace tnr::drivers
