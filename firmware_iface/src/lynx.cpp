#include "tnr/firmware_iface/lynx.hpp"

#include <array>
#include <bit>

#include "tnr/firmware_iface/byte_order.hpp"

namespace tnr::fw::lynx {
namespace {

// DLCs as lynx_motor_driver sends them (`frame.dlc = sizeof(DataT)`) and the nodes stream.
constexpr std::uint8_t kDemandDlc = 4;      // float32
constexpr std::uint8_t kIndexedDlc = 5;     // [u8 index][f32 or u32]
constexpr std::uint8_t kProtectionDlc = 1;  // u8 state
constexpr std::uint8_t kFeedbackIndexCount = 4;
constexpr std::uint8_t kStatusIndexCount = 7;

can::Frame indexed(Message m, std::uint8_t node, std::uint8_t index, std::uint32_t raw) noexcept {
  std::array<std::uint8_t, kIndexedDlc> b{};
  b[0] = index;
  store_le32(&b[1], raw);
  return can::make_extended(make_id(m, node), b);
}

can::Frame single_byte(Message m, std::uint8_t node, std::uint8_t value) noexcept {
  const std::array<std::uint8_t, kProtectionDlc> b{value};
  return can::make_extended(make_id(m, node), b);
}

// The message part of an id, if it is one this module speaks.
bool to_message(std::uint32_t api, Message& m) noexcept {
  switch (api) {
    case static_cast<std::uint32_t>(Message::VelocityDemand):
    case static_cast<std::uint32_t>(Message::Feedback):
    case static_cast<std::uint32_t>(Message::Status):
    case static_cast<std::uint32_t>(Message::Debug):
    case static_cast<std::uint32_t>(Message::SystemProtection):
    case static_cast<std::uint32_t>(Message::MotorProtection):
      m = static_cast<Message>(api);
      return true;
    default:
      return false;
  }
}

std::uint8_t expected_dlc(Message m) noexcept {
  switch (m) {
    case Message::VelocityDemand: return kDemandDlc;
    case Message::SystemProtection:
    case Message::MotorProtection: return kProtectionDlc;
    case Message::Feedback:
    case Message::Status:
    case Message::Debug: break;
  }
  return kIndexedDlc;
}

}  // namespace

can::Frame encode_velocity_demand(std::uint8_t node, float rad_s) noexcept {
  std::array<std::uint8_t, kDemandDlc> b{};
  can::store_f32(b.data(), rad_s);
  return can::make_extended(make_id(Message::VelocityDemand, node), b);
}

can::Frame encode_system_protection(std::uint8_t node, ProtectionState state) noexcept {
  return single_byte(Message::SystemProtection, node, static_cast<std::uint8_t>(state));
}

can::Frame encode_feedback(std::uint8_t node, FeedbackIndex index, float value) noexcept {
  return indexed(Message::Feedback, node, static_cast<std::uint8_t>(index), std::bit_cast<std::uint32_t>(value));
}

can::Frame encode_status_float(std::uint8_t node, StatusIndex index, float value) noexcept {
  return indexed(Message::Status, node, static_cast<std::uint8_t>(index), std::bit_cast<std::uint32_t>(value));
}

can::Frame encode_status_integer(std::uint8_t node, StatusIndex index, std::uint32_t value) noexcept {
  return indexed(Message::Status, node, static_cast<std::uint8_t>(index), value);
}

can::Frame encode_motor_protection(std::uint8_t node, std::uint8_t state) noexcept {
  return single_byte(Message::MotorProtection, node, state);
}

DecodeStatus decode(const can::Frame& frame, Decoded& out) noexcept {
  // Lynx is 29-bit data frames only; standard ids, remote and error frames belong to others.
  if (!frame.extended() || frame.remote() || frame.error()) return DecodeStatus::NotLynx;
  const std::uint32_t id = frame.id();
  Message m{};
  if (!to_message(id >> 7, m)) return DecodeStatus::NotLynx;

  out = Decoded{};
  out.message = m;
  out.node = static_cast<std::uint8_t>(id & 0x7Fu);
  if (frame.len != expected_dlc(m)) return DecodeStatus::WrongLength;

  const std::uint8_t* d = frame.data.data();
  switch (m) {
    case Message::VelocityDemand:
      out.value = can::load_f32(d);
      return DecodeStatus::Ok;
    case Message::SystemProtection:
    case Message::MotorProtection:
      out.integer = d[0];
      return DecodeStatus::Ok;
    case Message::Feedback:
      out.index = d[0];
      if (out.index >= kFeedbackIndexCount) return DecodeStatus::UnknownIndex;
      out.value = can::load_f32(d + 1);
      return DecodeStatus::Ok;
    case Message::Status:
      out.index = d[0];
      if (out.index >= kStatusIndexCount) return DecodeStatus::UnknownIndex;
      if (status_is_integer(static_cast<StatusIndex>(out.index))) {
        out.integer = load_le32(d + 1);
      } else {
        out.value = can::load_f32(d + 1);
      }
      return DecodeStatus::Ok;
    case Message::Debug:
      out.index = d[0];
      out.integer = load_le32(d + 1);
      out.value = std::bit_cast<float>(out.integer);
      return DecodeStatus::Ok;
  }
  return DecodeStatus::NotLynx;
}

}  // namespace tnr::fw::lynx
