#pragma once
// SocketCAN error frames (CAN_ERR_FLAG set, DLC 8; linux/can/error.h): what the controller
// reports about the bus itself. The transport passes them up like any frame; this decodes them.
#include <cstdint>

#include "tnr/firmware_iface/can_frame.hpp"

namespace tnr::fw::can {

// Error classes in can_id (linux/can/error.h).
inline constexpr std::uint32_t kErrTxTimeout = 0x001, kErrLostArbitration = 0x002, kErrController = 0x004,
                               kErrProtocol = 0x008, kErrTransceiver = 0x010, kErrNoAck = 0x020,
                               kErrBusOff = 0x040, kErrBusError = 0x080, kErrRestarted = 0x100, kErrCounters = 0x200;
// data[1] for kErrController.
inline constexpr std::uint8_t kCtrlRxOverflow = 0x01, kCtrlTxOverflow = 0x02, kCtrlRxWarn = 0x04,
                              kCtrlTxWarn = 0x08, kCtrlRxPassive = 0x10, kCtrlTxPassive = 0x20, kCtrlActive = 0x40;

struct BusError {
  bool bus_off = false;
  bool error_passive = false;  // rx or tx error counter >= 128
  bool error_warning = false;  // >= 96
  bool back_to_active = false;
  bool restarted = false;      // the controller left bus-off (restart-ms or `ip link ... restart`)
  bool no_ack = false;         // nobody acknowledged: the bus has no other node powered
  bool protocol = false;
  std::uint8_t tx_errors = 0, rx_errors = 0;  // with kErrCounters
};

// False when `f` is not an error frame.
bool decode_error_frame(const Frame& f, BusError& out) noexcept;
// The frame the kernel would deliver (for tests and the firmware model).
Frame make_error_frame(std::uint32_t error_class, std::uint8_t controller_bits = 0) noexcept;

}  // namespace tnr::fw::can
