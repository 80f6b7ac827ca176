# calib/: experimental designs, response surfaces, ANOVA and calibration campaigns
# (namespace dem::calib).
seedlab_folder_library(seedlab_calib
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json seedlab_rigs seedlab_store
  PRIVATE_DEPS fmt::fmt Boost::headers)
