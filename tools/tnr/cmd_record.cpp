// `tnr record`: writes every lidar datagram (data and position) from a source to a pcap file.
//   tnr record --lidar udp://192.168.1.201:2368 --out run.pcap --seconds 60 [--json]
//   tnr record --lidar pcap://mixed.pcap --out lidar-only.pcap       (filter a capture)
// Live: stops after --seconds of wall time or at Ctrl-C / SIGTERM, always leaving a complete
// file; says on stderr when the sensor is silent for 1 s and keeps waiting. Capture: stops at
// its end or after --seconds of record time. Exit 0 ok, 1 runtime failure (or nothing
// received live), 2 usage or bad input.
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tnr/cli_support.hpp"
#include "tnr/silence_watch.hpp"
#include "tnr/stop_signals.hpp"
#include "tnr/drivers/lidar_source.hpp"
#include "tnr/drivers/pcap_writer.hpp"
#include "tnr/drivers/udp_source.hpp"

namespace tnr::tools {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
constexpr const char* kName = "record";
constexpr auto kCapturePollPeriod = 100ms;  // how soon a stop request or the end of --seconds is noticed

struct RecordOptions {
  std::string lidar;
  std::string out;
  double seconds = 0;  // 0 = until Ctrl-C (live) or the end (capture)
  double speed = 0;    // capture replay speed; 0 = as fast as possible
  bool json = false;
};

struct Tally {
  std::uint64_t data = 0, position = 0;
  double first_stamp = 0, last_stamp = 0;
};

int run_record(const RecordOptions& o) {
  drivers::SourceOptions source_options;
  source_options.replay.speed = o.speed;
  drivers::OpenResult opened = drivers::open_lidar_source(o.lidar, source_options);
  if (!opened.source) return fail(kName, opened.bad_input ? kExitUsage : kExitRuntime, opened.error);
  drivers::LidarSource& source = *opened.source;
  const auto* udp = dynamic_cast<const drivers::UdpSource*>(&source);
  const bool live = udp != nullptr;

  drivers::PcapWriterOpenResult w = drivers::PcapWriter::open(o.out);
  if (!w.writer) return fail(kName, kExitRuntime, w.error);
  drivers::PcapWriter& writer = *w.writer;

  // Linux reports the request or twice it when granted, less when net.core.rmem_max capped it.
  if (live && udp->granted_receive_buffer_bytes() < udp->requested_receive_buffer_bytes()) {
    std::cerr << "tnr record: receive buffer " << udp->granted_receive_buffer_bytes() << " B granted of "
              << udp->requested_receive_buffer_bytes()
              << " B asked; raise net.core.rmem_max or run with CAP_NET_ADMIN\n";
  }

  StopSignals stop;
  const auto start = Clock::now();
  const auto limit = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  SilenceWatch silence("tnr record: sensor", "no lidar datagram on " + std::string(source.uri()), o.seconds > 0);
  bool interrupted = false, truncated = false;
  std::string failure;
  Tally tally;
  drivers::LidarPacket packet;

  for (;;) {
    if (stop.requested()) {
      interrupted = true;
      break;
    }
    const auto now = Clock::now();
    auto timeout = std::chrono::duration_cast<std::chrono::milliseconds>(kCapturePollPeriod);
    if (live && o.seconds > 0) {
      if (now - start >= limit) break;
      timeout = std::min(timeout, std::chrono::ceil<std::chrono::milliseconds>(start + limit - now));
    }
    const drivers::ReadStatus status = source.read(packet, timeout);
    if (status == drivers::ReadStatus::Packet) {
      if (!live && o.seconds > 0 && tally.data + tally.position > 0 &&
          packet.stamp_s - tally.first_stamp >= o.seconds) {
        break;  // a capture: --seconds counts record time
      }
      if (writer.write(packet) != drivers::WriteStatus::Ok) {
        failure = std::string(writer.message());
        break;
      }
      if (tally.data + tally.position == 0) tally.first_stamp = packet.stamp_s;
      tally.last_stamp = packet.stamp_s;
      ++(packet.kind == drivers::LidarPacketKind::Data ? tally.data : tally.position);
      silence.heard();
    } else if (status == drivers::ReadStatus::Timeout) {
      if (live) silence.quiet();
    } else if (status == drivers::ReadStatus::EndOfStream) {
      truncated = source.counters().truncated;
      if (truncated) std::cerr << "tnr record: " << source.message() << '\n';
      break;
    } else {
      failure = std::string(source.message());
      break;
    }
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  if (writer.close() != drivers::WriteStatus::Ok && failure.empty()) failure = std::string(writer.message());

  const drivers::SourceCounters& c = source.counters();
  const std::uint64_t records = writer.records();
  if (o.json) {
    nlohmann::json j = {
        {"lidar", std::string(source.uri())},
        {"out", o.out},
        {"records", records},
        {"data_packets", tally.data},
        {"position_packets", tally.position},
        {"frames", c.frames},
        {"foreign_sender", c.foreign_sender},
        {"wrong_size", c.wrong_size},
        {"ignored", c.ignored},
        {"snapped", c.snapped},
        {"truncated", truncated},
        {"interrupted", interrupted},
        {"seconds", elapsed},
        {"record_seconds", records > 0 ? tally.last_stamp - tally.first_stamp : 0.0},
    };
    if (live) j["kernel_drops"] = udp->kernel_drops();
    print_json(j);
  } else {
    std::cout << "recorded " << records << " lidar datagrams (" << tally.data << " data, " << tally.position
              << " position) in " << elapsed << " s to " << o.out << "\n  skipped: " << c.foreign_sender
              << " foreign sender, " << c.wrong_size << " wrong size, " << c.ignored << " other traffic, "
              << c.snapped << " snapped" << (live ? ", kernel drops " + std::to_string(udp->kernel_drops()) : "")
              << (interrupted ? "\n  stopped by a signal" : "") << '\n';
  }
  if (!failure.empty()) return fail(kName, kExitRuntime, failure);
  if (live && records == 0) return fail(kName, kExitRuntime, "no lidar datagram received on " + o.lidar);
  return kExitOk;
}

}  // namespace

void add_record_command(CLI::App& root, CommandList& commands) {
  auto options = std::make_shared<RecordOptions>();
  CLI::App* app = root.add_subcommand("record", "Record lidar datagrams (data + position) to a pcap file");
  app->add_option("--lidar", options->lidar,
                  "Source: udp://SENSOR_ADDR:PORT[?bind=ADDR&position_port=N&rcvbuf=BYTES] "
                  "(SENSOR_ADDR 0.0.0.0 = any sender) or pcap://FILE")
      ->required();
  app->add_option("--out", options->out, "The pcap file to write (Ethernet, microseconds; Wireshark reads it)")
      ->required();
  app->add_option("--seconds", options->seconds,
                  "How long to record: wall time live, record time for a capture; 0 = until Ctrl-C or the end")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--speed", options->speed, "Capture replay speed: 0 = as fast as possible, 1 = recorded pace")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--json", options->json, "Print the summary as one JSON object");
  commands.push_back({app, [options] { return run_record(*options); }});
}

}  // namespace tnr::tools
