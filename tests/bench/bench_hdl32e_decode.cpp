// HDL-32E decode + revolution assembly throughput, one core, on the real monterey capture
// held in memory (so the figure is the decoder's, not the disk's). Compare with
// tests/bench/foxglove_peer.mjs, which runs the npm decoder on the same packets.
#include <benchmark/benchmark.h>

#include <chrono>
#include <vector>

#include "tnr/drivers/lidar_source.hpp"
#include "tnr/drivers/scan_assembler.hpp"

using namespace std::chrono_literals;

namespace {

struct Capture {
  std::vector<tnr::drivers::LidarPacket> packets;  // data packets only
};

const Capture& monterey() {
  static const Capture c = [] {
    Capture out;
    auto opened = tnr::drivers::open_lidar_source(TNR_MONTEREY_PCAP, {});
    if (!opened.source) throw std::runtime_error(opened.error);
    tnr::drivers::LidarPacket p;
    while (opened.source->read(p, 0ms) == tnr::drivers::ReadStatus::Packet)
      if (p.kind == tnr::drivers::LidarPacketKind::Data) out.packets.push_back(p);
    return out;
  }();
  return c;
}

class NullSink final : public tnr::drivers::ScanSink {
 public:
  void on_scan(tnr::fw::Scan& scan) override {
    points += scan.size();
    benchmark::DoNotOptimize(scan.x().data());
  }
  std::size_t points = 0;
};

void run(benchmark::State& state, tnr::drivers::AzimuthInterpolation interp) {
  const Capture& c = monterey();
  tnr::drivers::DecoderSettings d;
  d.min_range_m = 0;
  d.azimuth_interpolation = interp;
  tnr::drivers::ScanAssembler a(d, tnr::drivers::AssemblerSettings{});
  NullSink sink;
  for (auto _ : state) {
    for (const auto& p : c.packets) a.push(p.payload(), p.stamp_s, sink);
    a.flush(sink);
  }
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(sink.points), benchmark::Counter::kIsRate);
  state.counters["packets/s"] =
      benchmark::Counter(static_cast<double>(c.packets.size() * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["s/packet"] = benchmark::Counter(static_cast<double>(c.packets.size() * state.iterations()),
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_DecodeAssemble_Exact(benchmark::State& s) { run(s, tnr::drivers::AzimuthInterpolation::Exact); }
void BM_DecodeAssemble_NoInterpolation(benchmark::State& s) { run(s, tnr::drivers::AzimuthInterpolation::None); }

}  // namespace

BENCHMARK(BM_DecodeAssemble_Exact)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodeAssemble_NoInterpolation)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
