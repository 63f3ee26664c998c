#pragma once
// Shared by `tnr decode` and `tnr demo`: open a capture, pump the driver to the end, and
// report what was read, dropped and assembled.
#include <chrono>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "tnr/drivers/hdl32e_driver.hpp"
#include "tnr/lidar_settings.hpp"

namespace tnr::tools {

struct CaptureSummary {
  drivers::SourceCounters source;
  drivers::AssemblerCounters assembler;
  drivers::Hdl32eDecoder::Counters decoder;
  drivers::PositionState position;
  std::string message;   // why the stream ended early (truncated capture), or empty
  bool error = false;    // the source failed
  bool stopped = false;  // `stop` asked to end before the source did
  double seconds = 0;    // wall time
  // Lidar datagrams refused: wrong size or snapped by the source, undecodable by the assembler.
  std::uint64_t dropped() const noexcept { return source.wrong_size + source.snapped + assembler.dropped(); }
};

// Decodes the whole capture at `uri`, handing each scan to `sink`. Returns false and sets
// `error`/`bad_input` when the capture cannot be opened. `stop`, when given, is polled at least
// every kStopPollPeriod (a live source may be silent): true ends the decode early.
inline constexpr std::chrono::milliseconds kStopPollPeriod{200};
bool decode_capture(const std::string& uri, const LidarSettings& settings, double replay_speed,
                    drivers::ScanSink& sink, CaptureSummary& summary, std::string& error, bool& bad_input,
                    const std::function<bool()>& stop = {});

// The summary as the JSON object `tnr decode --json` prints (contract fields first).
nlohmann::json to_json(const CaptureSummary& s);

}  // namespace tnr::tools
