# particles/: seed and soil templates, size distributions, materials database, packing
# (namespace dem::particles).
seedlab_folder_library(seedlab_particles
  PUBLIC_DEPS seedlab_engine nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Boost::headers)
