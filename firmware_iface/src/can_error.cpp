#include "tnr/firmware_iface/can_error.hpp"

namespace tnr::fw::can {
namespace {
// linux/can/error.h: CAN_ERR_DLC; the class bits live in can_id under CAN_ERR_MASK.
constexpr std::uint8_t kErrorFrameDlc = 8;
constexpr std::uint32_t kErrClassMask = kEffMask;
}  // namespace

bool decode_error_frame(const Frame& f, BusError& out) noexcept {
  if (!f.error()) return false;
  out = BusError{};
  const std::uint32_t cls = f.can_id & kErrClassMask;
  // The kernel always delivers 8 data bytes with an error frame; data[] is a fixed array, so
  // reading data[1]/[6]/[7] is safe whatever `len` says, and a short frame is read as zeros
  // would be (a well-formed frame never takes that path).
  out.bus_off = (cls & kErrBusOff) != 0;
  out.restarted = (cls & kErrRestarted) != 0;
  out.no_ack = (cls & kErrNoAck) != 0;
  out.protocol = (cls & kErrProtocol) != 0;
  if ((cls & kErrController) != 0) {
    const std::uint8_t state = f.data[1];
    out.error_warning = (state & (kCtrlRxWarn | kCtrlTxWarn)) != 0;
    out.error_passive = (state & (kCtrlRxPassive | kCtrlTxPassive)) != 0;
    out.back_to_active = (state & kCtrlActive) != 0;
  }
  if ((cls & kErrCounters) != 0) {
    out.tx_errors = f.data[6];
    out.rx_errors = f.data[7];
  }
  return true;
}

Frame make_error_frame(std::uint32_t error_class, std::uint8_t controller_bits) noexcept {
  Frame f;
  std::uint32_t cls = error_class & kErrClassMask;
  // Controller-state bits only mean something under kErrController, as the kernel sends them.
  if (controller_bits != 0) cls |= kErrController;
  f.can_id = kErrFlag | cls;
  f.len = kErrorFrameDlc;
  f.data[1] = controller_bits;
  return f;
}

}  // namespace tnr::fw::can
