# tests/ mirrors the source tree; one Catch2 executable per folder.
add_library(seedlab_catch_main OBJECT catch_main.cpp)
target_link_libraries(seedlab_catch_main PUBLIC Catch2::Catch2)

set(_seedlab_test_folders engine media store particles render rigs liggghts calib gap cli)
foreach(folder ${_seedlab_test_folders})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
