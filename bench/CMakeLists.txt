# bench/: speed and memory benchmarks (library used by `seedlab bench`, plus the `bench` target).
seedlab_folder_library(seedlab_bench
  PUBLIC_DEPS seedlab_engine seedlab_render seedlab_media
  PRIVATE_DEPS fmt::fmt)
