# grconv::base: grconv::Error, Tensor, where bundled data lives, and the scene camera file (camera.json, shared
# by the synthetic generator, the edge node and the controller). nlohmann_json is header-only.
add_library(grconv_base STATIC tensor.cpp paths.cpp)
add_library(grconv::base ALIAS grconv_base)
target_include_directories(grconv_base PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(grconv_base PUBLIC nlohmann_json::nlohmann_json)
set_source_files_properties(paths.cpp PROPERTIES
  COMPILE_DEFINITIONS "GRCONV_SOURCE_TREE=\"${PROJECT_SOURCE_DIR}\"")
if(NOT GRCONV_KERNELS_ONLY)  # the scene camera's transforms are Eigen's
  target_sources(grconv_base PRIVATE scene_camera.cpp)
  target_link_libraries(grconv_base PUBLIC Eigen3::Eigen)
endif()
grconv_warnings(grconv_base)
