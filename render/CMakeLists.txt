# render/: offscreen OSMesa renderer (namespace dem::render). Reads dem::WorldView only; frames
# come out as media::Image (scale bars are drawn with media's cairo overlay).
seedlab_folder_library(seedlab_render
  PUBLIC_DEPS seedlab_engine seedlab_media
  PRIVATE_DEPS PkgConfig::OSMESA fmt::fmt)
