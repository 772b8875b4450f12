# The network, formats, preprocessing, decoding, datasets, metric.
grconv_library(model DEPS grconv::kernels ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS libzip::zip EXCLUDE "/train/")
if(GRCONV_WITH_TRAINING)
  find_package(Torch REQUIRED)
  file(GLOB_RECURSE train_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/train/*.cpp)
  add_library(grconv_train STATIC ${train_sources})
  add_library(grconv::train ALIAS grconv_train)
  target_link_libraries(grconv_train PUBLIC grconv::model ${TORCH_LIBRARIES})
  target_compile_definitions(grconv_train PUBLIC GRCONV_HAVE_TRAINING=1)
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/runtime/paths.cpp PROPERTIES
  COMPILE_DEFINITIONS "GRCONV_SOURCE_TREE=\"${PROJECT_SOURCE_DIR}\"")
