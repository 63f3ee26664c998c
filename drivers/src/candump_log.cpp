#include "tnr/drivers/candump_log.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>
#include <utility>

#include "tnr/drivers/socketcan_bus.hpp"

namespace tnr::drivers {

namespace candump {
namespace {

using fw::can::kEffFlag;
using fw::can::kEffMask;
using fw::can::kErrFlag;
using fw::can::kRtrFlag;
using fw::can::kSffMask;

constexpr char kHex[] = "0123456789ABCDEF";
constexpr std::uint8_t kMaxRawDlc = 15;  // len8_dlc 9..15 stands for 8 bytes on the wire

int nibble(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool is_blank(char c) noexcept { return c == ' ' || c == '\t'; }

// What Linux accepts in an interface name (dev_valid_name): no space, '/' or ':'. Control
// characters are refused too, so a parsed name can always be written back.
bool interface_char(char c) noexcept {
  const auto u = static_cast<unsigned char>(c);
  return u > ' ' && u != 0x7F && c != '/' && c != ':';
}

LineStatus malformed(const char** why, const char* what) noexcept {
  if (why != nullptr) *why = what;
  return LineStatus::Malformed;
}

// "<id>#<data>" into `f` (already zeroed).
LineStatus parse_frame(std::string_view t, fw::can::Frame& f, const char** why) noexcept {
  const std::size_t hash = t.find('#');
  if (hash == std::string_view::npos) return malformed(why, "missing '#' after the id");
  if (hash != 3 && hash != 8) return malformed(why, "the id must have 3 (standard) or 8 (extended) hex digits");
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = nibble(t[i]);
    if (v < 0) return malformed(why, "the id is not hexadecimal");
    id = id << 4 | static_cast<std::uint32_t>(v);
  }
  if (hash == 3) {
    if (id > kSffMask) return malformed(why, "a 3-digit (standard) id above 7FF");
    f.can_id = id;
  } else if ((id & kErrFlag) != 0) {
    // can-utils writes error frames as 8 digits of id & (CAN_ERR_MASK | CAN_ERR_FLAG).
    if ((id & ~(kErrFlag | kEffMask)) != 0) return malformed(why, "an error frame id above 3FFFFFFF");
    f.can_id = id;
  } else {
    if (id > kEffMask) return malformed(why, "an 8-digit (extended) id above 1FFFFFFF");
    f.can_id = id | kEffFlag;  // can-utils: 8 digits without the error flag = extended frame
  }

  std::size_t i = hash + 1;
  if (i < t.size() && t[i] == '#') {
    if (why != nullptr) *why = "a CAN FD frame (##): not supported";
    return LineStatus::CanFd;
  }
  // Raw DLC: "_X" after exactly 8 bytes, X in 9..F.
  auto raw_dlc = [&](std::size_t at) -> int {
    if (at == t.size()) return 0;
    if (at + 2 != t.size() || t[at] != '_') return -1;
    const int d = nibble(t[at + 1]);
    return d > 8 && d <= kMaxRawDlc ? d : -1;
  };
  if (i < t.size() && (t[i] == 'R' || t[i] == 'r')) {
    f.can_id |= kRtrFlag;
    ++i;
    if (i < t.size()) {
      const int len = nibble(t[i]);
      if (len < 0 || len > 8) return malformed(why, "a remote request length must be 0..8");
      f.len = static_cast<std::uint8_t>(len);
      ++i;
    }
    const int dlc = f.len == 8 ? raw_dlc(i) : (i == t.size() ? 0 : -1);
    if (dlc < 0) return malformed(why, "text after the remote request length");
    f.len8_dlc = static_cast<std::uint8_t>(dlc);
    return LineStatus::Frame;
  }
  std::size_t n = 0;
  while (i < t.size() && n < 8) {
    if (t[i] == '.') ++i;  // can-utils' optional byte separator
    if (i == t.size()) break;
    const int hi = nibble(t[i]);
    const int lo = i + 1 < t.size() ? nibble(t[i + 1]) : -2;
    if (hi < 0 || lo == -1) return malformed(why, "a data byte is not hexadecimal");
    if (lo == -2) return malformed(why, "an odd number of data digits");
    f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
    i += 2;
  }
  f.len = static_cast<std::uint8_t>(n);
  if (i == t.size()) return LineStatus::Frame;
  // Here n == 8 and text follows: a ninth byte or a raw DLC.
  if (nibble(t[i]) >= 0 || t[i] == '.') return malformed(why, "more than 8 data bytes");
  const int dlc = raw_dlc(i);
  if (dlc < 0) return malformed(why, "a raw DLC must be '_' and one digit 9..F after 8 bytes");
  f.len8_dlc = static_cast<std::uint8_t>(dlc);
  return LineStatus::Frame;
}

char* put_hex(char* p, std::uint32_t v, int digits) noexcept {
  for (int d = digits - 1; d >= 0; --d) *p++ = kHex[(v >> (4 * d)) & 0xF];
  return p;
}

char* put_decimal(char* p, std::uint64_t v, int min_digits) noexcept {
  char tmp[20];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  for (int k = n; k < min_digits; ++k) *p++ = '0';
  while (n > 0) *p++ = tmp[--n];
  return p;
}

}  // namespace

LogTime to_log_time(double stamp_s) noexcept {
  if (!std::isfinite(stamp_s) || stamp_s <= 0) return {};
  if (stamp_s >= 18446744073709551615.0) return {~std::uint64_t{0}, 999'999'999};
  const double whole = std::floor(stamp_s);
  LogTime t{static_cast<std::uint64_t>(whole), 0};
  const auto ns = static_cast<std::uint64_t>(std::llround((stamp_s - whole) * 1e9));
  if (ns >= 1'000'000'000u) {
    ++t.sec;
  } else {
    t.nsec = static_cast<std::uint32_t>(ns);
  }
  return t;
}

double to_seconds(LogTime t) noexcept { return static_cast<double>(t.sec) + static_cast<double>(t.nsec) * 1e-9; }

LineStatus parse_line(std::string_view text, Line& out, const char** why) noexcept {
  out.frame = TimedFrame{};
  out.time = LogTime{};
  out.interface = {};
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || is_blank(text.back()))) text.remove_suffix(1);
  std::size_t i = 0;
  while (i < text.size() && is_blank(text[i])) ++i;
  text.remove_prefix(i);
  if (text.empty() || text[0] == '#' || text.starts_with("DROPCOUNT")) return LineStatus::Skip;

