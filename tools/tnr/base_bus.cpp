#include "tnr/base_bus.hpp"

#include "tnr/drivers/sim_can_bus.hpp"
#include "tnr/firmware_iface/lynx.hpp"
#include "tnr/firmware_iface/puma.hpp"

namespace tnr::tools {

drivers::CanBusOptions base_bus_options(const BaseSettings& settings) {
  // Exactly the ids the driver reads, as kernel filters (extended data frames: EFF and RTR
  // are in the mask); error frames come through their own filter.
  drivers::CanBusOptions o;
  constexpr std::uint32_t kExact = fw::can::kEffFlag | fw::can::kRtrFlag | fw::can::kEffMask;
  for (const std::uint8_t node : settings.driver.nodes) {
    if (settings.driver.protocol == fw::BaseProtocol::Lynx) {
      for (const auto m : {fw::lynx::Message::Feedback, fw::lynx::Message::Status, fw::lynx::Message::MotorProtection})
        o.filters.push_back({fw::can::kEffFlag | fw::lynx::make_id(m, node), kExact});
    } else {
      // Every STATUS-class reply of this device: the index bits (9..6) are left open.
      constexpr std::uint32_t kIndexBits = 0xFu << 6;
      o.filters.push_back({fw::can::kEffFlag | fw::puma::make_id(fw::puma::Id::StatusVoltageOut, node), kExact & ~kIndexBits});
    }
  }
  return o;
}

drivers::CanOpenResult open_base_bus(const std::string& uri, const BaseSettings& settings, double replay_speed) {
  drivers::CanBusOptions options = base_bus_options(settings);
  options.replay_speed = replay_speed;
  if (uri.rfind("sim://", 0) == 0) {
    fw::BaseModelConfig model;
    model.protocol = settings.driver.protocol;
    model.gear_ratio = settings.driver.gear_ratio;
    if (model.protocol == fw::BaseProtocol::Puma)
      for (std::size_t i = 0; i < 4; ++i) model.puma_devices[i] = settings.driver.nodes[i];
    drivers::CanOpenResult r;
    r.bus = std::make_unique<drivers::SimCanBus>(model, uri);
    return r;
  }
  if (uri.find("://") == std::string::npos) return drivers::open_can_bus("candump://" + uri, options);
  return drivers::open_can_bus(uri, options);
}

}  // namespace tnr::tools
