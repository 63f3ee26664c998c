# Executables: `tnr`, one CLI with git-style subcommands; the simulator library (sim/).
add_subdirectory(sim)
# Where the shipped YAML files are found without --config ($TNR_CONFIG_DIR, /etc/tnr, the source
# tree's config/: tnr/config_dir.hpp). Its own small library, so any target can share the rule.
add_library(tnr_config_dir STATIC tnr/config_dir.cpp)
target_include_directories(tnr_config_dir PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tnr_config_dir PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}"
  TNR_SYSTEM_CONFIG_DIR="${TNR_SYSTEM_CONFIG_DIR}")

# The wiring from config files to driver and algorithm settings, shared with the tests.
add_library(tnr_wiring STATIC tnr/lidar_settings.cpp tnr/base_settings.cpp
  tnr/cloud_files.cpp tnr/cloud_pcap_scan.cpp tnr/transform_file.cpp tnr/png_image.cpp tnr/elevation_settings.cpp tnr/icp_settings.cpp
  tnr/teach_repeat_settings.cpp)
target_include_directories(tnr_wiring PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# cloud_files.cpp: `pcap://FILE#N` decodes with the shipped hdl32e.yaml (tnr_config_dir's rule).
target_link_libraries(tnr_wiring PUBLIC tnr_config_dir tnr::drivers tnr::config Eigen3::Eigen tnr::mapping tnr::localisation PRIVATE Boost::headers PkgConfig::PNG)

# The allocation counter (global operator new replaced, counted in all and per thread): linked
# into the tnr executable, whose runtime reports it, and into every test executable.
add_library(tnr_alloc_counter OBJECT runtime/alloc_counter.cpp)
target_include_directories(tnr_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# What the commands share and the onboard runtime needs: the pass loop, the odometry feed, the
# map sources, the base bus; and the runtime (tools/runtime/: closed-loop repeat, tracker,
# safety). A library, so the tests drive the same runtime in-process.
add_library(tnr_runtime STATIC
  tnr/cli_support.cpp
  tnr/capture_decode.cpp
  tnr/base_bus.cpp
  tnr/odom_replay.cpp
  tnr/odometry_feed.cpp
  tnr/map_sources.cpp
  tnr/repeat_records.cpp
  tnr/envelope_rows.cpp
  tnr/envelope_model.cpp
  tnr/elevation_output.cpp
  runtime/path_tracker.cpp
  runtime/safety_monitor.cpp
  runtime/obstacle_corridor.cpp
  runtime/scan_ground.cpp
  runtime/control_loop.cpp
  runtime/closed_loop_repeat.cpp
  runtime/status_server.cpp
  runtime/service_notifier.cpp
)
target_include_directories(tnr_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tnr_runtime PUBLIC tnr_wiring tnr::drivers tnr::localisation CLI11::CLI11 nlohmann_json::nlohmann_json
  Threads::Threads PRIVATE PkgConfig::SYSTEMD)

add_executable(tnr
  tnr/main.cpp
  tnr/scan_files.cpp
  tnr/cmd_decode.cpp
  tnr/cmd_record.cpp
  tnr/cmd_demo.cpp
  tnr/cmd_odom.cpp
  tnr/cmd_base.cpp
  tnr/cmd_base_record.cpp
  tnr/cmd_sim.cpp
  tnr/cmd_elevation.cpp
  tnr/cmd_icp.cpp
  tnr/cmd_inspect.cpp
  tnr/cmd_prune.cpp
  tnr/cmd_teach.cpp
  tnr/cmd_repeat.cpp
  tnr/repeat_drive.cpp
  tnr/cmd_eval.cpp
  tnr/cmd_status.cpp
  tnr/cmd_envelope.cpp
  tnr/cmd_loopclose.cpp
  tnr/cmd_map.cpp
)
target_include_directories(tnr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Four batches: both cores busy, CLI11 and nlohmann parsed 4 times instead of 19 (cmd_demo.cpp,
# with its own definitions, compiles on its own).
set_target_properties(tnr PROPERTIES UNITY_BUILD ${TNR_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 5)
target_compile_definitions(tnr PRIVATE TNR_VERSION="${PROJECT_VERSION}")
# An absolute path in one file's flags only: in the target's, every file would miss the compiler
# cache from a clone in another folder (docs/ci.md).
set_source_files_properties(tnr/cmd_demo.cpp PROPERTIES COMPILE_DEFINITIONS
  TNR_DEMO_CAPTURE="${PROJECT_SOURCE_DIR}/tests/data/kitware-veloview-monterey/monterey-first-100-packets.pcap")
target_link_libraries(tnr PRIVATE tnr_alloc_counter tnr_runtime tnr_sim tnr_wiring tnr::drivers tnr::config tnr::mapping tnr::localisation
  CLI11::CLI11 nlohmann_json::nlohmann_json)