  if (text[0] != '(') return malformed(why, "expected '(' and a time at the start");
  i = 1;
  std::uint64_t sec = 0;
  std::size_t digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++digits) {
    const auto d = static_cast<std::uint64_t>(text[i] - '0');
    if (sec > (~std::uint64_t{0} - d) / 10) return malformed(why, "the time's seconds do not fit 64 bits");
    sec = sec * 10 + d;
  }
  if (digits == 0) return malformed(why, "the time has no seconds");
  if (i == text.size() || text[i] != '.') return malformed(why, "the time has no '.' and fraction");
  ++i;
  std::uint32_t frac = 0;
  digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++digits) {
    if (digits == 9) return malformed(why, "the time has more than 9 fraction digits");
    frac = frac * 10 + static_cast<std::uint32_t>(text[i] - '0');
  }
  if (digits == 0) return malformed(why, "the time has no fraction digits");
  for (std::size_t k = digits; k < 9; ++k) frac *= 10;
  if (i == text.size() || text[i] != ')') return malformed(why, "the time does not end with ')'");
  ++i;

  const std::size_t before_interface = i;
  while (i < text.size() && is_blank(text[i])) ++i;
  if (i == before_interface) return malformed(why, "no space after the time");
  const std::size_t interface_at = i;
  while (i < text.size() && !is_blank(text[i])) ++i;
  if (i == interface_at) return malformed(why, "no interface name");
  if (i - interface_at > kMaxInterfaceLength) return malformed(why, "an interface name longer than 15 characters");
  const std::string_view interface = text.substr(interface_at, i - interface_at);
  for (const char c : interface) {
    if (!interface_char(c)) return malformed(why, "an interface name with a control character, '/' or ':'");
  }
  const std::size_t before_frame = i;
  while (i < text.size() && is_blank(text[i])) ++i;
  if (i == before_frame || i == text.size()) return malformed(why, "no frame after the interface name");
  const std::size_t frame_at = i;
  while (i < text.size() && !is_blank(text[i])) ++i;
  if (i != text.size()) return malformed(why, "text after the frame");

  const LineStatus s = parse_frame(text.substr(frame_at), out.frame.frame, why);
  if (s != LineStatus::Frame) {
    out.frame.frame = fw::can::Frame{};
    return s;
  }
  out.time = LogTime{sec, frac};
  out.frame.stamp_s = to_seconds(out.time);
  out.interface = interface;
  return LineStatus::Frame;
}

