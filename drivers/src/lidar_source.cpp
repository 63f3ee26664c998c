// open_lidar_source(): the one place that turns a lidar URI into a source.
//   pcap://FILE or FILE          capture replay (PcapSource)
//   udp://SENSOR:PORT[?bind=ADDR&position_port=N&rcvbuf=BYTES]
//                                live sensor (UdpSource); SENSOR 0.0.0.0 = any sender, said explicitly
#include "tnr/drivers/lidar_source.hpp"

#include <arpa/inet.h>

#include <charconv>
#include <initializer_list>
#include <cmath>
#include <limits>
#include <optional>

#include "tnr/drivers/pcap_source.hpp"
#include "tnr/drivers/udp_source.hpp"

namespace tnr::drivers {
namespace {

constexpr std::string_view kUdpScheme = "udp://";
constexpr std::string_view kPcapScheme = "pcap://";
constexpr std::string_view kUdpForm = "udp://SENSOR_ADDR:PORT[?bind=ADDR&position_port=N&rcvbuf=BYTES]";

// Joins pieces by append(): `"literal" + std::string(...)` trips a GCC 12 -Wrestrict false positive.
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (const std::string_view p : parts) s.append(p);
  return s;
}

OpenResult bad(std::string_view uri, std::string_view why) {
  OpenResult r;
  r.error = cat({"bad lidar URI '", uri, "': ", why});
  r.bad_input = true;
  return r;
}

std::optional<std::uint32_t> parse_ipv4(std::string_view text) {
  const std::string s(text);
  in_addr a{};
  if (::inet_pton(AF_INET, s.c_str(), &a) != 1) return std::nullopt;  // dotted quad only, no names
  return ntohl(a.s_addr);
}

template <class Int>
std::optional<Int> parse_int(std::string_view text, Int lo, Int hi) {
  Int v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) return std::nullopt;
  return v;
}

OpenResult open_udp(std::string_view uri, const SourceOptions& options) {
  std::string_view rest = uri.substr(kUdpScheme.size());
  std::string_view query;
  if (const auto q = rest.find('?'); q != std::string_view::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) return bad(uri, cat({"missing :PORT; expected ", kUdpForm}));
  UdpSourceConfig config;
  const auto sensor = parse_ipv4(rest.substr(0, colon));
  if (!sensor) return bad(uri, "sensor address must be an IPv4 address (0.0.0.0 = any sender)");
  config.sensor_ip = *sensor;
  const auto port = parse_int<std::uint16_t>(rest.substr(colon + 1), 1, 65535);
  if (!port) return bad(uri, "data port must be 1..65535");
  config.data_port = *port;
  config.position_port = options.position_port;
  config.listen_position = options.position_port != 0;
  config.receive_buffer_bytes = options.receive_buffer_bytes;

  bool seen_bind = false, seen_position = false, seen_rcvbuf = false;
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const auto eq = item.find('=');
    if (eq == std::string_view::npos) return bad(uri, cat({"query item '", item, "' is not KEY=VALUE"}));
    const std::string_view key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "bind" && !seen_bind) {
      seen_bind = true;
      const auto ip = parse_ipv4(value);
      if (!ip) return bad(uri, "bind must be an IPv4 address");
      config.bind_ip = *ip;
    } else if (key == "position_port" && !seen_position) {
      seen_position = true;
      const auto p = parse_int<std::uint16_t>(value, 0, 65535);
      if (!p) return bad(uri, "position_port must be 0..65535 (0 = do not listen)");
      config.position_port = *p;
      config.listen_position = *p != 0;
    } else if (key == "rcvbuf" && !seen_rcvbuf) {
      seen_rcvbuf = true;
      const auto b = parse_int<int>(value, 1, std::numeric_limits<int>::max());
      if (!b) return bad(uri, "rcvbuf must be a positive number of bytes");
      config.receive_buffer_bytes = *b;
    } else if (key == "bind" || key == "position_port" || key == "rcvbuf") {
      return bad(uri, cat({"'", key, "' given twice"}));
    } else {
      return bad(uri, cat({"unknown query key '", key, "' (known: bind, position_port, rcvbuf)"}));
    }
  }
  if (config.listen_position && config.position_port == config.data_port) {
    return bad(uri, "data and position ports must differ");
  }
  UdpOpenResult u = UdpSource::open(config, std::string(uri));
  OpenResult r;
  r.source = std::move(u.source);
  r.error = std::move(u.error);
  return r;  // a socket that will not bind is the system's state, not the URI's fault
}

}  // namespace

const char* to_string(ReadStatus s) noexcept {
  switch (s) {
    case ReadStatus::Packet: return "packet";
    case ReadStatus::EndOfStream: return "end of stream";
    case ReadStatus::Timeout: return "timeout";
    case ReadStatus::Error: return "error";
  }
  return "unknown";
}

OpenResult open_lidar_source(std::string_view uri, const SourceOptions& options) {
  if (!std::isfinite(options.replay.speed) || options.replay.speed < 0) {
    return bad(uri, "replay speed must be a finite number >= 0 (0 = as fast as possible)");
  }
  if (uri.starts_with(kUdpScheme)) return open_udp(uri, options);

  std::string_view path = uri;
  if (uri.starts_with(kPcapScheme)) {
    path = uri.substr(kPcapScheme.size());
  } else if (const auto sep = uri.find("://"); sep != std::string_view::npos) {
    return bad(uri, cat({"unknown scheme '", uri.substr(0, sep), "' (expected udp:// or pcap://)"}));
  }
  if (path.empty()) return bad(uri, "no capture file given");
  PcapOpenResult p = PcapSource::open(std::string(path), options, std::string(uri));
  OpenResult r;
  r.source = std::move(p.source);
  r.error = std::move(p.error);
  r.bad_input = p.bad_input;
  return r;
}

}  // namespace tnr::drivers
