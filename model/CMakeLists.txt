# The network, formats, preprocessing, decoding, datasets, metric.
# cv::inpaint (depth inpainting, DESIGN.md §3) lives in OpenCV's photo module.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d photo)
grconv_library(model DEPS grconv::kernels ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS libzip::zip EXCLUDE "/train/")
if(GRCONV_WITH_TRAINING)
  find_package(Torch REQUIRED)
  # Torch's imported targets are directory-scoped: programs and tests linking grconv::train need them too.
  foreach(t torch torch_library torch_cpu torch_cpu_library c10 caffe2::Threads glog::glog gflags
            protobuf::libprotobuf protobuf::libprotobuf-lite protobuf::libprotoc protobuf::protoc)
    if(TARGET ${t})
      get_target_property(t_imported ${t} IMPORTED)
      get_target_property(t_alias ${t} ALIASED_TARGET)
      get_target_property(t_dir ${t} BINARY_DIR)
      if(t_imported AND NOT t_alias AND t_dir STREQUAL CMAKE_CURRENT_BINARY_DIR)
        set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
      endif()
    endif()
  endforeach()
  file(GLOB_RECURSE train_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/train/*.cpp)
  add_library(grconv_train STATIC ${train_sources})
  add_library(grconv::train ALIAS grconv_train)
  target_link_libraries(grconv_train PUBLIC grconv::model ${TORCH_LIBRARIES})
  target_compile_definitions(grconv_train PUBLIC GRCONV_HAVE_TRAINING=1)
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/runtime/paths.cpp PROPERTIES
  COMPILE_DEFINITIONS "GRCONV_SOURCE_TREE=\"${PROJECT_SOURCE_DIR}\"")
