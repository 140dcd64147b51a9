find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(navee_cli ${srcs})
set_target_properties(navee_cli PROPERTIES OUTPUT_NAME navee RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(navee_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
find_package(yaml-cpp REQUIRED)
target_link_libraries(navee_cli PRIVATE navee CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
navee_warnings(navee_cli)
# The command's files compile in batches of six (one translation unit each): CLI11, JSON, YAML and fmt
# are parsed once per batch. Off with -DNAVEE_UNITY_APP=OFF (e.g. to check each file's own includes).
option(NAVEE_UNITY_APP "Compile the navee command's files in batches (faster builds)" ON)
if(NAVEE_UNITY_APP)
  set_target_properties(navee_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
endif()
if(TARGET navee_dds)
  target_link_libraries(navee_cli PRIVATE navee_dds)  # navee autoware
endif()

# `navee profile` under mpirun (OpenMPI from Debian); without MPI the command runs as one process.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(navee_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(navee_cli PRIVATE NAVEE_HAVE_MPI=1)
endif()
