# bench/: speed and memory benchmarks (library used by `seedlab bench`, plus the `bench` target).
seedlab_folder_library(seedlab_bench
  PUBLIC_DEPS seedlab_engine seedlab_render seedlab_media
  PRIVATE_DEPS fmt::fmt OpenMP::OpenMP_CXX)

# `cmake --build build --target bench` runs the benchmarks and prints their figures.
set(SEEDLAB_BENCH_LATTICE_DIR ${CMAKE_BINARY_DIR}/bench-lattice)
add_custom_target(bench
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SEEDLAB_BENCH_LATTICE_DIR}
  COMMAND ${CMAKE_COMMAND} -E chdir ${SEEDLAB_BENCH_LATTICE_DIR} python3 ${CMAKE_SOURCE_DIR}/bench/gen_lattice.py 10000 200000
  COMMAND $<TARGET_FILE:seedlab> bench settle --lattice ${SEEDLAB_BENCH_LATTICE_DIR}/lattice_N10000.xyz --threads 1
  COMMAND $<TARGET_FILE:seedlab> bench settle --lattice ${SEEDLAB_BENCH_LATTICE_DIR}/lattice_N10000.xyz --threads 2 --no-peer
  COMMAND $<TARGET_FILE:seedlab> bench scaling --lattice ${SEEDLAB_BENCH_LATTICE_DIR}/lattice_N10000.xyz ${SEEDLAB_BENCH_LATTICE_DIR}/lattice_N200000.xyz --threads 1 2
  COMMAND $<TARGET_FILE:seedlab> bench render
  COMMAND $<TARGET_FILE:seedlab> bench memory
  DEPENDS seedlab
  USES_TERMINAL
  COMMENT "Running benchmarks (engine settle beside LIGGGHTS, its scaling 10k to 200k and 1 to 2 threads, rendering, host memory)")
