# Generators for fixtures, benchmark models and the demo's data (random-weight models, synthetic frames).
find_package(CLI11 REQUIRED)

function(navee_tool target binary)
  add_executable(${target} ${ARGN})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${binary} RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_link_libraries(${target} PRIVATE navee CLI11::CLI11)
  navee_warnings(${target})
endfunction()

navee_tool(navee_random_llama navee-random-llama make_random_llama.cpp)
navee_tool(navee_random_mmproj navee-random-mmproj make_random_mmproj.cpp)
navee_tool(navee_random_dsvl2 navee-random-dsvl2 make_random_dsvl2.cpp)
# The scene generator as a library: navee-demo-scenes, navee-demo-drive and the trainer of the embedded
# model (issue 11) link it; it needs navee's core only (tools/demo_generate.hpp is its API).
add_library(navee_demo_scene STATIC demo_scene.cpp demo_objects.cpp demo_generate.cpp demo_drive_scene.cpp)
target_include_directories(navee_demo_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(navee_demo_scene PUBLIC navee_core)
navee_warnings(navee_demo_scene)
# The demo's generators link only what they use (not the umbrella navee target), so that `make demo`
# builds them without the inference stack.
function(navee_demo_tool target binary)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${binary} RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_link_libraries(${target} PRIVATE navee_demo_scene ${ARG_LIBS} CLI11::CLI11)
  navee_warnings(${target})
endfunction()
navee_demo_tool(navee_demo_scenes navee-demo-scenes SOURCES make_demo_scenes.cpp LIBS navee_io)
# Frames along a recorded drive, with the map's lights and crosswalks, for `navee drive`
# (tests/cli/demo_drive_test.cpp).
find_package(nlohmann_json REQUIRED)
navee_demo_tool(navee_demo_drive navee-demo-drive SOURCES make_demo_drive.cpp
                LIBS navee_io navee_nav nlohmann_json::nlohmann_json)
# A CSV drive as a rosbag2 file with Autoware's topics; and a bag played onto DDS as Autoware publishes it
# (tests/cli/autoware_test.cpp runs `navee autoware` against it).
navee_tool(navee_drive_bag navee-drive-bag make_drive_bag.cpp)
if(TARGET navee_dds)
  navee_tool(navee_ros_play navee-ros-play ros_play.cpp)
  target_link_libraries(navee_ros_play PRIVATE navee_dds)
endif()
# What `make demo` builds (scripts/demo runs these and nothing else): not the tests, not the benchmarks.
add_custom_target(navee_demo_programs)
add_dependencies(navee_demo_programs navee_cli navee_random_llama navee_random_dsvl2 navee_demo_scenes navee_demo_drive navee_drive_bag)
if(TARGET navee_ros_play)
  add_dependencies(navee_demo_programs navee_ros_play)
endif()
