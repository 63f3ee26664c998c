#include "sensor_sender.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tnr::sim {
namespace {

sockaddr_in address(in_addr ip, std::uint16_t port) noexcept {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr = ip;
  a.sin_port = htons(port);
  return a;
}

}  // namespace

std::unique_ptr<SensorSender> SensorSender::open(const std::string& from_ip, const std::string& to_ip, std::string& error) {
  in_addr from{}, to{};
  if (::inet_pton(AF_INET, from_ip.c_str(), &from) != 1 || ::inet_pton(AF_INET, to_ip.c_str(), &to) != 1) {
    error = "lidar socket: not an IPv4 address: " + (::inet_pton(AF_INET, from_ip.c_str(), &from) != 1 ? from_ip : to_ip);
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = std::string("lidar socket: ") + std::strerror(errno);
    return nullptr;
  }
  const sockaddr_in self = address(from, 0);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&self), sizeof self) != 0) {
    error = "lidar socket: bind " + from_ip + ": " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<SensorSender>(new SensorSender(fd, to));
}

SensorSender::~SensorSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool SensorSender::send(std::uint16_t port, const std::uint8_t* data, std::size_t size) noexcept {
  const sockaddr_in to = address(to_, port);
  for (;;) {
    const ssize_t n = ::sendto(fd_, data, size, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    if (n == static_cast<ssize_t>(size)) return true;
    if (n < 0 && errno == EINTR) continue;
    last_error_ = n < 0 ? errno : EMSGSIZE;
    ++failures_;
    return false;
  }
}

}  // namespace tnr::sim
