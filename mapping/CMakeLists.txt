# The fixed-memory extended elevation map (seed 002) and the topometric map (seed 000).
# tnr_features: the shared, header-only types (point classes, class-tagged feature clouds).
add_library(tnr_features INTERFACE)
target_include_directories(tnr_features INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_features INTERFACE Eigen3::Eigen)

# The extended elevation map: Kalman heights, intervals, classes, feature extraction.
add_library(tnr_elevation STATIC
  src/elevation_map.cpp
  src/height_intervals.cpp
  src/cell_classifier.cpp
  src/features.cpp
)
target_include_directories(tnr_elevation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_elevation PUBLIC tnr_features tnr::firmware_iface)

# The topometric map: nodes (local maps), edges, metadata; the *.tnrmap store (SQLite).
# zlib: the node blobs' CRC-32 and deflate (docs/map_format.md).
find_package(ZLIB REQUIRED)
add_library(tnr_topomap STATIC
  src/map_store.cpp
  src/map_reader.cpp
  src/map_sqlite.cpp
  src/node_codec.cpp
  src/topometric_map.cpp
)
target_include_directories(tnr_topomap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_topomap PUBLIC tnr_features Eigen3::Eigen PRIVATE PkgConfig::SQLITE3 ZLIB::ZLIB)

add_library(tnr_mapping INTERFACE)
add_library(tnr::mapping ALIAS tnr_mapping)
target_link_libraries(tnr_mapping INTERFACE tnr_features tnr_elevation tnr_topomap tnr::firmware_iface)
