#pragma once
// An independent writer of capture byte streams for tests: classic pcap (µs or ns, either
// byte order) and pcapng, holding frames built here byte by byte (Ethernet with VLAN tags,
// Linux cooked SLL / SLL2, raw IPv4, BSD loopback; IPv4/UDP, TCP, ARP, IPv6, fragments).
// It shares no code with the drivers, so a test that reads its output checks the reader
// against a second implementation of the formats, not against itself.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tnr::test {

using Bytes = std::vector<std::uint8_t>;

// PcapNg: microsecond stamps (the default resolution); PcapNgNano: if_tsresol = 9.
enum class CaptureFormat { PcapMicro, PcapNano, PcapMicroBigEndian, PcapNg, PcapNgNano };

// LINKTYPE_* values as written in files (tcpdump.org/linktypes.html).
enum class LinkType : std::uint32_t { Null = 0, Ethernet = 1, Raw = 101, LinuxSll = 113, Ipv4 = 228, LinuxSll2 = 276 };

class CaptureBuilder {
 public:
  explicit CaptureBuilder(CaptureFormat format, LinkType link = LinkType::Ethernet, std::uint32_t snaplen = 65535);
  // Appends a record at `ts_ns` (ns since the epoch) holding `frame`, of which only the first
  // `captured` bytes are stored (default: all; fewer = cut by the snap length).
  CaptureBuilder& add(std::uint64_t ts_ns, const Bytes& frame, std::optional<std::size_t> captured = std::nullopt);
  const Bytes& bytes() const { return out_; }
  std::size_t records() const { return records_; }

 private:
  void put16(std::uint16_t v);
  void put32(std::uint32_t v);
  CaptureFormat format_;
  bool big_endian_ = false;
  Bytes out_;
  std::size_t records_ = 0;
};

std::uint32_t ipv4(std::uint8_t a, std::uint8_t b, std::uint8_t c, std::uint8_t d);

struct UdpSpec {
  std::uint32_t src_ip = ipv4(192, 168, 1, 201);
  std::uint32_t dst_ip = ipv4(255, 255, 255, 255);
  std::uint16_t src_port = 2368;
  std::uint16_t dst_port = 2368;
  std::optional<std::uint16_t> udp_length;  // default: 8 + payload
  std::optional<std::uint16_t> ip_total_length;  // default: correct
  std::uint16_t flags_fragment = 0x4000;    // DF; 0x2000 = more fragments, low 13 bits = offset
};

// An IPv4 packet carrying a UDP datagram (header checksum correct, UDP checksum 0).
Bytes ipv4_udp(const UdpSpec& spec, std::span<const std::uint8_t> payload);
// An IPv4 packet carrying a minimal TCP segment to `dst_port`.
Bytes ipv4_tcp(std::uint16_t dst_port, std::span<const std::uint8_t> payload);
// An IPv6 packet carrying a UDP datagram to `dst_port`.
Bytes ipv6_udp(std::uint16_t dst_port, std::span<const std::uint8_t> payload);
// An ARP request (the Ethernet payload, ethertype 0x0806).
Bytes arp_request();

inline constexpr std::uint16_t kEtherIpv4 = 0x0800, kEtherArp = 0x0806, kEtherIpv6 = 0x86DD;

// Link-layer wrappers. `vlan_tpids` lists the tag protocol ids, outermost first (0x8100, 0x88A8).
Bytes ethernet(std::uint16_t ethertype, const Bytes& payload, const std::vector<std::uint16_t>& vlan_tpids = {});
Bytes linux_sll(std::uint16_t ethertype, const Bytes& payload);
Bytes linux_sll2(std::uint16_t ethertype, const Bytes& payload);
Bytes bsd_loopback(const Bytes& ip_packet);  // AF_INET = 2, little-endian (as written on x86)

// A payload of `size` bytes whose content identifies `index` (for order and identity checks).
Bytes numbered_payload(std::size_t size, std::uint32_t index);

}  // namespace tnr::test
