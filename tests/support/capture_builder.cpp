#include "capture_builder.hpp"

#include <cstring>
#include <stdexcept>

namespace tnr::test {
namespace {

void be16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}
void be32(Bytes& b, std::uint32_t v) {
  be16(b, static_cast<std::uint16_t>(v >> 16));
  be16(b, static_cast<std::uint16_t>(v));
}
// resize + memcpy: GCC 12 reports bogus -Warray-bounds for vector::insert of a range here.
void append(Bytes& b, std::span<const std::uint8_t> more) {
  const std::size_t at = b.size();
  b.resize(at + more.size());
  if (!more.empty()) std::memcpy(b.data() + at, more.data(), more.size());
}
void set_be16(Bytes& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v >> 8);
  b[at + 1] = static_cast<std::uint8_t>(v);
}
std::uint16_t checksum(const Bytes& b, std::size_t from, std::size_t n) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < n; i += 2) sum += static_cast<std::uint32_t>((b[from + i] << 8) | b[from + i + 1]);
  while (sum > 0xFFFF) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xFFFF);
}
// A 20-byte IPv4 header for `protocol` and `body_length` bytes after it.
Bytes ipv4_header(std::uint8_t protocol, std::uint32_t src, std::uint32_t dst, std::size_t body_length,
                  std::uint16_t flags_fragment, std::optional<std::uint16_t> total_length) {
  Bytes ip;
  ip.push_back(0x45);
  ip.push_back(0);
  be16(ip, total_length.value_or(static_cast<std::uint16_t>(20 + body_length)));
  be16(ip, 0x1234);  // identification
  be16(ip, flags_fragment);
  ip.push_back(64);
  ip.push_back(protocol);
  be16(ip, 0);
  be32(ip, src);
  be32(ip, dst);
  set_be16(ip, 10, checksum(ip, 0, 20));
  return ip;
}

}  // namespace

std::uint32_t ipv4(std::uint8_t a, std::uint8_t b, std::uint8_t c, std::uint8_t d) {
  return (static_cast<std::uint32_t>(a) << 24) | (static_cast<std::uint32_t>(b) << 16) |
         (static_cast<std::uint32_t>(c) << 8) | d;
}

CaptureBuilder::CaptureBuilder(CaptureFormat format, LinkType link, std::uint32_t snaplen) : format_(format) {
  const auto lt = static_cast<std::uint32_t>(link);
  if (format == CaptureFormat::PcapNg || format == CaptureFormat::PcapNgNano) {
    // Section header block (little-endian section), then one interface description block.
    put32(0x0A0D0D0A);
    put32(28);
    put32(0x1A2B3C4D);
    put16(1);
    put16(0);
    put32(0xFFFFFFFF);  // section length: unspecified (64 bits)
    put32(0xFFFFFFFF);
    put32(28);
    const bool nano = format == CaptureFormat::PcapNgNano;
    const std::uint32_t idb_length = 20 + (nano ? 12 : 0);
    put32(1);
    put32(idb_length);
    put16(static_cast<std::uint16_t>(lt));
    put16(0);
    put32(snaplen);
    if (nano) {
      put16(9);  // if_tsresol
      put16(1);
      out_.push_back(9);  // 10^-9
      out_.insert(out_.end(), 3, 0);
      put16(0);  // opt_endofopt
      put16(0);
    }
    put32(idb_length);
    return;
  }
  big_endian_ = format == CaptureFormat::PcapMicroBigEndian;
  put32(format == CaptureFormat::PcapNano ? 0xA1B23C4D : 0xA1B2C3D4);
  put16(2);
  put16(4);
  put32(0);  // thiszone
  put32(0);  // sigfigs
  put32(snaplen);
  put32(lt);
}

void CaptureBuilder::put16(std::uint16_t v) {
  if (big_endian_) {
    be16(out_, v);
  } else {
    out_.push_back(static_cast<std::uint8_t>(v));
    out_.push_back(static_cast<std::uint8_t>(v >> 8));
  }
}
void CaptureBuilder::put32(std::uint32_t v) {
  if (big_endian_) {
    be32(out_, v);
  } else {
    put16(static_cast<std::uint16_t>(v));
    put16(static_cast<std::uint16_t>(v >> 16));
  }
}

