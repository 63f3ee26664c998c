// `tnr base record`: writes every CAN frame from a bus (data, remote and error frames) to a
// can-utils log, the format candump -l writes and canplayer and `tnr odom` read.
//   tnr base record --base can://can0 --out run.log --seconds 60 [--json]
//   tnr base record --base candump://in.log --out copy.log        (re-record a log)
// Live: stops after --seconds of wall time or at Ctrl-C / SIGTERM, always leaving whole lines
// on disk (flushed every second, so a crash loses at most that); says on stderr when the bus
// is silent for 1 s and keeps waiting. A log: stops at its end or after --seconds of log time;
// malformed lines are reported with their numbers and skipped. Nothing is ever sent.
// Exit 0 ok, 1 runtime failure (or nothing received live), 2 usage or bad input.
#include <chrono>
#include <cstdint>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "tnr/cli_support.hpp"
#include "tnr/drivers/can_bus.hpp"
#include "tnr/drivers/candump_log.hpp"
#include "tnr/silence_watch.hpp"
#include "tnr/stop_signals.hpp"

namespace tnr::tools {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
constexpr const char* kName = "base record";
constexpr std::string_view kCanScheme = "can://";
constexpr auto kRecordPollPeriod = 100ms;  // how soon a stop request or the end of --seconds is noticed
constexpr auto kFlushPeriod = 1s;    // how much a crash may lose

struct BaseRecordOptions {
  std::string base;
  std::string out;
  double seconds = 0;  // 0 = until Ctrl-C (live) or the end (a log)
  double speed = 0;    // log replay speed; 0 = as fast as possible
  bool json = false;
};

int run_base_record(const BaseRecordOptions& o) {
  drivers::CanBusOptions bus_options;  // no filters: every frame; error frames on
  bus_options.replay_speed = o.speed;
  drivers::CanOpenResult opened = drivers::open_can_bus(o.base, bus_options);
  if (!opened.bus) return fail(kName, opened.bad_input ? kExitUsage : kExitRuntime, opened.error);
  drivers::CanBus& bus = *opened.bus;
  const auto* log = dynamic_cast<const drivers::CandumpBus*>(&bus);
  const bool live = log == nullptr;
  // A socket's frames carry its interface's name; a log's keep the names they were logged with.
  const std::string live_interface = live ? o.base.substr(kCanScheme.size()) : std::string();

  drivers::CandumpWriterOpenResult w = drivers::CandumpWriter::open(o.out);
  if (!w.writer) return fail(kName, kExitRuntime, w.error);
  drivers::CandumpWriter& writer = *w.writer;

  StopSignals stop;
  const auto start = Clock::now();
  const auto limit = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  auto last_flush = start;
  SilenceWatch silence("tnr base record: bus", "no CAN frame on " + std::string(bus.uri()), o.seconds > 0);
  bool interrupted = false;
  std::string failure;
  std::uint64_t frames = 0, error_frames = 0, malformed_seen = 0;
  double first_stamp = 0, last_stamp = 0;
  drivers::TimedFrame frame;

  for (;;) {
    if (stop.requested()) {
      interrupted = true;
      break;
    }
    const auto now = Clock::now();
    auto timeout = std::chrono::duration_cast<std::chrono::milliseconds>(kRecordPollPeriod);
    if (live && o.seconds > 0) {
      if (now - start >= limit) break;
      timeout = std::min(timeout, std::chrono::ceil<std::chrono::milliseconds>(start + limit - now));
    }
    if (now - last_flush >= kFlushPeriod) {
      if (!writer.flush()) {
        failure = std::string(writer.message());
        break;
      }
      last_flush = now;
    }
    const drivers::CanReadStatus status = bus.read(frame, timeout);
    if (bus.counters().malformed != malformed_seen) {
      malformed_seen = bus.counters().malformed;
      std::cerr << "tnr base record: " << bus.uri() << ": " << bus.message() << '\n';
    }
    if (status == drivers::CanReadStatus::Frame) {
      if (!live && o.seconds > 0 && frames > 0 && frame.stamp_s - first_stamp >= o.seconds) break;  // log time
      const bool written = live ? writer.write(frame, live_interface)
                                : writer.write(frame.frame, log->last_time(), log->interface_name());
      if (!written) {
        failure = std::string(writer.message());
        break;
      }
      if (frames == 0) first_stamp = frame.stamp_s;
      last_stamp = frame.stamp_s;
      ++frames;
      if (frame.frame.error()) ++error_frames;
      silence.heard();
    } else if (status == drivers::CanReadStatus::Timeout) {
      if (live) silence.quiet();
    } else if (status == drivers::CanReadStatus::EndOfStream) {
      if (live) failure = std::string(bus.uri()) + ": the bus closed";
      break;
    } else {
      failure = std::string(bus.message());
      break;
    }
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  if (!writer.close() && failure.empty()) failure = std::string(writer.message());

  const drivers::CanBusCounters& c = bus.counters();
  if (o.json) {
    const nlohmann::json j = {
        {"base", std::string(bus.uri())},
        {"out", o.out},
        {"frames", frames},
        {"error_frames", error_frames},
        {"malformed", c.malformed},
        {"seconds", elapsed},
        {"record_seconds", frames > 0 ? last_stamp - first_stamp : 0.0},
        {"interrupted", interrupted},
    };
    print_json(j);
  } else {
    std::cout << "recorded " << frames << " CAN frames (" << error_frames << " error frames) in " << elapsed
              << " s to " << o.out;
    if (c.malformed > 0) std::cout << "\n  skipped " << c.malformed << " malformed log lines";
    std::cout << (interrupted ? "\n  stopped by a signal" : "") << '\n';
  }
  if (!failure.empty()) return fail(kName, kExitRuntime, failure);
  if (live && frames == 0) return fail(kName, kExitRuntime, "no CAN frame received on " + o.base);
  return kExitOk;
}

}  // namespace

void add_base_record_command(CLI::App& base, CommandList& commands) {
  auto options = std::make_shared<BaseRecordOptions>();
  CLI::App* app = base.add_subcommand("record", "Record every CAN frame to a candump -l log (read-only)");
  app->add_option("--base", options->base, "The bus: can://IFACE (SocketCAN) or candump://FILE (a log)")->required();
  app->add_option("--out", options->out, "The log to write (candump -l format; canplayer replays it)")->required();
  app->add_option("--seconds", options->seconds,
                  "How long to record: wall time live, log time for a log; 0 = until Ctrl-C or the end")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--speed", options->speed, "Log replay speed: 0 = as fast as possible, 1 = logged pace")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--json", options->json, "Print the summary as one JSON object");
  commands.push_back({app, [options] { return run_base_record(*options); }});
}

}  // namespace tnr::tools
