# engine/: the DEM engine (namespace dem). Public API in include/dem, header-only contact
# sub-models in models/, step phases in src/.
seedlab_folder_library(seedlab_engine
  PUBLIC_DEPS Eigen3::Eigen PkgConfig::BULLET OpenMP::OpenMP_CXX
  PRIVATE_DEPS fmt::fmt)
target_include_directories(seedlab_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # "models/..."
# The engine never reads errno after math calls: let sqrt/cbrt compile to plain instructions.
target_compile_options(seedlab_engine PRIVATE -fno-math-errno)
