#pragma once
// One captured frame <-> one IPv4/UDP datagram. Internal to the drivers library: the pcap
// reader unwraps frames with parse_udp_frame(), the pcap writer wraps packets with
// build_ethernet_udp_frame(). Pure byte work: no I/O, no allocation, no exceptions.
// Header-only (inline) because exactly two translation units of this library use it.
#include <pcap/dlt.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <cstdint>
#include <span>

#include "tnr/drivers/lidar_packet.hpp"

namespace tnr::drivers::detail {

struct UdpDatagram {
  std::uint32_t source_ip = 0;  // host byte order
  std::uint32_t dest_ip = 0;
  std::uint16_t source_port = 0;
  std::uint16_t dest_port = 0;
  std::span<const std::uint8_t> payload;  // points into the frame
};

// True for the libpcap DLT_* values parse_udp_frame() understands: Ethernet (with VLAN tags),
// Linux cooked SLL and SLL2, raw IP (DLT_RAW, DLT_IPV4) and BSD loopback (DLT_NULL, DLT_LOOP).
inline bool is_supported_link_type(int dlt) noexcept;

// Fills `out` and returns true when `frame` holds an unfragmented IPv4/UDP datagram. The
// payload length comes from the UDP length field, cut to the bytes actually present: the IPv4
// total length is not trusted (a real HDL-32E position-packet capture has it wrong).
// Checksums are not verified: captures taken on the sending host hold offloaded, unfilled ones.
inline bool parse_udp_frame(int dlt, std::span<const std::uint8_t> frame, UdpDatagram& out) noexcept;

inline constexpr std::size_t kEthernetHeaderSize = 14;
inline constexpr std::size_t kIpv4HeaderSize = 20;
inline constexpr std::size_t kUdpHeaderSize = 8;
inline constexpr std::size_t kFrameOverhead = kEthernetHeaderSize + kIpv4HeaderSize + kUdpHeaderSize;
inline constexpr std::size_t kMaxFrameSize = kFrameOverhead + fw::hdl32e::kDataPacketSize;

// Writes `packet` as an Ethernet II / IPv4 / UDP frame into `out` and returns the frame length.
// The IPv4 header checksum is computed; the UDP checksum is 0 ("none", legal for IPv4). MACs:
// broadcast or multicast for such destinations, else locally administered 02:00:<IPv4 address>,
// so a reader can tell the frame was rebuilt, not captured.
inline std::size_t build_ethernet_udp_frame(const LidarPacket& packet, std::uint16_t ip_id,
                                            std::span<std::uint8_t, kMaxFrameSize> out) noexcept;

// RFC 1071 one's-complement sum over an IPv4 header whose checksum field is zero.
inline std::uint16_t ipv4_header_checksum(std::span<const std::uint8_t> header) noexcept;

// ---- implementation ----
inline constexpr std::uint16_t kEtherTypeIpv4 = 0x0800;
inline constexpr std::uint16_t kEtherTypeVlan = 0x8100;      // 802.1Q
inline constexpr std::uint16_t kEtherTypeQinQ = 0x88A8;      // 802.1ad service tag
inline constexpr std::uint16_t kEtherTypeQinQOld = 0x9100;   // pre-standard QinQ, still seen on switches
inline constexpr int kMaxVlanTags = 4;                       // more than real networks stack
inline constexpr std::uint32_t kAfInet = 2;                  // AF_INET on every BSD and Linux
inline constexpr std::uint8_t kIpProtoUdp = 17;

inline std::uint16_t load_be16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
inline std::uint32_t load_be32(const std::uint8_t* p) noexcept {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}
inline void store_be16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
inline void store_be32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
inline bool is_vlan(std::uint16_t ethertype) noexcept {
  return ethertype == kEtherTypeVlan || ethertype == kEtherTypeQinQ || ethertype == kEtherTypeQinQOld;
}

inline bool parse_ipv4_udp(std::span<const std::uint8_t> ip, UdpDatagram& out) noexcept {
  if (ip.size() < kIpv4HeaderSize || (ip[0] >> 4) != 4) return false;
  const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
  if (ihl < kIpv4HeaderSize || ip.size() < ihl + kUdpHeaderSize) return false;
  if (ip[9] != kIpProtoUdp) return false;
  // Any fragment (more-fragments flag or a non-zero offset) is skipped: a lidar datagram fits
  // one Ethernet frame, so a fragment is foreign traffic; reassembly would need memory per flow.
  if ((load_be16(&ip[6]) & 0x3FFF) != 0) return false;
  const std::uint8_t* udp = ip.data() + ihl;
  const std::uint16_t udp_length = load_be16(udp + 4);
  if (udp_length < kUdpHeaderSize) return false;
  const std::size_t present = ip.size() - ihl - kUdpHeaderSize;
  out.source_ip = load_be32(&ip[12]);
  out.dest_ip = load_be32(&ip[16]);
  out.source_port = load_be16(udp);
  out.dest_port = load_be16(udp + 2);
  out.payload = {udp + kUdpHeaderSize, std::min<std::size_t>(udp_length - kUdpHeaderSize, present)};
  return true;
}


inline bool is_supported_link_type(int dlt) noexcept {
  switch (dlt) {
    case DLT_EN10MB:
    case DLT_LINUX_SLL:
    case DLT_LINUX_SLL2:
    case DLT_RAW:
    case DLT_IPV4:
    case DLT_NULL:
    case DLT_LOOP:
      return true;
    default:
      return false;
  }
}

inline bool parse_udp_frame(int dlt, std::span<const std::uint8_t> frame, UdpDatagram& out) noexcept {
  const std::uint8_t* p = frame.data();
  std::size_t offset = 0;
  std::uint16_t ethertype = 0;
  switch (dlt) {
    case DLT_EN10MB:  // dst MAC, src MAC, ethertype
      if (frame.size() < 14) return false;
      ethertype = load_be16(p + 12);
      offset = 14;
      break;
    case DLT_LINUX_SLL:  // packet type, ARPHRD, address length, 8-byte address, protocol
      if (frame.size() < 16) return false;
      ethertype = load_be16(p + 14);
      offset = 16;
      break;
    case DLT_LINUX_SLL2:  // protocol, reserved, ifindex, ARPHRD, packet type, address length, address
      if (frame.size() < 20) return false;
      ethertype = load_be16(p);
      offset = 20;
      break;
    case DLT_RAW:
    case DLT_IPV4:
      return parse_ipv4_udp(frame, out);  // the version nibble rejects IPv6 in DLT_RAW
    case DLT_NULL: {  // 4-byte address family in the *capturing* host's byte order
      if (frame.size() < 4) return false;
      const std::uint32_t le = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[3]) << 24);
      if (le != kAfInet && load_be32(p) != kAfInet) return false;
      return parse_ipv4_udp(frame.subspan(4), out);
    }
    case DLT_LOOP:  // like DLT_NULL, always network byte order
      if (frame.size() < 4 || load_be32(p) != kAfInet) return false;
      return parse_ipv4_udp(frame.subspan(4), out);
    default:
      return false;
  }
  for (int tags = 0; is_vlan(ethertype); ++tags) {  // TCI, then the inner ethertype
    if (tags == kMaxVlanTags || frame.size() < offset + 4) return false;
    ethertype = load_be16(p + offset + 2);
    offset += 4;
  }
  if (ethertype != kEtherTypeIpv4) return false;
  return parse_ipv4_udp(frame.subspan(offset), out);
}

