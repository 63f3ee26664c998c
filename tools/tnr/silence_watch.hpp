#pragma once
// "The sensor went quiet" / "it is back", for the recorders reading a live input: one line on
// stderr after kSilence without traffic, one when traffic returns. Shared by `tnr record` and
// `tnr base record`, so both report silence the same way.
#include <chrono>
#include <iostream>
#include <string>
#include <utility>

namespace tnr::tools {

class SilenceWatch {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr auto kSilence = std::chrono::seconds(1);

  // `who`: "tnr record: sensor"; `nothing`: "no lidar datagram on udp://..."; `bounded`: the
  // command stops by itself (--seconds), else only Ctrl-C stops it.
  SilenceWatch(std::string who, std::string nothing, bool bounded)
      : who_(std::move(who)), nothing_(std::move(nothing)), bounded_(bounded), last_(Clock::now()) {}

  void heard() {
    if (silent_) {
      std::cerr << who_ << " back after " << std::chrono::duration<double>(Clock::now() - last_).count() << " s\n";
      silent_ = false;
    }
    last_ = Clock::now();
  }
  void quiet() {
    if (silent_ || Clock::now() - last_ < kSilence) return;
    std::cerr << who_ << " silent: " << nothing_ << " for 1 s"
              << (bounded_ ? " (still waiting)" : " (still waiting; Ctrl-C stops)") << '\n';
    silent_ = true;
  }

 private:
  std::string who_, nothing_;
  bool bounded_;
  bool silent_ = false;
  Clock::time_point last_;
};

}  // namespace tnr::tools
