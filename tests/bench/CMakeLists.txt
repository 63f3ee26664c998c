# Google Benchmark programs: speed goals are proven here, not by timed tests.
find_package(benchmark REQUIRED)
add_executable(bench_hdl32e_decode bench_hdl32e_decode.cpp)
target_link_libraries(bench_hdl32e_decode PRIVATE tnr::drivers benchmark::benchmark)
target_compile_definitions(bench_hdl32e_decode PRIVATE
  TNR_MONTEREY_PCAP="${TNR_TEST_DATA_DIR}/kitware-veloview-monterey/monterey-first-100-packets.pcap")

add_executable(bench_base_odometry bench_base_odometry.cpp)
target_link_libraries(bench_base_odometry PRIVATE tnr::drivers benchmark::benchmark)

add_executable(bench_sim_world bench_sim_world.cpp)
target_link_libraries(bench_sim_world PRIVATE tnr_sim benchmark::benchmark)
target_compile_definitions(bench_sim_world PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

add_executable(bench_sim_lidar bench_sim_lidar.cpp)
target_link_libraries(bench_sim_lidar PRIVATE tnr_sim benchmark::benchmark)
target_compile_definitions(bench_sim_lidar PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE tnr_sim benchmark::benchmark)
target_compile_definitions(bench_sim PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

add_executable(bench_elevation_map bench_elevation_map.cpp)
target_link_libraries(bench_elevation_map PRIVATE tnr::mapping tnr_wiring benchmark::benchmark)
target_compile_definitions(bench_elevation_map PRIVATE TNR_TEST_DATA_DIR="${TNR_TEST_DATA_DIR}" TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

add_executable(bench_icp bench_icp.cpp)
target_link_libraries(bench_icp PRIVATE tnr::localisation tnr_wiring benchmark::benchmark)
target_include_directories(bench_icp PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_icp PRIVATE TNR_TEST_DATA_DIR="${TNR_TEST_DATA_DIR}" TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")
# The peer (Debian's libopen3d-dev), optional: compiled in only when found.
find_package(Open3D QUIET)
if(Open3D_FOUND)
  target_link_libraries(bench_icp PRIVATE Open3D::Open3D)
  target_compile_definitions(bench_icp PRIVATE TNR_HAVE_OPEN3D=1)
endif()
# Seed 002 Fig. 15: classified vs unclassified ICP from random displaced starts (docs/icp.md).
add_executable(icp_displacement_study icp_displacement_study.cpp)
target_link_libraries(icp_displacement_study PRIVATE tnr::localisation tnr_wiring tnr_sim)
target_include_directories(icp_displacement_study PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
target_compile_definitions(icp_displacement_study PRIVATE TNR_TEST_DATA_DIR="${TNR_TEST_DATA_DIR}" TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

add_executable(bench_prune bench_prune.cpp)
target_link_libraries(bench_prune PRIVATE tnr::localisation tnr_wiring tnr_sim benchmark::benchmark)
target_compile_definitions(bench_prune PRIVATE TNR_TEST_DATA_DIR="${TNR_TEST_DATA_DIR}" TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")

# The *.tnrmap store: write / load time per node, bytes per node (docs/BENCHMARKS.md).
add_executable(bench_map_store bench_map_store.cpp)
target_link_libraries(bench_map_store PRIVATE tnr::mapping tnr_wiring benchmark::benchmark)
target_compile_definitions(bench_map_store PRIVATE TNR_TEST_DATA_DIR="${TNR_TEST_DATA_DIR}")

# Teach and repeat per scan (needs the test support library: built with the tests).
if(TARGET tnr_test_support)
  add_executable(bench_teach_repeat bench_teach_repeat.cpp)
  target_link_libraries(bench_teach_repeat PRIVATE tnr_test_support tnr::localisation benchmark::benchmark)
endif()

# The envelope GP: eq. (7) with its gradient, the hyperparameter search, one prediction.
add_executable(bench_envelope bench_envelope.cpp)
target_link_libraries(bench_envelope PRIVATE tnr::localisation benchmark::benchmark)

# Loop closing's optimisation alone (Ceres): a drifted closed loop at the loop world's and the
# seed's outer loop's size.
add_executable(bench_pose_graph bench_pose_graph.cpp)
target_link_libraries(bench_pose_graph PRIVATE tnr::localisation benchmark::benchmark)
