# particles/: seed and soil templates, size distributions, materials database, packing
# (namespace dem::particles).
seedlab_folder_library(seedlab_particles
  PUBLIC_DEPS seedlab_engine nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt Boost::headers)

# The README's particle gallery (needs the renderer; not part of the default build):
#   cmake --build <build> --target seedlab_particle_gallery
#   <build>/particles/seedlab_particle_gallery particles/docs /work/shared
add_executable(seedlab_particle_gallery EXCLUDE_FROM_ALL tools/particle_gallery.cpp)
target_link_libraries(seedlab_particle_gallery PRIVATE seedlab_particles seedlab_render seedlab_media seedlab_options
                      fmt::fmt)
