# liggghts/: runs a rig on LIGGGHTS 3.8 through mpirun (namespace dem::liggghts): writes the case
# (STL walls, templates, materials, contact model), runs it, reads the dumps back and passes them
# through the rig's own instrument.
seedlab_folder_library(seedlab_liggghts
  PUBLIC_DEPS seedlab_rigs nlohmann_json::nlohmann_json
  PRIVATE_DEPS seedlab_render seedlab_particles fmt::fmt spdlog::spdlog)
