# The route simulator: synthetic worlds, the HDL-32E at the wire, the Husky base over CAN.
add_library(tnr_sim STATIC
  world.cpp
  world_primitives.cpp
  world_ground.cpp
  world_people.cpp
  world_grid.cpp
  world_build.cpp
  world_hallway.cpp
  world_terrace.cpp
  world_forest.cpp
  world_underpass.cpp
  world_loop.cpp
  world_campus.cpp
  hdl32e_sim.cpp
  hdl32e_position_sim.cpp
  route_sim.cpp
  base_motion.cpp
  truth_ring.cpp
  sensor_sender.cpp
  serve_files.cpp
  serve_flags.cpp
  robot_server.cpp
  robot_server_loops.cpp
)
target_include_directories(tnr_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tnr_sim PUBLIC tnr::drivers tnr::config Eigen3::Eigen Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
# World files named without a path are looked up in the configuration folder's worlds/.
target_link_libraries(tnr_sim PRIVATE tnr_config_dir)
