# render/: offscreen OSMesa renderer (namespace dem::render). Reads dem::WorldView only.
seedlab_folder_library(seedlab_render
  PUBLIC_DEPS seedlab_engine
  PRIVATE_DEPS PkgConfig::OSMESA fmt::fmt)
