// open_can_bus(): the one place that turns a CAN bus URI into a bus.
//   can://IFACE      SocketCAN raw socket on IFACE ("any" = every CAN interface)
//   candump://FILE   replay of a can-utils log (read-only)
#include <cmath>
#include <initializer_list>

#include "tnr/drivers/can_bus.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "tnr/drivers/socketcan_bus.hpp"

namespace tnr::drivers {
namespace {

constexpr std::string_view kCanScheme = "can://";
constexpr std::string_view kCandumpScheme = "candump://";

// Joins pieces by append(): `"literal" + std::string(...)` trips a GCC 12 -Wrestrict false positive.
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (const std::string_view p : parts) s.append(p);
  return s;
}

CanOpenResult bad(std::string_view uri, std::string_view why) {
  CanOpenResult r;
  r.error = cat({"bad CAN bus URI '", uri, "': ", why});
  r.bad_input = true;
  return r;
}

}  // namespace

const char* to_string(CanReadStatus s) noexcept {
  switch (s) {
    case CanReadStatus::Frame: return "frame";
    case CanReadStatus::Timeout: return "timeout";
    case CanReadStatus::EndOfStream: return "end of stream";
    case CanReadStatus::Error: return "error";
  }
  return "unknown";
}

CanOpenResult open_can_bus(std::string_view uri, const CanBusOptions& options) {
  if (!std::isfinite(options.replay_speed) || options.replay_speed < 0) {
    return bad(uri, "replay speed must be a finite number >= 0 (0 = as fast as possible)");
  }
  if (uri.starts_with(kCanScheme)) {
    const std::string_view interface = uri.substr(kCanScheme.size());
    if (interface.empty()) return bad(uri, "no interface given; expected can://IFACE, e.g. can://can0");
    SocketCanOpenResult s = SocketCanBus::open_interface(interface, options);
    CanOpenResult r;
    r.bus = std::move(s.bus);
    r.error = std::move(s.error);
    r.bad_input = s.bad_input;  // a missing interface or kernel support is the system's state
    return r;
  }
  if (uri.starts_with(kCandumpScheme)) {
    const std::string_view path = uri.substr(kCandumpScheme.size());
    if (path.empty()) return bad(uri, "no log file given; expected candump://FILE");
    return CandumpBus::open(std::string(path), options, std::string(uri));
  }
  if (const auto sep = uri.find("://"); sep != std::string_view::npos) {
    return bad(uri, cat({"unknown scheme '", uri.substr(0, sep), "' (expected can:// or candump://)"}));
  }
  return bad(uri, "expected can://IFACE or candump://FILE");
}

}  // namespace tnr::drivers
