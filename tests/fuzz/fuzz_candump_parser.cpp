// libFuzzer target for the candump log line parser: any bytes must parse or be refused without
// a crash or an out-of-bounds read (build with ASan/UBSan), and every line that parses must
// re-write (format_line, nanosecond fraction) to text that parses to the same frame, time and
// interface: the writer and the parser agree on everything the parser can produce.
//   ./fuzz_candump_parser -max_len=512 -max_total_time=30
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "tnr/drivers/candump_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tnr::drivers::candump;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Line first;
  const char* why = nullptr;
  const LineStatus s = parse_line(text, first, &why);
  if ((s == LineStatus::Malformed || s == LineStatus::CanFd) && why == nullptr) std::abort();
  if (s != LineStatus::Frame) return 0;

  const tnr::fw::can::Frame& f = first.frame.frame;
  if (f.len > 8 || (f.len8_dlc != 0 && (f.len != 8 || f.len8_dlc < 9 || f.len8_dlc > 15))) std::abort();
  if (first.time.nsec >= 1'000'000'000u || first.interface.empty() || first.interface.size() > kMaxInterfaceLength) {
    std::abort();
  }
  std::array<char, kMaxFormattedLength> line{};
  const std::size_t n = format_line(f, first.time, first.interface, line, 9);
  if (n == 0 || n > line.size() || line[n - 1] != '\n') std::abort();
  Line second;
  if (parse_line(std::string_view(line.data(), n), second) != LineStatus::Frame) std::abort();
  if (std::memcmp(&second.frame.frame, &f, sizeof f) != 0) std::abort();
  if (!(second.time == first.time) || second.interface != first.interface) std::abort();
  return 0;
}
