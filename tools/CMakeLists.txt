# Generators for fixtures and benchmark models.
find_package(CLI11 REQUIRED)
add_executable(navee_random_llama make_random_llama.cpp)
set_target_properties(navee_random_llama PROPERTIES OUTPUT_NAME navee-random-llama RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(navee_random_llama PRIVATE navee CLI11::CLI11)
navee_warnings(navee_random_llama)
