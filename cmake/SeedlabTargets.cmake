# Common compile settings for every seedlab target.
add_library(seedlab_options INTERFACE)
target_compile_options(seedlab_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  # GCC 12 reports false -Wrestrict positives inside libstdc++ string code (GCC bug 105651).
  -Wno-restrict)
if(SEEDLAB_WERROR)
  target_compile_options(seedlab_options INTERFACE -Werror)
endif()
if(SEEDLAB_SANITIZE)
  # -O1 as the ASan documentation recommends: at -O0 the rig simulations in the suite run about
  # 150x slower than in Release and the longest ones exceed ctest's timeout.
  # GCC 12 at -O1 with the sanitizers reports false -Wmaybe-uninitialized inside libstdc++'s
  # std::regex/std::function, so that warning is off in this configuration only.
  target_compile_options(seedlab_options INTERFACE -O1 -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
  target_link_options(seedlab_options INTERFACE -fsanitize=address,undefined)
endif()
if(SEEDLAB_FPE)
  target_compile_definitions(seedlab_options INTERFACE DEM_TRAP_FPE=1)
endif()

# seedlab_library(NAME folder SOURCES ... DEPS ...): one library target per top-level folder,
# public headers in <folder>/include.
function(seedlab_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE seedlab_options ${ARG_PRIVATE_DEPS})
endfunction()

# Third-party headers are system headers: their warnings are not ours.
foreach(tgt Eigen3::Eigen PkgConfig::BULLET)
  get_target_property(_inc ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    set_target_properties(${tgt} PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_inc}")
  endif()
endforeach()

# seedlab_folder_library(NAME PUBLIC_DEPS ... PRIVATE_DEPS ...): the library of one top-level
# folder, built from <folder>/src/*.cpp (globbed, so new files need no CMake edit) with public
# headers in <folder>/include.
function(seedlab_folder_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS;EXTRA_SOURCES" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  list(APPEND _srcs ${ARG_EXTRA_SOURCES})
  if(_srcs)
    add_library(${name} STATIC ${_srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE seedlab_options ${ARG_PRIVATE_DEPS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
endfunction()

# seedlab_test(NAME DEPS ...): one Catch2 executable from the *.cpp files of the current test
# folder; every TEST_CASE becomes a ctest test.
function(seedlab_test name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(${name} ${_srcs})
  target_link_libraries(${name} PRIVATE seedlab_catch_main seedlab_options ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE
    SEEDLAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The sanitizer build (-O1, ASan + UBSan) runs the rig simulations 10-20x slower than Release.
  set(_timeout 600)
  if(SEEDLAB_SANITIZE)
    set(_timeout 2400)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT ${_timeout})
endfunction()
