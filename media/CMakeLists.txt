# media/: images, video and cairo overlays/plots (namespace dem::media). No engine headers.
seedlab_folder_library(seedlab_media
  PUBLIC_DEPS PNG::PNG PkgConfig::CAIRO
  PRIVATE_DEPS PkgConfig::LIBAV fmt::fmt)