std::size_t format_line(const fw::can::Frame& f, LogTime time, std::string_view interface, std::span<char> out,
                        int fraction_digits) noexcept {
  if (fraction_digits != 6 && fraction_digits != 9) return 0;
  if (interface.empty() || interface.size() > kMaxInterfaceLength) return 0;
  for (const char c : interface) {
    if (!interface_char(c)) return 0;
  }
  if (out.size() < kMaxFormattedLength) return 0;  // the longest line always fits: no per-field checks

  std::uint64_t sec = time.sec;
  std::uint32_t frac = time.nsec % 1'000'000'000u;
  if (fraction_digits == 6) {
    frac = (frac + 500) / 1000;  // nearest microsecond
    if (frac == 1'000'000u) {
      frac = 0;
      ++sec;
    }
  }
  char* p = out.data();
  *p++ = '(';
  p = put_decimal(p, sec, 10);
  *p++ = '.';
  p = put_decimal(p, frac, fraction_digits);
  *p++ = ')';
  *p++ = ' ';
  std::memcpy(p, interface.data(), interface.size());
  p += interface.size();
  *p++ = ' ';
  if (f.error()) {
    p = put_hex(p, f.can_id & (kEffMask | kErrFlag), 8);
  } else if (f.extended()) {
    p = put_hex(p, f.can_id & kEffMask, 8);
  } else {
    p = put_hex(p, f.can_id & kSffMask, 3);
  }
  *p++ = '#';
  const std::uint8_t len = f.len > 8 ? 8 : f.len;
  const bool raw_dlc = len == 8 && f.len8_dlc > 8 && f.len8_dlc <= kMaxRawDlc;
  if (f.remote()) {
    *p++ = 'R';
    if (len != 0) *p++ = kHex[len];
  } else {
    for (std::uint8_t k = 0; k < len; ++k) p = put_hex(p, f.data[k], 2);
  }
  if (raw_dlc) {
    *p++ = '_';
    *p++ = kHex[f.len8_dlc];
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - out.data());
}

}  // namespace candump

// ---------------------------------------------------------------------------------------------
// CandumpBus

namespace {
using Clock = std::chrono::steady_clock;
constexpr std::size_t kFileBuffer = 64 * 1024;
}  // namespace

CandumpBus::CandumpBus(const CanBusOptions& options, std::string uri) noexcept
    : options_(options), uri_(std::move(uri)) {}

CandumpBus::~CandumpBus() {
  if (file_ != nullptr) std::fclose(file_);
}

