# libFuzzer build (NAVEE_FUZZ=ON; needs clang: CC=clang CXX=clang++, see `make test-fuzz`).
#
# Every library is compiled with coverage instrumentation (fuzzer-no-link) and AddressSanitizer +
# UndefinedBehaviorSanitizer, so that the fuzzers steer through and check the parsers' own code, not just the
# entry point. The fuzz executables themselves add -fsanitize=fuzzer (libFuzzer's main) in
# tests/fuzz/CMakeLists.txt. Include this file before add_subdirectory(src): add_compile_options only
# reaches targets created after it.
if(NAVEE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NAVEE_FUZZ=ON needs clang (configure with CC=clang CXX=clang++); "
                        "found ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
