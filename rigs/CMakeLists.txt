# rigs/: one class per apparatus plus reusable instruments (namespace dem::rigs).
seedlab_folder_library(seedlab_rigs
  PUBLIC_DEPS seedlab_engine seedlab_particles seedlab_render seedlab_media seedlab_store
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt spdlog::spdlog)
