# ICP (class-aware, seed 002 eq. 3-4), LOCALISES (seed 000 eq. 1-8); pruning, the repeat
# localiser, the envelope GP and loop closing build on them.
add_library(tnr_icp STATIC
  src/icp.cpp
  src/voxel_grid.cpp
  src/localises.cpp
)
target_include_directories(tnr_icp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_icp PUBLIC tnr_features Eigen3::Eigen PRIVATE nanoflann::nanoflann TBB::tbb)

# Teach, repeat and prune on top of the ICP, the mapper and the map store (seed 000).
add_library(tnr_teach_repeat STATIC
  src/deskew.cpp
  src/local_map_builder.cpp
  src/teach_mapper.cpp
  src/prior_fusion.cpp
  src/taught_path.cpp
  src/repeat_localiser.cpp
  src/node_prefetcher.cpp
  src/target_builder.cpp
  src/prune.cpp
  src/localisability_graph.cpp
  src/fewest_nodes_path.cpp
  src/compound_edge.cpp
  src/node_cloud_cache.cpp
  src/prune_study.cpp
)
target_include_directories(tnr_teach_repeat PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_teach_repeat PUBLIC tnr_icp tnr_elevation tnr_topomap tnr::firmware_iface
  PRIVATE Boost::headers TBB::tbb Threads::Threads)

# The localisation envelope (seed 001): GP regression of the localisation quality, its
# hyperparameters by Ceres' L-BFGS. Offline (training and prediction before a mission).
add_library(tnr_envelope STATIC
  src/envelope/appearance.cpp
  src/envelope/corridor.cpp
  src/envelope/gaussian_process.cpp
  src/envelope/hyperparameter_fit.cpp
  src/envelope/localises_screen.cpp
)
target_include_directories(tnr_envelope PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_envelope PUBLIC tnr_features Eigen3::Eigen PRIVATE Ceres::ceres)

# Loop closing (seed 002, Section 5): loop detection by ICP, the network of poses by Ceres.
add_library(tnr_loop_closing STATIC
  src/loop_closing/loop_closer.cpp
  src/loop_closing/pose_graph.cpp
)
target_include_directories(tnr_loop_closing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_loop_closing PUBLIC tnr_icp Eigen3::Eigen PRIVATE Ceres::ceres)

add_library(tnr_localisation INTERFACE)
add_library(tnr::localisation ALIAS tnr_localisation)
target_link_libraries(tnr_localisation INTERFACE tnr_icp tnr_teach_repeat tnr_envelope tnr_loop_closing tnr::mapping tnr::firmware_iface)
