cmake_minimum_required(VERSION 3.25)
project(seedlab VERSION 0.1.0 DESCRIPTION "Virtual DEM laboratory for seeds and soil" LANGUAGES C CXX)

# Release is the default build type (the brief); Debug turns the sanitizers on.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 23)          # std::expected (g++ 12 has it)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEEDLAB_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(_seedlab_sanitize_default ON)
else()
  set(_seedlab_sanitize_default OFF)
endif()
option(SEEDLAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" ${_seedlab_sanitize_default})
option(SEEDLAB_FPE "Trap floating-point exceptions (NaN, overflow) in the engine" OFF)
option(SEEDLAB_BUILD_TESTS "Build the Catch2 test suite" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(SeedlabDependencies)
include(SeedlabTargets)
include(SeedlabVersion)

# Dependencies point one way (docs/style.md):
#   cli -> gap -> calib -> rigs -> {particles, render, media, store} -> engine ; media -> nothing.
add_subdirectory(engine)
add_subdirectory(media)
add_subdirectory(store)
add_subdirectory(particles)
add_subdirectory(render)
add_subdirectory(rigs)
add_subdirectory(liggghts)
add_subdirectory(calib)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gap/CMakeLists.txt)
  add_subdirectory(gap)
endif()
add_subdirectory(cli)
add_subdirectory(bench)

if(SEEDLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
