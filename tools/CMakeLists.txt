# Executables: `tnr`, one CLI with git-style subcommands.
add_executable(tnr
  tnr/main.cpp
  tnr/cli_support.cpp
  tnr/lidar_settings.cpp
  tnr/cmd_decode.cpp
  tnr/cmd_record.cpp
  tnr/cmd_demo.cpp
)
target_include_directories(tnr PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tnr PRIVATE TNR_CONFIG_DIR="${TNR_CONFIG_DIR}" TNR_VERSION="${PROJECT_VERSION}")
target_link_libraries(tnr PRIVATE tnr::drivers tnr::config tnr::mapping tnr::localisation
  CLI11::CLI11 nlohmann_json::nlohmann_json)
