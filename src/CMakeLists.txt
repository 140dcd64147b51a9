# One static library per concern; dependencies point downwards:
# runtime/ee/nav -> model -> kernels/gguf -> core. Sources are globbed per folder so that a new file
# lands in its module by being placed there (CONFIGURE_DEPENDS re-globs on every build).

option(NAVEE_UNITY_LIBS "Compile each library's files in batches (faster builds)" ON)
set(NAVEE_UNITY_LIBS_BATCH_SIZE 8 CACHE STRING "Library files per unity batch (0: one batch per module)")

function(navee_module name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  navee_isa_sources(srcs ${srcs})
  if(NOT srcs)
    # A module whose code has not landed yet still links (keeps the build usable while it grows).
    set(empty ${CMAKE_CURRENT_BINARY_DIR}/${name}_empty.cpp)
    file(WRITE ${empty} "// ${name}: no sources yet\n")
    set(srcs ${empty})
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
  navee_warnings(${name})
  # A module's files compile in batches (one translation unit per batch): the standard library, fmt, JSON
  # and YAML headers are parsed once per batch instead of once per file, most of a build's time (and of
  # CI's). File-local names must therefore not clash across a module's files. Files with their own
  # COMPILE_OPTIONS (the per-ISA kernels, the llama.cpp-numerics files) still compile on their own.
  if(NAVEE_UNITY_LIBS)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${NAVEE_UNITY_LIBS_BATCH_SIZE})
  endif()
endfunction()

navee_module(navee_core core)
target_link_libraries(navee_core PUBLIC fmt::fmt Threads::Threads)
# The scalar block formats are bit-exact against ggml only without fused multiply-adds.
target_compile_options(navee_core PRIVATE -ffp-contract=off)

navee_module(navee_kernels kernels)
target_link_libraries(navee_kernels PUBLIC navee_core)
# llama.cpp numerics: ggml's roundings are reproduced with explicit fma only (docs/numerics.md).
file(GLOB llamacpp_numerics CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/attention_llamacpp*.cpp)
set_property(SOURCE ${llamacpp_numerics} APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off)

