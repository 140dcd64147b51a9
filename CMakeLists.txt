cmake_minimum_required(VERSION 3.25)
project(navee VERSION 0.1.0 LANGUAGES CXX)

# navee: early-exit VLM engine guided by navigation context. See ../shared/docs/ARCHITECTURE.md
# and docs/ for the design. Every dependency is a Debian 12 package (scripts/setup installs them).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NAVEE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(NAVEE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(NAVEE_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(NAVEE_BUILD_APPS "Build the navee command" ON)
option(NAVEE_BUILD_TESTS "Build the tests" ON)
option(NAVEE_BUILD_BENCH "Build the benchmarks" ON)
# The ARM64 cross build only needs the library and the kernel tests.
option(NAVEE_KERNELS_ONLY "Build only core + kernels (+ their tests)" OFF)
# The trainer of the embedded model (trainer/, issue 11): needs Debian's libtorch-dev (scripts/setup --trainer).
option(NAVEE_TRAINER "Build navee-train (libtorch)" OFF)
if(NAVEE_TRAINER)
  # Here, not in trainer/: libtorch's imported targets must be visible to tests/ too (tests/trainer).
  find_package(Torch REQUIRED)
endif()

include(cmake/NaveeWarnings.cmake)
include(cmake/NaveeIsa.cmake)
include(cmake/NaveeFuzz.cmake)

if(NAVEE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
if(CMAKE_CROSSCOMPILING)
  # The cross sysroot has no fmt library: use the host's fmt headers header-only, through a directory that
  # holds just an `fmt` link so that the rest of /usr/include cannot shadow the target's own headers.
  set(NAVEE_CROSS_FMT_DIR ${PROJECT_BINARY_DIR}/cross-include)
  file(MAKE_DIRECTORY ${NAVEE_CROSS_FMT_DIR})
  file(CREATE_LINK /usr/include/fmt ${NAVEE_CROSS_FMT_DIR}/fmt SYMBOLIC)
  add_library(navee_fmt_header_only INTERFACE)
  target_include_directories(navee_fmt_header_only SYSTEM INTERFACE ${NAVEE_CROSS_FMT_DIR})
  target_compile_definitions(navee_fmt_header_only INTERFACE FMT_HEADER_ONLY)
  add_library(fmt::fmt ALIAS navee_fmt_header_only)
else()
  find_package(fmt REQUIRED)
endif()

enable_testing()
add_subdirectory(src)
if(NAVEE_BUILD_APPS AND NOT NAVEE_KERNELS_ONLY)
  add_subdirectory(apps/navee)
  add_subdirectory(tools)
  if(NAVEE_TRAINER)
    add_subdirectory(trainer)
  endif()
endif()
if(NAVEE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(NAVEE_BUILD_BENCH AND NOT NAVEE_KERNELS_ONLY)
  add_subdirectory(bench)
endif()
