#include "tnr/base_bus.hpp"

#include "tnr/drivers/sim_can_bus.hpp"

namespace tnr::tools {

drivers::CanBusOptions base_bus_options(const BaseSettings& settings) {
  drivers::CanBusOptions o;
  // Extended frames only (both protocols use 29-bit ids); error frames come by their own filter.
  o.filters.push_back({fw::can::kEffFlag, fw::can::kEffFlag});
  (void)settings;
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
