# grconv::tools: the offline side: PyTorch import, the int8 quantizer and its calibration, datasets, the
# rectangle metric, synthetic scenes; train/ (LibTorch, optional) builds grconv::train.
# Two parts are libraries of their own because something other than the tools needs them:
#   grconv::quantizer  the quantizer and calibration (standard library only): the kernels-only cross build's
#                      int8 tests quantize a model with it;
#   grconv::scenes     the synthetic scene generator (synth/): `grconv synth`, training, and the tests' and
#                      benchmarks' synthetic camera (drivers/camera/synthetic). The edge node does not link it.
# The Cornell/Jacquard file readers are runtime (model/runtime/io/): the edge node replays dataset folders.
set(quantizer_sources quant/calibration.cpp quant/quantizer.cpp)
add_library(grconv_quantizer STATIC ${quantizer_sources})
add_library(grconv::quantizer ALIAS grconv_quantizer)
target_link_libraries(grconv_quantizer PUBLIC grconv::runtime_core)
grconv_warnings(grconv_quantizer)
if(GRCONV_KERNELS_ONLY)
  return()
endif()

file(GLOB scenes_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/synth/*.cpp)
add_library(grconv_scenes STATIC ${scenes_sources})
add_library(grconv::scenes ALIAS grconv_scenes)
target_link_libraries(grconv_scenes PUBLIC grconv::runtime Eigen3::Eigen ${OpenCV_LIBS})
grconv_warnings(grconv_scenes)

file(GLOB_RECURSE tools_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER tools_sources EXCLUDE REGEX "/train/")
foreach(part IN LISTS quantizer_sources scenes_sources)
  cmake_path(ABSOLUTE_PATH part BASE_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  list(REMOVE_ITEM tools_sources ${part})
endforeach()
add_library(grconv_tools STATIC ${tools_sources})
add_library(grconv::tools ALIAS grconv_tools)
target_link_libraries(grconv_tools PUBLIC grconv::quantizer grconv::scenes grconv::runtime PRIVATE libzip::zip)
grconv_warnings(grconv_tools)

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
  target_link_libraries(grconv_train PUBLIC grconv::tools ${TORCH_LIBRARIES})
  target_compile_definitions(grconv_train PUBLIC GRCONV_HAVE_TRAINING=1)
endif()
