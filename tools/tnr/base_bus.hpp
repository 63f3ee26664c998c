#pragma once
// Opening the base's CAN bus for the CLI: can://IFACE, candump://FILE (or a bare .log path),
// and sim:// (the firmware model in-process, speaking the settings' protocol).
#include <string>

#include "tnr/base_settings.hpp"
#include "tnr/drivers/can_bus.hpp"

namespace tnr::tools {

drivers::CanOpenResult open_base_bus(const std::string& uri, const BaseSettings& settings, double replay_speed);

// Kernel filters for the frames the driver reads (its protocol's ids, and error frames).
drivers::CanBusOptions base_bus_options(const BaseSettings& settings);

}  // namespace tnr::tools
