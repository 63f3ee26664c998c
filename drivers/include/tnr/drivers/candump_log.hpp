#pragma once
// can-utils log files (`candump -l`, replayed by canplayer), one frame a line:
//   (1700000000.123456) vcan0 02020482#F964F202
// The line parser and formatter work in caller memory (no allocation); CandumpBus replays a
// log as a read-only CanBus (candump://FILE) and CandumpWriter writes one (`tnr base record`).
// Format as can-utils lib.c reads and writes it:
//   - time: "(SECONDS.FRACTION)", candump writes %010 and 6 digits; 1..9 fraction digits are
//     read (nanosecond logs from other tools), so a stamp survives a re-write exactly;
//   - id: 3 hex digits = 11-bit standard id; 8 digits = 29-bit extended id, or an error frame
//     when 0x20000000 is set (then EFF stays clear, as the kernel delivers it);
//   - data: 0..8 bytes as hex pairs ('.' separators allowed), "R" or "R<len>" for a remote
//     request, "_<dlc>" after 8 bytes for a raw DLC 9..F (len8_dlc);
//   - "##" = a CAN FD frame: reported as unsupported (the Husky buses are classic CAN).
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "tnr/drivers/can_bus.hpp"

namespace tnr::drivers {

namespace candump {

// A log time kept exact (a double holds only ~0.2 µs at 1.7e9 s).
struct LogTime {
  std::uint64_t sec = 0;
  std::uint32_t nsec = 0;  // 0..999'999'999
  friend bool operator==(const LogTime&, const LogTime&) = default;
};
// Rounds to the nearest nanosecond; negative and non-finite stamps give 0.
LogTime to_log_time(double stamp_s) noexcept;
double to_seconds(LogTime t) noexcept;

enum class LineStatus : std::uint8_t {
  Frame,      // `out` holds the frame
  Skip,       // blank, a '#' comment, or candump's "DROPCOUNT: ..." notice: no frame, no fault
  Malformed,  // `why` says what is wrong
  CanFd,      // a valid-looking "##" CAN FD line: not supported
};

struct Line {
  TimedFrame frame;              // stamp_s = to_seconds(time)
  LogTime time;                  // exact, as written
  std::string_view interface;    // points into the parsed text
};

inline constexpr std::size_t kMaxInterfaceLength = 15;  // IFNAMSIZ - 1
// The longest line format_line() writes: "(" 20 "." 9 ") " 15 " " "12345678#" 16 "_F" "\n".
inline constexpr std::size_t kMaxFormattedLength = 1 + 20 + 1 + 9 + 2 + kMaxInterfaceLength + 1 + 9 + 16 + 2 + 1;

// Parses one line (a trailing "\n" or "\r\n" is allowed). `why`, when not null, receives a
// static string for Malformed and CanFd. Never allocates, never throws.
LineStatus parse_line(std::string_view text, Line& out, const char** why = nullptr) noexcept;

// Writes one line with its "\n" into `out`, exactly as candump -l does (uppercase hex, %010
// seconds, 6 fraction digits; 9 keeps nanoseconds). Returns the length, or 0 when `out` is
// shorter than kMaxFormattedLength (so no field needs its own check), the interface is empty, longer than 15 or holds a space, a control
// character, '/' or ':' (what Linux refuses; the parser refuses the same), or fraction_digits
// is not 6 or 9.
std::size_t format_line(const fw::can::Frame& frame, LogTime time, std::string_view interface, std::span<char> out,
                        int fraction_digits = 6) noexcept;

}  // namespace candump

class CandumpBus;

// Replays candump://FILE. read() delivers the frames with the log's times (stamp_s) in file
// order, applying options.filters and options.error_frames as a socket would. A malformed
// line (or a CAN FD one) is counted in counters().malformed, described on message() with its
// line number ("line 7: ..."), and skipped. EndOfStream at the end of the file.
class CandumpBus final : public CanBus {
 public:
  // bad_input when the file cannot be opened. `uri` is what uri() reports ("candump://" + path
  // by default).
  static CanOpenResult open(const std::string& path, const CanBusOptions& options, std::string uri = {});
  ~CandumpBus() override;

