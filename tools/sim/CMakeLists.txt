# The route simulator: synthetic worlds, the HDL-32E at the wire, the Husky base over CAN.
add_library(tnr_sim STATIC
  world.cpp
  hdl32e_sim.cpp
  hdl32e_position_sim.cpp
  route_sim.cpp
)
target_include_directories(tnr_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tnr_sim PUBLIC tnr::drivers tnr::config Eigen3::Eigen)
