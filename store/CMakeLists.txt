# store/: the SQLite run store (namespace dem::store). No engine headers.
seedlab_folder_library(seedlab_store
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS SQLite::SQLite3 fmt::fmt)