CanOpenResult CandumpBus::open(const std::string& path, const CanBusOptions& options, std::string uri) {
  CanOpenResult r;
  if (uri.empty()) uri = "candump://" + path;
  std::unique_ptr<CandumpBus> bus(new CandumpBus(options, std::move(uri)));
  auto failed = [&](const char* what, int error) {
    r.error = bus->uri_;
    r.error.append(": ").append(what).append(": ").append(std::strerror(error));
    r.bad_input = true;
    return std::move(r);
  };
  bus->file_ = std::fopen(path.c_str(), "rb");
  if (bus->file_ == nullptr) return failed("cannot open the log", errno);
  struct stat st{};
  if (::fstat(fileno(bus->file_), &st) != 0) return failed("cannot stat the log", errno);
  if (S_ISDIR(st.st_mode)) return failed("cannot read the log", EISDIR);
  std::setvbuf(bus->file_, nullptr, _IOFBF, kFileBuffer);  // stdio allocates it once, at the first read
  r.bus = std::move(bus);
  return r;
}

bool CandumpBus::write(const fw::can::Frame&) noexcept {
  ++counters_.write_failures;
  std::snprintf(message_.data(), message_.size(), "a log replay is read-only: frame not sent");
  return false;
}

void CandumpBus::report(const char* why) noexcept {
  if (++counters_.malformed <= kMalformedNamed) {
    const std::size_t used = std::strlen(first_malformed_.data());
    std::snprintf(first_malformed_.data() + used, first_malformed_.size() - used, "%sline %llu: %s", used ? "; " : "",
                  static_cast<unsigned long long>(line_number_), why != nullptr ? why : "malformed");
  }
  if (batch_count_++ == 0) {
    std::snprintf(message_.data(), message_.size(), "line %llu: %s",
                  static_cast<unsigned long long>(line_number_), why != nullptr ? why : "malformed");
    return;
  }
  // A run of bad lines in one read(): keep the first reason and say how far the run went.
  char* tail = std::strstr(message_.data(), " (and ");
  if (tail != nullptr) *tail = '\0';
  const std::size_t used = std::strlen(message_.data());
  std::snprintf(message_.data() + used, message_.size() - used, " (and %llu more malformed lines up to line %llu)",
                static_cast<unsigned long long>(batch_count_ - 1), static_cast<unsigned long long>(line_number_));
}

CanReadStatus CandumpBus::next_frame() noexcept {
  for (;;) {
    // getc_unlocked into a fixed buffer: no allocation, and a NUL byte is just a bad character.
    std::size_t n = 0;
    bool too_long = false;
    int c;
    while ((c = getc_unlocked(file_)) != EOF && c != '\n') {
      if (n < line_.size()) {
        line_[n++] = static_cast<char>(c);
      } else {
        too_long = true;
      }
    }
    if (c == EOF && std::ferror(file_) != 0) {
      std::snprintf(message_.data(), message_.size(), "read failed after line %llu: %s",
                    static_cast<unsigned long long>(line_number_), std::strerror(errno));
      ended_ = true;
      end_status_ = CanReadStatus::Error;
      return end_status_;
    }
    if (c == EOF && n == 0 && !too_long) {
      ended_ = true;
      end_status_ = CanReadStatus::EndOfStream;
      return end_status_;
    }
    ++line_number_;
    if (too_long) {
      report("longer than 256 characters");
      continue;
    }
    candump::Line line;
    const char* why = nullptr;
    switch (candump::parse_line(std::string_view(line_.data(), n), line, &why)) {
      case candump::LineStatus::Skip: continue;
      case candump::LineStatus::CanFd: ++fd_lines_; report(why); continue;
      case candump::LineStatus::Malformed: report(why); continue;
      case candump::LineStatus::Frame: break;
    }
    if (!started_) {
      started_ = true;
      first_stamp_s_ = line.frame.stamp_s;
      first_steady_ = Clock::now();
    }
    if (!can_frame_passes(options_, line.frame.frame)) {
      ++filtered_;
      continue;
    }
    pending_ = line.frame;
    pending_time_ = line.time;
    pending_interface_length_ = line.interface.size();
    std::memcpy(pending_interface_.data(), line.interface.data(), line.interface.size());
    return CanReadStatus::Frame;
  }
}

