# libFuzzer targets, built in the one clang ASan+UBSan tree that also runs the sanitized tests
# (build-san/: scripts/sanitize_flags.sh; scripts/test.sh --sanitize and scripts/fuzz.sh use it).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TNR_BUILD_FUZZERS needs clang (libFuzzer): set CXX=clang++-14")
endif()
foreach(target fuzz_packet_decoder fuzz_pcap_reader fuzz_can_decoders fuzz_candump_parser fuzz_slcan_parser)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE tnr::drivers PkgConfig::PCAP)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The file readers of the tools and the map store (issue #20): each one's library, no pcap.
add_executable(fuzz_cloud_readers fuzz_cloud_readers.cpp)
target_link_libraries(fuzz_cloud_readers PRIVATE tnr_wiring)
add_executable(fuzz_map_node_decoder fuzz_map_node_decoder.cpp)
# node_codec.hpp is the store's private header: the decoder is called past the reader's CRC.
target_include_directories(fuzz_map_node_decoder PRIVATE ${PROJECT_SOURCE_DIR}/mapping/src)
target_link_libraries(fuzz_map_node_decoder PRIVATE tnr::mapping)
add_executable(fuzz_config_files fuzz_config_files.cpp)
# The shipped icp.yaml, elevation.yaml and calibration, copied beside each fuzzed file.
target_compile_definitions(fuzz_config_files PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}")
target_link_libraries(fuzz_config_files PRIVATE tnr_wiring)
add_executable(fuzz_csv_readers fuzz_csv_readers.cpp)
target_link_libraries(fuzz_csv_readers PRIVATE tnr_runtime)
foreach(target fuzz_cloud_readers fuzz_map_node_decoder fuzz_config_files fuzz_csv_readers)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
