# Generates version.cpp at build time so that `seedlab --version` names the current commit.
set(SEEDLAB_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/seedlab_version.cpp)
add_custom_target(seedlab_version_gen
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${SEEDLAB_VERSION_CPP}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${SEEDLAB_VERSION_CPP}
  COMMENT "Stamping version")
