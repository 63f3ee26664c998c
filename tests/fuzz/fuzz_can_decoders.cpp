// libFuzzer target: any byte string, cut into 16-byte struct can_frame images, goes through
// lynx::decode, puma::decode, can::decode_error_frame and the base firmware model (Lynx and
// Puma). Besides not crashing: a decoder's Ok implies the frame's shape (extended data frame,
// the message's DLC, a known index) and re-encoding gives the same bytes; the model's wheels
// stay finite and within the saturation limit, and every frame it sends decodes Ok.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "tnr/firmware_iface/base_firmware_model.hpp"
#include "tnr/firmware_iface/can_error.hpp"
#include "tnr/firmware_iface/lynx.hpp"
#include "tnr/firmware_iface/puma.hpp"

namespace {

namespace can = tnr::fw::can;
namespace lynx = tnr::fw::lynx;
namespace puma = tnr::fw::puma;

#define CHECK(cond) \
  do {              \
    if (!(cond)) std::abort(); \
  } while (0)

bool same_wire(const can::Frame& a, const can::Frame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

bool data_frame(const can::Frame& f) { return f.extended() && !f.remote() && !f.error(); }

void check_lynx(const can::Frame& f) {
  lynx::Decoded d;
  switch (lynx::decode(f, d)) {
    case lynx::DecodeStatus::NotLynx: return;
    case lynx::DecodeStatus::WrongLength: CHECK(data_frame(f)); return;
    case lynx::DecodeStatus::UnknownIndex:
      CHECK(data_frame(f) && f.len == 5);
      CHECK(d.message == lynx::Message::Feedback ? d.index >= 4 : d.index >= 7);
      return;
    case lynx::DecodeStatus::Ok: break;
  }
  CHECK(data_frame(f));
  CHECK(lynx::make_id(d.message, d.node) == f.id());
  switch (d.message) {
    case lynx::Message::VelocityDemand:
      CHECK(f.len == 4);
      CHECK(same_wire(lynx::encode_velocity_demand(d.node, d.value), f));
      break;
    case lynx::Message::Feedback:
      CHECK(f.len == 5 && d.index < 4);
      CHECK(same_wire(lynx::encode_feedback(d.node, static_cast<lynx::FeedbackIndex>(d.index), d.value), f));
      break;
    case lynx::Message::Status: {
      CHECK(f.len == 5 && d.index < 7);
      const auto i = static_cast<lynx::StatusIndex>(d.index);
      CHECK(same_wire(lynx::status_is_integer(i) ? lynx::encode_status_integer(d.node, i, d.integer)
                                                 : lynx::encode_status_float(d.node, i, d.value),
                      f));
      break;
    }
    case lynx::Message::Debug: CHECK(f.len == 5); break;
    case lynx::Message::SystemProtection:
    case lynx::Message::MotorProtection:
      CHECK(f.len == 1 && d.integer == f.data[0]);
      break;
  }
}

void check_puma(const can::Frame& f) {
  puma::Decoded d;
  const puma::DecodeStatus s = puma::decode(f, d);
  if (s == puma::DecodeStatus::NotPuma) return;
  CHECK(data_frame(f));
  CHECK(puma::make_id(d.id, d.device) == f.id());
  if (s == puma::DecodeStatus::ReadRequest) {
    CHECK(f.len == 0);
    CHECK(same_wire(puma::encode_read_request(d.id, d.device), f));
    return;
  }
  if (s == puma::DecodeStatus::WrongLength) {
    CHECK(f.len != puma::payload_length(d.id));
    return;
  }
  const std::uint8_t n = puma::payload_length(d.id);
  CHECK(n > 0 && f.len == n);
  CHECK(std::isfinite(d.value));
  // Decoded values are exact multiples of the fixed-point step, so re-encoding is lossless.
  can::Frame again;
  if (d.id == puma::Id::ConfigEncoderLines) {
    again = puma::encode_u16(d.id, d.device, static_cast<std::uint16_t>(d.integer));
  } else if (n == 1) {
    again = puma::encode_u8(d.id, d.device, static_cast<std::uint8_t>(d.integer));
  } else if (n == 2) {
    again = puma::encode_8_8(d.id, d.device, d.value);
  } else {
    again = puma::encode_16_16(d.id, d.device, d.value);
  }
  CHECK(same_wire(again, f));
}

void check_error(const can::Frame& f) {
  can::BusError e;
  const bool is_error = can::decode_error_frame(f, e);
  CHECK(is_error == f.error());
  if (!is_error) return;
  CHECK(e.bus_off == ((f.can_id & can::kErrBusOff) != 0));
  CHECK(e.restarted == ((f.can_id & can::kErrRestarted) != 0));
  if ((f.can_id & can::kErrCounters) == 0) CHECK(e.tx_errors == 0 && e.rx_errors == 0);
}

void check_model(tnr::fw::BaseFirmwareModel& m, const tnr::fw::BaseModelConfig& c) {
  for (std::size_t w = 0; w < 4; ++w) {
    CHECK(std::isfinite(m.wheel_speed(w)) && std::isfinite(m.wheel_travel(w)) && std::isfinite(m.demand(w)));
    CHECK(std::fabs(m.wheel_speed(w)) <= c.max_wheel_rad_s * (1.0 + 1e-12));
  }
  can::Frame out;
  while (m.pop(out)) {
    if (out.error()) {
      can::BusError e;
      CHECK(can::decode_error_frame(out, e) && (e.bus_off || e.restarted));
      continue;
    }
    if (c.protocol == tnr::fw::BaseProtocol::Lynx) {
      lynx::Decoded d;
      CHECK(lynx::decode(out, d) == lynx::DecodeStatus::Ok);
    } else {
      puma::Decoded d;
      CHECK(puma::decode(out, d) == puma::DecodeStatus::Ok);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  tnr::fw::BaseModelConfig lynx_config;
  tnr::fw::BaseModelConfig puma_config;
  puma_config.protocol = tnr::fw::BaseProtocol::Puma;
  tnr::fw::BaseFirmwareModel lynx_model(lynx_config), puma_model(puma_config);

  // Bytes left over after the whole frames choose fault injections, so the fuzzer also
  // explores the model's silent, faulted, e-stopped and bus-off paths.
  const std::size_t frames = size / sizeof(can::Frame);
  if (size % sizeof(can::Frame) != 0) {
    const std::uint8_t faults = data[frames * sizeof(can::Frame)];
    for (auto* m : {&lynx_model, &puma_model}) {
      m->set_silent(faults & 3u, (faults & 0x04) != 0);
      m->set_error_flags((faults >> 3) & 3u, (faults & 0x20) ? 0x0Fu : 0u);
      m->set_estop((faults & 0x40) != 0);
      m->set_bus_off((faults & 0x80) != 0);
    }
  }

  double t = 0.0;
  for (std::size_t k = 0; k < frames; ++k) {
    can::Frame f;
    std::memcpy(&f, data + k * sizeof(can::Frame), sizeof(can::Frame));
    check_lynx(f);
    check_puma(f);
    check_error(f);
    t += 0.007;  // a step that is no divisor of the stream periods
    lynx_model.receive(f, t);
    puma_model.receive(f, t);
    lynx_model.advance(t + 0.003);
    puma_model.advance(t + 0.003);
    check_model(lynx_model, lynx_config);
    check_model(puma_model, puma_config);
  }
  return 0;
}
