# cli/: the `seedlab` executable: argument parsing, config loading (the only text parser).
file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _cli_srcs EXCLUDE REGEX ".*/main\\.cpp$")
add_library(seedlab_cli STATIC ${_cli_srcs} ${SEEDLAB_VERSION_CPP})
add_dependencies(seedlab_cli seedlab_version_gen)
target_include_directories(seedlab_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(seedlab_cli
  PUBLIC seedlab_rigs seedlab_liggghts seedlab_calib seedlab_gap seedlab_store seedlab_bench CLI11::CLI11 tomlplusplus::tomlplusplus
         nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog
  PRIVATE seedlab_options)
target_compile_definitions(seedlab_cli PRIVATE SEEDLAB_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/data")

add_executable(seedlab main.cpp)
target_link_libraries(seedlab PRIVATE seedlab_cli seedlab_options)
set_target_properties(seedlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
