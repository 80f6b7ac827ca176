# Finds every dependency the way Debian 12 packages it (docs/toolchain.md).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)                       # Eigen3::Eigen
# Debian's BulletConfig.cmake is broken; the float64 build gives btScalar = double.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)  # PkgConfig::BULLET
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)          # PkgConfig::OSMESA (no libGL)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(PNG REQUIRED)                                         # PNG::PNG
find_package(OpenMP REQUIRED)                                      # OpenMP::OpenMP_CXX
find_package(CLI11 REQUIRED)                                       # CLI11::CLI11
find_package(nlohmann_json 3 REQUIRED)                             # nlohmann_json::nlohmann_json
find_package(tomlplusplus REQUIRED)                                # tomlplusplus::tomlplusplus
find_package(fmt REQUIRED)                                         # fmt::fmt
find_package(spdlog REQUIRED)                                      # spdlog::spdlog
find_package(Boost 1.74 REQUIRED)                                  # Boost::headers (math)
find_package(SQLite3 REQUIRED)                                     # SQLite::SQLite3
if(SEEDLAB_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)                                  # Catch2::Catch2
  include(Catch)
endif()