  // At replay_speed s > 0 a frame is held until it is due (first frame's steady time + elapsed
  // log time / s); if that is more than `timeout` away the call sleeps `timeout` and returns
  // Timeout, keeping the frame for the next call.
  CanReadStatus read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept override;
  bool write(const fw::can::Frame& frame) noexcept override;  // read-only: false, counted
  const CanBusCounters& counters() const noexcept override { return counters_; }
  std::string_view message() const noexcept override { return message_.data(); }
  std::string_view uri() const noexcept override { return uri_; }
  std::string_view first_malformed() const noexcept override { return first_malformed_.data(); }
  static constexpr std::uint64_t kMalformedNamed = 3;  // lines first_malformed() names

  // Of the last frame read(): its interface name as logged and its exact log time.
  std::string_view interface_name() const noexcept { return {last_interface_.data(), last_interface_length_}; }
  candump::LogTime last_time() const noexcept { return last_time_; }
  std::uint64_t lines() const noexcept { return line_number_; }       // lines read so far
  std::uint64_t fd_lines() const noexcept { return fd_lines_; }       // of counters().malformed
  std::uint64_t filtered() const noexcept { return filtered_; }       // frames the filters dropped

 private:
  CandumpBus(const CanBusOptions& options, std::string uri) noexcept;
  // The next frame that passes the filters, without pacing.
  CanReadStatus next_frame() noexcept;
  bool due(std::chrono::milliseconds timeout) noexcept;
  void report(const char* why) noexcept;  // a malformed line: count it, say which

  std::FILE* file_ = nullptr;
  CanBusOptions options_;
  std::string uri_;
  CanBusCounters counters_;
  std::uint64_t line_number_ = 0, fd_lines_ = 0, filtered_ = 0;
  // Malformed lines met by one read(), so a run of them is reported whole.
  std::uint64_t batch_count_ = 0;
  bool ended_ = false;
  CanReadStatus end_status_ = CanReadStatus::EndOfStream;

  // The frame parsed last (delivered, or held back by pacing) and what read() reports about it.
  TimedFrame pending_{};
  candump::LogTime pending_time_{};
  std::array<char, candump::kMaxInterfaceLength + 1> pending_interface_{};
  std::size_t pending_interface_length_ = 0;
  bool has_pending_ = false;
  candump::LogTime last_time_{};
  std::array<char, candump::kMaxInterfaceLength + 1> last_interface_{};
  std::size_t last_interface_length_ = 0;

  bool started_ = false;  // pacing: log time and steady time of the first frame
  double first_stamp_s_ = 0;
  std::chrono::steady_clock::time_point first_steady_{};

  // A CAN FD line with 64 bytes is ~170 characters; longer lines are malformed by definition.
  std::array<char, 256> line_{};
  std::array<char, 256> message_{};
  std::array<char, 384> first_malformed_{};
};

class CandumpWriter;

struct CandumpWriterOpenResult {
  std::unique_ptr<CandumpWriter> writer;  // null on failure
  std::string error;                      // one line: the path and the reason
};

// Writes a candump -l log through a buffered FILE (no allocation per line).
class CandumpWriter {
 public:
  // Creates (or truncates) `path`. fraction_digits: 6 = candump's format, 9 = nanoseconds.
  static CandumpWriterOpenResult open(const std::string& path, int fraction_digits = 6);
  ~CandumpWriter();  // closes if close() was not called (errors then go unreported)
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  // False when closed, the interface name is unusable, or the stream failed (message()).
  bool write(const fw::can::Frame& frame, candump::LogTime time, std::string_view interface) noexcept;
  bool write(const TimedFrame& frame, std::string_view interface) noexcept {
    return write(frame.frame, candump::to_log_time(frame.stamp_s), interface);
  }
  bool flush() noexcept;  // a crash then loses nothing written before
  bool close() noexcept;  // flushes and closes; twice is harmless

  std::uint64_t lines() const noexcept { return lines_; }
  const std::string& path() const noexcept { return path_; }
  std::string_view message() const noexcept { return message_.data(); }

 private:
  CandumpWriter(std::string path, int fraction_digits) noexcept;
  bool fail(const char* what, int error) noexcept;

  std::string path_;
  int fraction_digits_ = 6;
  std::FILE* file_ = nullptr;
  std::uint64_t lines_ = 0;
  std::array<char, candump::kMaxFormattedLength> line_{};
  std::array<char, 256> message_{};
};

}  // namespace tnr::drivers
