# libFuzzer targets (NAVEE_FUZZ=ON). Every tests/fuzz/fuzz_<area>_<what>.cpp becomes its own executable in
# <build>/fuzz/, linked against the library of its area:
#   fuzz_gguf_*  -> navee_gguf     fuzz_osm_* -> navee_nav     fuzz_image_*, fuzz_dataset_*, fuzz_tfrecord_*,
#   fuzz_waymo_* -> navee_io       fuzz_cdr_*, fuzz_bag_* -> navee_ros     fuzz_safetensors_* -> navee_hf
# A target whose library does not exist (yet) is skipped with a message. scripts/run-fuzzers runs them all.
#
# The libraries must be instrumented too (-fsanitize=fuzzer-no-link,address,undefined); cmake/NaveeFuzz.cmake
# adds that globally and must be included by the top-level CMakeLists.txt before add_subdirectory(src).

set(NAVEE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
set(NAVEE_FUZZ_OUTPUT_DIR ${PROJECT_BINARY_DIR}/fuzz)

add_custom_target(navee_fuzz_all)

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS fuzz_sources)
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^fuzz_gguf_")
    set(lib navee_gguf)
  elseif(name MATCHES "^fuzz_osm_")
    set(lib navee_nav)
  elseif(name MATCHES "^fuzz_(image|dataset|tfrecord|waymo)_")
    set(lib navee_io)
  elseif(name MATCHES "^fuzz_(cdr|bag)_")
    set(lib navee_ros)
  elseif(name MATCHES "^fuzz_safetensors_")
    set(lib navee_hf)
  else()
    message(FATAL_ERROR "${src}: fuzz targets are named fuzz_gguf_*, fuzz_osm_*, fuzz_image_*, fuzz_dataset_*, fuzz_tfrecord_*, fuzz_waymo_*, fuzz_cdr_*, fuzz_bag_* or fuzz_safetensors_* "
                        "(the prefix picks the library to link)")
  endif()
  if(NOT TARGET ${lib})
    message(STATUS "fuzz: skipping ${name} (library ${lib} is not built)")
    continue()
  endif()
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${NAVEE_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${NAVEE_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE ${lib})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${NAVEE_FUZZ_OUTPUT_DIR})
  navee_warnings(${name})
  add_dependencies(navee_fuzz_all ${name})
endforeach()

# Writes writer-made GGUF seed files into a folder (scripts/run-fuzzers adds them to the GGUF corpora).
# A plain program: it has its own main, so it links without libFuzzer.
add_executable(navee_fuzz_seeds_gguf make_gguf_seeds.cpp)
target_link_libraries(navee_fuzz_seeds_gguf PRIVATE navee_gguf)
set_target_properties(navee_fuzz_seeds_gguf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${NAVEE_FUZZ_OUTPUT_DIR})
navee_warnings(navee_fuzz_seeds_gguf)
add_dependencies(navee_fuzz_all navee_fuzz_seeds_gguf)
