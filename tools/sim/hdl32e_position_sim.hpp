#pragma once
// The HDL-32E's position packet (port 8308) as the simulator writes it: a $GPRMC sentence from
// a GPS that follows the trajectory (world x east, y north, around a fixed origin), and the
// three gyro/accelerometer units reading the lidar's own motion plus gravity.
#include <cstdint>

#include "geometry.hpp"
#include "tnr/firmware_iface/hdl32e_position_packet.hpp"

namespace tnr::sim {

struct LidarSimConfig;

// The packet sent at record-clock time t_s (UTC epoch seconds) with sensor stamp `timestamp_us`
// (microseconds past the hour of t_s). The GPS reports the fix of the last whole UTC second, as
// a 1 Hz receiver feeding the sensor does.
fw::hdl32e::PositionPacket simulate_position_packet(const SensorTrajectory& trajectory, double t_s,
                                                    std::uint32_t timestamp_us, const LidarSimConfig& config);

// UTC calendar fields of an epoch second (proleptic Gregorian, no leap seconds: as Unix time).
struct UtcTime {
  int year = 1970, month = 1, day = 1, hour = 0, minute = 0, second = 0;
};
UtcTime utc_from_epoch(std::int64_t epoch_s) noexcept;

}  // namespace tnr::sim
