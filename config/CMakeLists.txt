# The shipped YAML files (this folder) and the validating loader every tool uses.
add_library(tnr_config src/config_file.cpp)
add_library(tnr::config ALIAS tnr_config)
target_include_directories(tnr_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnr_config PUBLIC yaml-cpp)
