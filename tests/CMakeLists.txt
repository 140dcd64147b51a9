# One GoogleTest executable per area (tests/<area>/*.cpp), registered with CTest through
# gtest_discover_tests. Labels let CI pick subsets: the sanitizer build runs "parser" and "kernels".
if(CMAKE_CROSSCOMPILING)
  # No GoogleTest for the target architecture is installed: build it from Debian's sources (they define
  # the GTest::gtest and GTest::gtest_main aliases).
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${PROJECT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

set(NAVEE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Fixtures and golden data (../shared)")
# Global switch for the areas that opt in with UNITY (see navee_test_area): OFF compiles every test file
# on its own, e.g. to check that each file includes what it uses.
option(NAVEE_UNITY_TESTS "Compile the opted-in test areas' files in batches (faster builds)" ON)
# Files per batch; 0 puts a whole area into one batch (a quick check that no two files of an area clash).
set(NAVEE_UNITY_BATCH_SIZE 8 CACHE STRING "Test files per unity batch (0: one batch per area)")

# Every test executable of a parser or kernel area: what the sanitizer build runs.
add_custom_target(navee_tests_parser_kernels)

# navee_test_area(<area> LIBS <lib>... [LABELS <label>...] [UNITY])
# UNITY: the area's files compile in batches (needs file-local names that do not clash across the area's
# files: shared helpers live in tests/support/, file-specific ones get file-specific names).
function(navee_test_area area)
  cmake_parse_arguments(ARG "UNITY" "" "LIBS;LABELS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  navee_isa_sources(srcs ${srcs})
  set(target navee_test_${area})
  add_executable(${target} ${srcs})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${target} PRIVATE NAVEE_SHARED_DIR_DEFAULT="${NAVEE_SHARED_DIR}"
                                               NAVEE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               NAVEE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  navee_warnings(${target})
  # Test code is glue around the library (which keeps its -O3): -O1 compiles it about a quarter faster
  # and runs the same assertions. Numerics do not change: no fast-math, no contraction in ISO C++ mode.
  # The sanitizer build (RelWithDebInfo) too: -O1 is what AddressSanitizer recommends anyway.
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  # Test files compile in batches (one translation unit per batch): GoogleTest, JSON and fmt are parsed
  # and instantiated once per batch instead of once per file, which is most of a test file's build time.
  # Files with per-ISA flags (navee_isa_sources sets their COMPILE_OPTIONS) stay out of the batches:
  # CMake compiles a file with its own COMPILE_OPTIONS on its own.
  if(ARG_UNITY AND NAVEE_UNITY_TESTS)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${NAVEE_UNITY_BATCH_SIZE})
  endif()
  # One label per test, the area's name (a list here would be split into separate properties).
  gtest_discover_tests(${target} PROPERTIES LABELS ${area} DISCOVERY_TIMEOUT 120)
  if("parser" IN_LIST ARG_LABELS OR "kernels" IN_LIST ARG_LABELS)
    add_dependencies(navee_tests_parser_kernels ${target})
  endif()
endfunction()

navee_test_area(core LIBS navee_core LABELS "parser;kernels" UNITY)
navee_test_area(kernels LIBS navee_kernels LABELS kernels UNITY)
if(NOT NAVEE_KERNELS_ONLY)
  navee_test_area(gguf LIBS navee_gguf LABELS parser UNITY)
  # Block formats against golden/dequant and the fixture files (needs the GGUF reader).
  navee_test_area(quant LIBS navee_gguf LABELS "parser;kernels" UNITY)
  navee_test_area(model LIBS navee_model UNITY)
  navee_test_area(nav LIBS navee_nav LABELS parser UNITY)
  navee_test_area(hf LIBS navee_hf navee_model LABELS parser UNITY)  # safetensors, config/tokenizer.json, convert
  # The DeepSeek-VL2 path on converted files (vision and decoder against the golden data, random
  # checkpoints): model numerics rather than input parsing, so not in the sanitizer build.
  navee_test_area(dsvl2 LIBS navee_hf navee_model navee_io UNITY)
  navee_test_area(io LIBS navee_io LABELS parser UNITY)
  navee_test_area(vision LIBS navee_model navee_io UNITY)
  navee_test_area(ee LIBS navee_ee UNITY)
  navee_test_area(runtime LIBS navee_runtime UNITY)
  navee_test_area(ros LIBS navee_ros LABELS parser UNITY)
  if(TARGET navee_dds)
    navee_test_area(dds LIBS navee_dds UNITY)
  endif()
  navee_test_area(cli LIBS navee UNITY)
  if(TARGET navee_test_cli AND TARGET navee_cli)
    add_dependencies(navee_test_cli navee_cli)  # the CLI tests run bin/navee
    # ... and the generators of the demo's models and frames (tests/cli/demo_scenes_test.cpp, demo_drive_test.cpp)
    add_dependencies(navee_test_cli navee_random_llama navee_random_mmproj navee_demo_scenes navee_demo_drive)
  endif()
  # The demo scene generator's library (tools/demo_generate.hpp): it lives with the tools and needs core only.
  if(TARGET navee_demo_scene)
    navee_test_area(demo LIBS navee_demo_scene UNITY)
  endif()
  # The README's first command in a quick form: every section of scripts/demo end to end on the embedded
  # model, into its own folder (a user's build/demo is left alone).
  if(TARGET navee_demo_programs)
    add_test(NAME demo_quick COMMAND env NAVEE_DEMO_QUICK=1 NAVEE_DEMO_OUT=${PROJECT_BINARY_DIR}/demo-quick
                                     ${PROJECT_SOURCE_DIR}/scripts/demo ${PROJECT_BINARY_DIR})
    set_tests_properties(demo_quick PROPERTIES LABELS demo TIMEOUT 900)
  endif()
  # libtorch against navee on the embedded model (trainer/, only with -DNAVEE_TRAINER=ON).
  if(TARGET navee_trainer)
    navee_test_area(trainer LIBS navee_trainer)
  endif()
endif()

if(NAVEE_FUZZ)
  add_subdirectory(fuzz)
endif()