if(NOT NAVEE_KERNELS_ONLY)
  navee_module(navee_gguf gguf)
  target_link_libraries(navee_gguf PUBLIC navee_core)

  navee_module(navee_model model)
  target_link_libraries(navee_model PUBLIC navee_gguf navee_kernels)
  # Byte-level BPE pre-tokenizers: the regexes of tokenizer.json / llama.cpp (\p{L}, \p{N}, lookahead) run
  # on ICU's regex engine (Debian's libicu-dev).
  find_package(ICU REQUIRED COMPONENTS uc i18n)
  target_link_libraries(navee_model PRIVATE ICU::uc ICU::i18n)

  find_package(pugixml REQUIRED)
  find_package(PkgConfig REQUIRED)
  list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
  find_package(GeographicLib REQUIRED)
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json REQUIRED)
  # Hugging Face input: safetensors (single and sharded), config.json and tokenizer.json -> GGUF (navee convert).
  navee_module(navee_hf hf)
  # navee_model (private): the GPT-2 byte alphabet and the seeded generator of the random checkpoints.
  target_link_libraries(navee_hf PUBLIC navee_gguf PRIVATE navee_model nlohmann_json::nlohmann_json)
  navee_module(navee_nav nav)
  target_link_libraries(navee_nav PUBLIC navee_core PRIVATE pugixml::pugixml ${GeographicLib_LIBRARIES} yaml-cpp nlohmann_json::nlohmann_json)
  target_include_directories(navee_nav PRIVATE ${GeographicLib_INCLUDE_DIRS})

  # Image files (JPEG via libjpeg-turbo, PNG via libpng) into core's ImageRGB8; dataset manifests and
  # importers (JSONL, COCO JSON, Bosch YAML, CSV).
  find_package(JPEG REQUIRED)
  find_package(PNG REQUIRED)
  find_package(OpenSSL REQUIRED)  # SHA-256 of model files (profiles and exit tables name what they were made with)
  navee_module(navee_io io)
  target_link_libraries(navee_io PUBLIC navee_core PRIVATE JPEG::JPEG PNG::PNG yaml-cpp nlohmann_json::nlohmann_json
                                                          OpenSSL::Crypto)
  # Waymo Open Dataset frames: C++ generated at build time by protoc from the vendored, trimmed protos
  # (third_party/waymo_open_dataset/README.md), protobuf-lite, in a library of its own so that navee's
  # warning flags stay off generated code; only src/io/waymo_frame.cpp includes its headers.
  find_package(Protobuf REQUIRED)
  set(waymo_proto_root ${PROJECT_SOURCE_DIR}/third_party/waymo_open_dataset/src)
  set(waymo_proto_out ${CMAKE_CURRENT_BINARY_DIR}/waymo_proto)
  set(waymo_proto_srcs)
  foreach(proto dataset label)
    set(generated ${waymo_proto_out}/waymo_open_dataset/${proto}.pb)
    add_custom_command(OUTPUT ${generated}.cc ${generated}.h
      COMMAND ${CMAKE_COMMAND} -E make_directory ${waymo_proto_out}
      COMMAND protobuf::protoc --cpp_out=${waymo_proto_out} -I ${waymo_proto_root} ${waymo_proto_root}/waymo_open_dataset/${proto}.proto
      DEPENDS ${waymo_proto_root}/waymo_open_dataset/${proto}.proto protobuf::protoc
      COMMENT "protoc: waymo_open_dataset/${proto}.proto" VERBATIM)
    list(APPEND waymo_proto_srcs ${generated}.cc ${generated}.h)
  endforeach()
  add_library(navee_waymo_proto STATIC ${waymo_proto_srcs})
  target_include_directories(navee_waymo_proto SYSTEM PUBLIC ${waymo_proto_out})
  target_link_libraries(navee_waymo_proto PUBLIC protobuf::libprotobuf-lite)
  target_link_libraries(navee_io PRIVATE navee_waymo_proto)

  # Nav-EE: tasks, profiling, exit selection, exit latency, reports.
  navee_module(navee_ee ee)
  target_link_libraries(navee_ee PUBLIC navee_model navee_io PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

  # The online runtime: navigation context -> tasks -> exit layers over a camera stream (navee drive).
  navee_module(navee_runtime runtime)
  target_link_libraries(navee_runtime PUBLIC navee_ee navee_nav PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

  # ROS 2 data without ROS: the XCDR1 (classic CDR) messages of the Autoware topics navee reads and
  # writes, and rosbag2 recordings (.db3 through SQLite, .mcap with zstd/lz4 chunks).
  find_package(SQLite3 REQUIRED)
  pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
  pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
  navee_module(navee_ros ros)
  target_link_libraries(navee_ros PUBLIC navee_core PRIVATE SQLite::SQLite3 PkgConfig::ZSTD PkgConfig::LZ4 yaml-cpp)

  # Autoware messages <-> the runtime: routes, poses and camera frames in, results out; rosbag2 drives.
  navee_module(navee_autoware autoware)
  target_link_libraries(navee_autoware PUBLIC navee_runtime navee_ros)

  # Autoware over Cyclone DDS without ROS (optional: on when Debian's cyclonedds-dev + cyclonedds-tools
  # are installed, which scripts/setup does). The message types are compiled by idlc from idl/ at build
  # time, for the Autoware release NAVEE_AUTOWARE_MSGS (fields changed between releases: docs/autoware.md).
  find_package(CycloneDDS QUIET)
  find_program(NAVEE_IDLC idlc)
  set(NAVEE_AUTOWARE_MSGS "1.12.0" CACHE STRING "autoware_msgs release the DDS types follow (MAJOR.MINOR.PATCH)")
  if(CycloneDDS_FOUND AND NAVEE_IDLC AND NOT CMAKE_CROSSCOMPILING)
    if(NOT NAVEE_AUTOWARE_MSGS MATCHES "^([0-9]+)\\.([0-9]+)\\.([0-9]+)$")
      message(FATAL_ERROR "NAVEE_AUTOWARE_MSGS='${NAVEE_AUTOWARE_MSGS}': expected MAJOR.MINOR.PATCH, e.g. 1.12.0")
    endif()
    math(EXPR navee_autoware_msgs_number "${CMAKE_MATCH_1} * 10000 + ${CMAKE_MATCH_2} * 100 + ${CMAKE_MATCH_3}")
    enable_language(C)
    set(idl_dir ${PROJECT_SOURCE_DIR}/idl)
    set(idl_out ${CMAKE_CURRENT_BINARY_DIR}/dds_types)
    file(MAKE_DIRECTORY ${idl_out})
    file(GLOB idl_files CONFIGURE_DEPENDS ${idl_dir}/*.idl)
    set(idl_sources)
    foreach(idl IN LISTS idl_files)
      get_filename_component(stem ${idl} NAME_WE)
      add_custom_command(
        OUTPUT ${idl_out}/${stem}.c ${idl_out}/${stem}.h
        COMMAND ${NAVEE_IDLC} -DAUTOWARE_MSGS_VERSION=${navee_autoware_msgs_number} -I ${idl_dir} -o ${idl_out} ${idl}
        DEPENDS ${idl_files}
        COMMENT "idlc ${stem}.idl (autoware_msgs ${NAVEE_AUTOWARE_MSGS})")
      list(APPEND idl_sources ${idl_out}/${stem}.c)
    endforeach()
    add_library(navee_dds_types STATIC ${idl_sources})
    target_include_directories(navee_dds_types PUBLIC ${idl_out})
    target_link_libraries(navee_dds_types PUBLIC CycloneDDS::ddsc)
    navee_module(navee_dds dds)
    target_link_libraries(navee_dds PUBLIC navee_ros PRIVATE navee_dds_types CycloneDDS::ddsc)
    target_compile_definitions(navee_dds PUBLIC NAVEE_HAVE_DDS=1 NAVEE_AUTOWARE_MSGS_VERSION=${navee_autoware_msgs_number}
                                                NAVEE_AUTOWARE_MSGS_TEXT="${NAVEE_AUTOWARE_MSGS}")
    message(STATUS "navee: Autoware over Cyclone DDS ${CycloneDDS_VERSION} (autoware_msgs ${NAVEE_AUTOWARE_MSGS})")
  else()
    message(STATUS "navee: no Cyclone DDS (cyclonedds-dev, cyclonedds-tools): navee autoware is not built")
  endif()

  # Umbrella target for applications.
  add_library(navee INTERFACE)
  target_link_libraries(navee INTERFACE navee_autoware navee_runtime navee_ee navee_model navee_nav navee_io navee_ros
                                  navee_hf)
endif()
