# grconv::runtime: what the edge node needs at run time: the graph (graph/), model files (format/, io/npy),
# the int8 executor (quant/), preprocessing, grasp decoding and the executors behind network.hpp.
# grconv::runtime_core is its standard-library part (graph, int8 executor and its arena, the quantized form):
# the kernels-only cross build builds it, and its tests, without OpenCV or libzip.
set(runtime_core_sources graph/architecture.cpp graph/bn_fold.cpp graph/float_model.cpp
    quant/arena.cpp quant/int8_executor.cpp quant/quantized_model.cpp)
add_library(grconv_runtime_core STATIC ${runtime_core_sources})
add_library(grconv::runtime_core ALIAS grconv_runtime_core)
target_link_libraries(grconv_runtime_core PUBLIC grconv::base grconv::kernels)
grconv_warnings(grconv_runtime_core)
if(GRCONV_KERNELS_ONLY)
  return()
endif()

# OpenCV's photo module holds cv::inpaint, the tests' oracle for DepthInpainter; libzip reads .npz.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs photo)
file(GLOB_RECURSE runtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(TRANSFORM runtime_core_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(REMOVE_ITEM runtime_sources ${runtime_core_sources})
add_library(grconv_runtime STATIC ${runtime_sources})
add_library(grconv::runtime ALIAS grconv_runtime)
target_link_libraries(grconv_runtime PUBLIC grconv::runtime_core ${OpenCV_LIBS} PRIVATE libzip::zip)
grconv_warnings(grconv_runtime)