bool CandumpBus::due(std::chrono::milliseconds timeout) noexcept {
  // Measured from the first frame, not chained frame to frame, so the oversleep of each
  // sleep does not add up over a long replay.
  const double offset_s = (pending_.stamp_s - first_stamp_s_) / options_.replay_speed;
  const auto due_at = first_steady_ + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(std::max(offset_s, 0.0)));
  const auto now = Clock::now();
  if (due_at <= now) return true;
  if (due_at - now > timeout) {
    if (timeout > std::chrono::milliseconds::zero()) std::this_thread::sleep_for(timeout);
    return false;
  }
  std::this_thread::sleep_until(due_at);
  return true;
}

CanReadStatus CandumpBus::read(TimedFrame& out, std::chrono::milliseconds timeout) noexcept {
  if (!has_pending_) {
    if (ended_) return end_status_;
    batch_count_ = 0;
    const CanReadStatus s = next_frame();
    if (s != CanReadStatus::Frame) return s;
    has_pending_ = true;
  }
  if (options_.replay_speed > 0 && !due(timeout)) return CanReadStatus::Timeout;
  has_pending_ = false;
  out = pending_;
  last_time_ = pending_time_;
  last_interface_ = pending_interface_;
  last_interface_length_ = pending_interface_length_;
  ++counters_.frames_in;
  if (out.frame.error()) ++counters_.error_frames;
  return CanReadStatus::Frame;
}

// ---------------------------------------------------------------------------------------------
// CandumpWriter

CandumpWriter::CandumpWriter(std::string path, int fraction_digits) noexcept
    : path_(std::move(path)), fraction_digits_(fraction_digits) {}

CandumpWriter::~CandumpWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

CandumpWriterOpenResult CandumpWriter::open(const std::string& path, int fraction_digits) {
  CandumpWriterOpenResult r;
  if (fraction_digits != 6 && fraction_digits != 9) {
    r.error = path + ": fraction digits must be 6 (candump) or 9 (nanoseconds)";
    return r;
  }
  std::unique_ptr<CandumpWriter> w(new CandumpWriter(path, fraction_digits));
  w->file_ = std::fopen(path.c_str(), "wb");
  if (w->file_ == nullptr) {
    r.error = path + ": cannot create the log: " + std::strerror(errno);
    return r;
  }
  std::setvbuf(w->file_, nullptr, _IOFBF, kFileBuffer);
  r.writer = std::move(w);
  return r;
}

bool CandumpWriter::fail(const char* what, int error) noexcept {
  std::snprintf(message_.data(), message_.size(), "%s: %s%s%s", path_.c_str(), what, error != 0 ? ": " : "",
                error != 0 ? std::strerror(error) : "");
  return false;
}

bool CandumpWriter::write(const fw::can::Frame& frame, candump::LogTime time, std::string_view interface) noexcept {
  if (file_ == nullptr) return fail("write after close", 0);
  const std::size_t n = candump::format_line(frame, time, interface, line_, fraction_digits_);
  if (n == 0) return fail("interface name must be 1..15 characters without spaces", 0);
  if (std::fwrite(line_.data(), 1, n, file_) != n) return fail("write failed", errno);
  ++lines_;
  return true;
}

bool CandumpWriter::flush() noexcept {
  if (file_ == nullptr) return fail("flush after close", 0);
  return std::fflush(file_) == 0 || fail("flush failed", errno);
}

bool CandumpWriter::close() noexcept {
  if (file_ == nullptr) return true;
  const bool flushed = std::fflush(file_) == 0;
  const int flush_error = errno;
  const bool closed = std::fclose(file_) == 0;
  const int close_error = errno;
  file_ = nullptr;
  if (!flushed) return fail("flush failed", flush_error);
  if (!closed) return fail("close failed", close_error);
  return true;
}

}  // namespace tnr::drivers
