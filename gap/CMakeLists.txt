# gap/: sim-to-real gap diagnosis: lab data sets, effects as data, where/which/how-far
# statistics, blind synthetic checks (namespace dem::gap); the real simulator runs the rigs.
seedlab_folder_library(seedlab_gap
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS seedlab_rigs seedlab_store fmt::fmt Boost::headers)
