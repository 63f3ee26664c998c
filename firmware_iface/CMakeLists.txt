# Wire contracts with device firmware. Pure encode/decode, no I/O, std + Eigen only.
add_library(tnr_firmware_iface
  src/hdl32e_data_packet.cpp
  src/hdl32e_position_packet.cpp
  src/nmea.cpp
  src/scan.cpp
  src/can_frame.cpp
  src/can_error.cpp
  src/lynx.cpp
  src/puma.cpp
  src/base_firmware_model.cpp
)
add_library(tnr::firmware_iface ALIAS tnr_firmware_iface)
target_include_directories(tnr_firmware_iface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_firmware_iface PUBLIC Eigen3::Eigen)
