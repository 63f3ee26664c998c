#include "tnr/capture_decode.hpp"

#include <chrono>
#include <cstdio>

namespace tnr::tools {

bool decode_capture(const std::string& uri, const LidarSettings& settings, double replay_speed,
                    drivers::ScanSink& sink, CaptureSummary& summary, std::string& error, bool& bad_input,
                    const std::function<bool()>& stop) {
  drivers::SourceOptions options = settings.source;
  options.replay.speed = replay_speed;
  drivers::OpenResult opened = drivers::open_lidar_source(uri, options);
  if (!opened.source) {
    error = opened.error;
    bad_input = opened.bad_input;
    return false;
  }
  const auto start = std::chrono::steady_clock::now();
  drivers::Hdl32eDriver driver(*opened.source, settings.decoder, settings.assembler);
  auto timeout = std::chrono::milliseconds(static_cast<long>(settings.silence_timeout_s * 1000.0));
  if (stop) timeout = std::min(timeout, kStopPollPeriod);
  for (;;) {
    if (stop && stop()) {
      summary.stopped = true;
      break;
    }
    const drivers::DriverStep step = driver.poll(sink, timeout);
    if (step == drivers::DriverStep::EndOfStream) break;
    if (step == drivers::DriverStep::Error) {
      summary.error = true;
      break;
    }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.source = opened.source->counters();
  summary.assembler = driver.assembler().counters();
  summary.decoder = driver.assembler().decoder_counters();
  summary.position = driver.position();
  summary.message = std::string(opened.source->message());
  return true;
}

namespace {

// The sentence as it came, with bytes outside ASCII written \xHH: serial noise on the GPS line is
// shown, never fatal to the JSON (control characters, "\r\n", are JSON's to escape).
std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto b = static_cast<unsigned char>(ch);
    if (b < 0x7f) {
      out.push_back(ch);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", b);
      out += hex;
    }
  }
  return out;
}

}  // namespace

nlohmann::json to_json(const CaptureSummary& s) {
  nlohmann::json j;
  j["frames"] = s.source.frames;
  j["data_packets"] = s.source.data_packets;
  j["position_packets"] = s.source.position_packets;
  j["dropped"] = s.dropped();
  j["ignored"] = s.source.ignored;
  j["scans"] = s.assembler.scans;
  j["complete_scans"] = s.assembler.complete_scans;
  j["points"] = s.assembler.points;
  j["truncated"] = s.source.truncated;
  j["message"] = s.message;
  j["dropped_by_reason"] = {{"wrong_size", s.source.wrong_size + s.assembler.wrong_size},
                            {"snapped", s.source.snapped},
                            {"bad_block_flag", s.assembler.bad_block_flag},
                            {"unknown_return_mode", s.assembler.unknown_return_mode},
                            {"wrong_product", s.assembler.wrong_product}};
  j["gaps"] = s.assembler.gaps;
  j["lost_packets"] = s.assembler.lost_packets;
  j["clock_jumps"] = s.assembler.clock_jumps;
  j["zero_returns"] = s.decoder.zero_returns;
  j["out_of_range"] = s.decoder.out_of_range;
  j["gprmc_valid"] = s.position.nmea_ok;
  j["gprmc_invalid"] = s.position.nmea_invalid;
  if (s.position.have_packet) {
    const auto& p = s.position.latest;
    nlohmann::json imu = nlohmann::json::array();
    for (const auto& u : p.imu) {
      const auto si = fw::hdl32e::to_si(u);
      imu.push_back({{"gyro_rad_s", si.gyro_rad_s},
                     {"temperature_c", si.temperature_c},
                     {"accel_x_m_s2", si.accel_x_m_s2},
                     {"accel_y_m_s2", si.accel_y_m_s2}});
    }
    j["last_position"] = {{"stamp_s", s.position.stamp_s}, {"nmea", printable(p.sentence())}, {"imu", imu}};
    if (s.position.nmea_ok > 0) {
      const auto& g = s.position.gprmc;
      j["last_position"]["gprmc"] = {{"valid_fix", g.valid_fix},       {"latitude_deg", g.latitude_deg},
                                     {"longitude_deg", g.longitude_deg}, {"speed_m_s", g.speed_m_s},
                                     {"course_deg", g.course_deg},       {"seconds_of_hour", g.seconds_of_hour()}};
    }
  }
  j["error"] = s.error;
  j["seconds"] = s.seconds;
  return j;
}

}  // namespace tnr::tools