CaptureBuilder& CaptureBuilder::add(std::uint64_t ts_ns, const Bytes& frame, std::optional<std::size_t> captured) {
  const std::size_t caplen = captured.value_or(frame.size());
  if (caplen > frame.size()) throw std::invalid_argument("captured > frame size");
  switch (format_) {
    case CaptureFormat::PcapMicro:
    case CaptureFormat::PcapMicroBigEndian:
    case CaptureFormat::PcapNano: {
      const bool nano = format_ == CaptureFormat::PcapNano;
      put32(static_cast<std::uint32_t>(ts_ns / 1'000'000'000));
      put32(static_cast<std::uint32_t>((ts_ns % 1'000'000'000) / (nano ? 1 : 1000)));
      put32(static_cast<std::uint32_t>(caplen));
      put32(static_cast<std::uint32_t>(frame.size()));
      out_.insert(out_.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(caplen));
      break;
    }
    case CaptureFormat::PcapNg:
    case CaptureFormat::PcapNgNano: {
      const std::uint64_t units = format_ == CaptureFormat::PcapNgNano ? ts_ns : ts_ns / 1000;
      const std::size_t padded = (caplen + 3) / 4 * 4;
      const auto total = static_cast<std::uint32_t>(32 + padded);
      put32(6);  // enhanced packet block
      put32(total);
      put32(0);  // interface 0
      put32(static_cast<std::uint32_t>(units >> 32));
      put32(static_cast<std::uint32_t>(units));
      put32(static_cast<std::uint32_t>(caplen));
      put32(static_cast<std::uint32_t>(frame.size()));
      out_.insert(out_.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(caplen));
      out_.insert(out_.end(), padded - caplen, 0);
      put32(total);
      break;
    }
  }
  ++records_;
  return *this;
}

Bytes ipv4_udp(const UdpSpec& spec, std::span<const std::uint8_t> payload) {
  Bytes ip = ipv4_header(17, spec.src_ip, spec.dst_ip, 8 + payload.size(), spec.flags_fragment, spec.ip_total_length);
  be16(ip, spec.src_port);
  be16(ip, spec.dst_port);
  be16(ip, spec.udp_length.value_or(static_cast<std::uint16_t>(8 + payload.size())));
  be16(ip, 0);
  append(ip, payload);
  return ip;
}

Bytes ipv4_tcp(std::uint16_t dst_port, std::span<const std::uint8_t> payload) {
  Bytes ip = ipv4_header(6, ipv4(192, 168, 1, 77), ipv4(192, 168, 1, 201), 20 + payload.size(), 0x4000, {});
  be16(ip, 40000);
  be16(ip, dst_port);
  be32(ip, 1);       // sequence
  be32(ip, 0);       // ack
  ip.push_back(0x50);  // 5 words
  ip.push_back(0x02);  // SYN
  be16(ip, 65535);
  be16(ip, 0);
  be16(ip, 0);
  append(ip, payload);
  return ip;
}

Bytes ipv6_udp(std::uint16_t dst_port, std::span<const std::uint8_t> payload) {
  Bytes ip;
  be32(ip, 0x60000000);
  be16(ip, static_cast<std::uint16_t>(8 + payload.size()));
  ip.push_back(17);
  ip.push_back(64);
  ip.insert(ip.end(), 32, 0);  // :: -> ::
  ip[8 + 15] = 1;
  ip[24 + 15] = 1;
  be16(ip, 2368);
  be16(ip, dst_port);
  be16(ip, static_cast<std::uint16_t>(8 + payload.size()));
  be16(ip, 0);
  append(ip, payload);
  return ip;
}

Bytes arp_request() {
  Bytes a;
  be16(a, 1);       // Ethernet
  be16(a, 0x0800);  // IPv4
  a.push_back(6);
  a.push_back(4);
  be16(a, 1);  // request
  const std::uint8_t mac[6] = {0x02, 0, 0, 0, 0, 1};
  append(a, {mac, 6});
  be32(a, ipv4(192, 168, 1, 77));
  a.insert(a.end(), 6, 0);
  be32(a, ipv4(192, 168, 1, 201));
  return a;
}

Bytes ethernet(std::uint16_t ethertype, const Bytes& payload, const std::vector<std::uint16_t>& vlan_tpids) {
  Bytes f(6, 0xFF);
  const std::uint8_t src[6] = {0x60, 0x76, 0x88, 0x20, 0x12, 0x6E};
  append(f, {src, 6});
  std::uint16_t vid = 100;
  for (const std::uint16_t tpid : vlan_tpids) {
    be16(f, tpid);
    be16(f, vid++);  // priority 0, VLAN id
  }
  be16(f, ethertype);
  append(f, payload);
  return f;
}

Bytes linux_sll(std::uint16_t ethertype, const Bytes& payload) {
  Bytes f;
  be16(f, 1);  // packet type: broadcast
  be16(f, 1);  // ARPHRD_ETHER
  be16(f, 6);
  const std::uint8_t addr[8] = {0x60, 0x76, 0x88, 0x20, 0x12, 0x6E, 0, 0};
  append(f, {addr, 8});
  be16(f, ethertype);
  append(f, payload);
  return f;
}

Bytes linux_sll2(std::uint16_t ethertype, const Bytes& payload) {
  Bytes f;
  be16(f, ethertype);
  be16(f, 0);  // reserved
  be32(f, 3);  // interface index
  be16(f, 1);  // ARPHRD_ETHER
  f.push_back(1);  // broadcast
  f.push_back(6);
  const std::uint8_t addr[8] = {0x60, 0x76, 0x88, 0x20, 0x12, 0x6E, 0, 0};
  append(f, {addr, 8});
  append(f, payload);
  return f;
}

Bytes bsd_loopback(const Bytes& ip_packet) {
  Bytes f = {2, 0, 0, 0};
  append(f, ip_packet);
  return f;
}

Bytes numbered_payload(std::size_t size, std::uint32_t index) {
  Bytes p(size);
  for (std::size_t i = 0; i < size; ++i) p[i] = static_cast<std::uint8_t>((i * 7 + index * 13 + (index >> 8)) & 0xFF);
  if (size >= 4) {
    p[0] = static_cast<std::uint8_t>(index);
    p[1] = static_cast<std::uint8_t>(index >> 8);
    p[2] = static_cast<std::uint8_t>(index >> 16);
    p[3] = static_cast<std::uint8_t>(index >> 24);
  }
  return p;
}

}  // namespace tnr::test
