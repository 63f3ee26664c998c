#pragma once
// The simulated HDL-32E's socket: UDP from the sensor's address (bound, so the source address
// is the one a `udp://SENSOR:P` source accepts whatever the routing says) to the robot PC's,
// unconnected, so a port nobody listens on yet costs nothing (no ICMP refusal comes back to an
// unconnected socket). 127.0.0.1 to 127.0.0.1 by default; the robot's own addresses
// (192.168.1.201 -> the PC) inside a network namespace. No allocation per datagram.
#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace tnr::sim {

class SensorSender {
 public:
  // Null with a one-line `error` when an address is not dotted IPv4 or the socket cannot be
  // made or bound (the address is not this host's).
  static std::unique_ptr<SensorSender> open(const std::string& from_ip, const std::string& to_ip, std::string& error);
  ~SensorSender();
  SensorSender(const SensorSender&) = delete;
  SensorSender& operator=(const SensorSender&) = delete;

  // One datagram to to_ip:port; false when the kernel refused it (counted).
  bool send(std::uint16_t port, const std::uint8_t* data, std::size_t size) noexcept;
  std::uint64_t failures() const noexcept { return failures_; }
  int last_error() const noexcept { return last_error_; }  // errno of the last failure

 private:
  SensorSender(int fd, in_addr to) noexcept : fd_(fd), to_(to) {}
  int fd_ = -1;
  in_addr to_{};
  std::uint64_t failures_ = 0;
  int last_error_ = 0;
};

}  // namespace tnr::sim