inline std::uint16_t ipv4_header_checksum(std::span<const std::uint8_t> header) noexcept {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < header.size(); i += 2) sum += load_be16(&header[i]);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}

inline std::size_t build_ethernet_udp_frame(const LidarPacket& packet, std::uint16_t ip_id,
                                            std::span<std::uint8_t, kMaxFrameSize> out) noexcept {
  const std::size_t payload = std::min<std::size_t>(packet.size, packet.bytes.size());
  std::uint8_t* eth = out.data();
  // Destination MAC: what the sender's stack would have used for this IPv4 destination.
  if (packet.dest_ip == 0xFFFFFFFFu || (packet.dest_ip & 0xFF) == 0xFF) {
    std::memset(eth, 0xFF, 6);  // limited or (assumed /24) directed broadcast
  } else if ((packet.dest_ip >> 28) == 0xE) {  // 224.0.0.0/4: RFC 1112 multicast MAC
    const std::uint8_t mc[6] = {0x01, 0x00, 0x5E, static_cast<std::uint8_t>((packet.dest_ip >> 16) & 0x7F),
                                static_cast<std::uint8_t>(packet.dest_ip >> 8), static_cast<std::uint8_t>(packet.dest_ip)};
    std::memcpy(eth, mc, 6);
  } else {
    eth[0] = 0x02;
    eth[1] = 0x00;
    store_be32(eth + 2, packet.dest_ip);
  }
  eth[6] = 0x02;
  eth[7] = 0x00;
  store_be32(eth + 8, packet.source_ip);
  store_be16(eth + 12, kEtherTypeIpv4);

  std::uint8_t* ip = eth + kEthernetHeaderSize;
  ip[0] = 0x45;  // IPv4, 5 words of header
  ip[1] = 0;
  store_be16(ip + 2, static_cast<std::uint16_t>(kIpv4HeaderSize + kUdpHeaderSize + payload));
  store_be16(ip + 4, ip_id);
  store_be16(ip + 6, 0x4000);  // don't fragment, as the HDL-32E sends
  ip[8] = 64;                  // TTL
  ip[9] = kIpProtoUdp;
  store_be16(ip + 10, 0);
  store_be32(ip + 12, packet.source_ip);
  store_be32(ip + 16, packet.dest_ip);
  store_be16(ip + 10, ipv4_header_checksum({ip, kIpv4HeaderSize}));

  std::uint8_t* udp = ip + kIpv4HeaderSize;
  store_be16(udp, packet.source_port);
  store_be16(udp + 2, packet.dest_port);
  store_be16(udp + 4, static_cast<std::uint16_t>(kUdpHeaderSize + payload));
  store_be16(udp + 6, 0);
  std::memcpy(udp + kUdpHeaderSize, packet.bytes.data(), payload);
  return kFrameOverhead + payload;
}

}  // namespace tnr::drivers::detail
