#pragma once
// A synthetic HDL-32E packet stream with exact, known content: the head turns at a set rpm,
// the sensor clock advances 46.08 us per firing sequence, and every return's distance is a
// known function of (sequence, laser). Built with the same firmware_iface encoder the
// simulator uses, so tests can state exactly which points each scan must hold.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "tnr/firmware_iface/hdl32e_data_packet.hpp"

namespace tnr::test {

struct SyntheticStream {
  double rpm = 600.0;
  double azimuth = 0.0;            // 0.01 deg units of the next sequence (may exceed 36000: wrapped)
  std::uint32_t timestamp_us = 1000;  // sensor clock of the next packet's first sequence
  double stamp_s = 100.0;          // record clock of the next packet's first sequence
  fw::hdl32e::ReturnMode mode = fw::hdl32e::ReturnMode::Strongest;
  std::uint64_t sequence = 0;      // global index of the next firing sequence
  // Raw distance (2 mm units, 0 = no return) of laser j in global sequence s; for dual mode
  // `second` gives the strongest-return block's distance (default: equal to the last).
  std::function<std::uint16_t(std::uint64_t s, int j)> distance = [](std::uint64_t, int j) {
    return static_cast<std::uint16_t>(2500 + 10 * j);
  };
  std::function<std::uint16_t(std::uint64_t s, int j)> second;

  int sequences_per_packet() const { return mode == fw::hdl32e::ReturnMode::Dual ? 6 : 12; }
  double step_units() const { return rpm / 60.0 * 36000.0 * fw::hdl32e::kBlockPeriodUs * 1e-6; }

  // The next packet's wire bytes, and its record stamp (the time of its last firing).
  std::vector<std::uint8_t> next(double* stamp_out = nullptr);
  // Skips one packet's worth of sequences (a packet lost on the wire).
  void skip_packet();
};

}  // namespace tnr::test
