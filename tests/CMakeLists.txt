# GoogleTest suite (unit, integration, end-to-end), Google Benchmark programs, fuzz targets.
set(TNR_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

if(TNR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)

  # One executable per area keeps link times short on two cores.
  # tnr_add_test(NAME SOURCES... [PROPERTIES PROP VALUE...]): more ctest properties for its tests.
  function(tnr_add_test name)
    cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "PROPERTIES")
    add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
    # One translation unit per executable parses gtest, Eigen and nlohmann once, not once per
    # file (docs/ci.md: the test files were a third of each build's compile time).
    set_target_properties(${name} PROPERTIES UNITY_BUILD ${TNR_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 0)
    target_link_libraries(${name} PRIVATE tnr_test_environment tnr_test_support GTest::gtest GTest::gtest_main)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ${arg_PROPERTIES})
  endfunction()

  # TNR_CONFIG_DIR = the source tree's config/ in every test process (support/test_environment.cpp).
  add_library(tnr_test_environment OBJECT support/test_environment.cpp)
  target_compile_definitions(tnr_test_environment PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

  add_library(tnr_test_support STATIC support/test_support.cpp support/alloc_counter.cpp
    support/capture_builder.cpp support/synthetic_packets.cpp support/sim_pass.cpp)
  target_include_directories(tnr_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
  # Private: the test files reach these through test_support.hpp (cli_path(), config_dir()...).
  target_compile_definitions(tnr_test_support PRIVATE
    TNR_TEST_DATA_DIR="${TNR_TEST_DATA_DIR}"
    TNR_CONFIG_DIR="${TNR_CONFIG_DIR}"
    TNR_CLI_PATH="$<TARGET_FILE:tnr>"
    TNR_BUILD_DIR="${PROJECT_BINARY_DIR}"
    TNR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(tnr_test_support PUBLIC tnr_alloc_counter tnr_runtime tnr_wiring tnr::localisation tnr::drivers tnr::config tnr::firmware_iface
    nlohmann_json::nlohmann_json GTest::gtest)
  add_dependencies(tnr_test_support tnr)

  tnr_add_test(test_firmware_iface
    unit/test_hdl32e_data_packet.cpp
    unit/test_hdl32e_position_packet.cpp
    unit/test_nmea.cpp
    unit/test_scan.cpp)
  tnr_add_test(test_config unit/test_config.cpp)
  tnr_add_test(test_hdl32e_decoding
    unit/test_hdl32e_calibration.cpp
    unit/test_hdl32e_decoder.cpp
    unit/test_scan_assembler.cpp
    unit/test_monterey.cpp
    unit/test_fixed_memory.cpp)
  tnr_add_test(test_lidar_sources
    unit/test_pcap_source.cpp
    unit/test_pcap_writer.cpp
    unit/test_udp_source.cpp)
  target_link_libraries(test_lidar_sources PRIVATE PkgConfig::PCAP Boost::headers Threads::Threads)
  tnr_add_test(test_can_protocols
    unit/test_can_frame.cpp
    unit/test_lynx.cpp
    unit/test_puma.cpp
    unit/test_base_firmware_model.cpp)
  tnr_add_test(test_can_bus
    unit/test_socketcan_bus.cpp
    unit/test_candump_log.cpp
    unit/test_slcan.cpp
    unit/test_slcan_udp_bus.cpp)
  target_link_libraries(test_can_bus PRIVATE Boost::headers Threads::Threads)
  tnr_add_test(test_base_driver
    unit/test_base_kinematics.cpp
    unit/test_wheel_odometry.cpp
    unit/test_base_driver.cpp
    unit/test_base_end_to_end.cpp)
  target_link_libraries(test_base_driver PRIVATE Threads::Threads)
  tnr_add_test(test_sim
    unit/test_sim_world.cpp
    unit/test_sim_lidar.cpp
    unit/test_sim_route.cpp
    unit/test_robot_server.cpp)
  target_link_libraries(test_sim PRIVATE tnr_sim)
  tnr_add_test(test_cloud_files unit/test_cloud_files.cpp)
  tnr_add_test(test_elevation unit/test_elevation_map.cpp cli/test_elevation_cli.cpp)
  target_link_libraries(test_elevation PRIVATE tnr::mapping tnr_sim)
  tnr_add_test(test_envelope unit/test_gaussian_process.cpp unit/test_appearance.cpp unit/test_corridor.cpp unit/test_localises_screen.cpp
               cli/test_envelope_cli.cpp)
  target_link_libraries(test_envelope PRIVATE tnr::localisation)
  tnr_add_test(test_icp unit/test_icp.cpp unit/test_voxel_grid.cpp unit/test_localises.cpp cli/test_icp_cli.cpp)
  target_link_libraries(test_icp PRIVATE tnr::localisation tnr_sim)
  tnr_add_test(test_map_store unit/test_map_store.cpp cli/test_inspect_cli.cpp)
  target_link_libraries(test_map_store PRIVATE tnr::mapping)
  tnr_add_test(test_prune unit/test_prune.cpp cli/test_prune_cli.cpp)
  target_link_libraries(test_prune PRIVATE tnr::localisation tnr_sim)
  tnr_add_test(test_loop_closing unit/test_pose_graph.cpp cli/test_loopclose_cli.cpp cli/test_map_export_cli.cpp)
  target_link_libraries(test_loop_closing PRIVATE tnr::localisation)
  tnr_add_test(test_teach_repeat unit/test_odometry_track.cpp unit/test_teach_repeat.cpp unit/test_node_prefetcher.cpp unit/test_target_builder.cpp
               unit/test_gravity_tilt.cpp cli/test_teach_repeat_cli.cpp cli/test_pass_integrity_cli.cpp)
  target_link_libraries(test_teach_repeat PRIVATE tnr::localisation tnr_sim)
  tnr_add_test(test_runtime unit/test_path_tracker.cpp unit/test_safety_monitor.cpp unit/test_handoffs.cpp
               unit/test_obstacle_corridor.cpp unit/test_status_server.cpp unit/test_service_notifier.cpp
               unit/test_background_thread.cpp unit/test_scan_ground.cpp cli/test_status_cli.cpp)
  target_link_libraries(test_runtime PRIVATE tnr_runtime Threads::Threads)
  tnr_add_test(test_closed_loop unit/test_closed_loop.cpp cli/test_repeat_drive_cli.cpp)
  target_link_libraries(test_closed_loop PRIVATE tnr_runtime tnr_sim Threads::Threads)
  tnr_add_test(test_cli cli/test_cli.cpp cli/test_sim_cli.cpp cli/test_base_cli.cpp cli/test_base_record_cli.cpp cli/test_record_cli.cpp cli/test_sim_serve_cli.cpp)
  target_link_libraries(test_cli PRIVATE tnr_sim)
  # The configuration lookup, the systemd units and the Debian package (docs/deploy.md).
  add_subdirectory(package)
endif()

if(TNR_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(TNR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
