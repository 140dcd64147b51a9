# navee-train (issue 11): trains the embedded driving VLM with libtorch and exports its GGUF files. Off by
# default (-DNAVEE_TRAINER=ON); Debian's libtorch-dev and an optimised BLAS come from `scripts/setup --trainer`.
find_package(CLI11 REQUIRED)

add_library(navee_trainer STATIC tiny_vlm.cpp training_data.cpp export_gguf.cpp)
target_include_directories(navee_trainer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# libtorch's headers are not warning-clean under navee's flags: include them as system headers.
target_include_directories(navee_trainer SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(navee_trainer PUBLIC navee_ee navee_demo_scene ${TORCH_LIBRARIES})
navee_warnings(navee_trainer)

add_executable(navee_train train_main.cpp)
set_target_properties(navee_train PROPERTIES OUTPUT_NAME navee-train RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(navee_train PRIVATE navee_trainer CLI11::CLI11)
navee_warnings(navee_train)
