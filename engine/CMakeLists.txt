# engine/: the DEM engine (namespace dem). Public API in include/dem, header-only contact
# sub-models in models/, step phases in src/.
seedlab_folder_library(seedlab_engine
  PUBLIC_DEPS Eigen3::Eigen PkgConfig::BULLET OpenMP::OpenMP_CXX
  PRIVATE_DEPS fmt::fmt)
target_include_directories(seedlab_engine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # "models/..."
# The engine never reads errno after math calls: let sqrt/cbrt compile to plain instructions.
target_compile_options(seedlab_engine PRIVATE -fno-math-errno)
# The batch kernel's loop must stay one straight-line block for the vectoriser: keep every load
# where it is written (no sinking into a select arm, which would need masked gathers) and let
# divisions be computed in both arms of a select (no FP exception flags are ever read). No FMA
# contraction, so that every clone computes the same bits.
set_source_files_properties(src/hertz_batch.cpp src/bond_batch.cpp src/integrate.cpp PROPERTIES COMPILE_OPTIONS "-fno-tree-sink;-fno-trapping-math;-ffp-contract=off")
