# Google Benchmark suites: one binary per bench/*.cpp file (bench_<name>).
# XNNPACK (Debian libxnnpack-dev + libpthreadpool-dev) is the QS8 convolution peer of bench_kernels; it is
# optional: without it bench_kernels times our kernels only.
find_path(GRCONV_XNNPACK_INCLUDE_DIR xnnpack.h)
find_path(GRCONV_PTHREADPOOL_INCLUDE_DIR pthreadpool.h)
find_library(GRCONV_XNNPACK_LIBRARY XNNPACK)
find_library(GRCONV_PTHREADPOOL_LIBRARY pthreadpool)
if(GRCONV_XNNPACK_INCLUDE_DIR AND GRCONV_PTHREADPOOL_INCLUDE_DIR AND GRCONV_XNNPACK_LIBRARY AND GRCONV_PTHREADPOOL_LIBRARY)
  set(GRCONV_HAVE_XNNPACK ON)
  message(STATUS "bench: XNNPACK peer enabled (${GRCONV_XNNPACK_LIBRARY})")
else()
  set(GRCONV_HAVE_XNNPACK OFF)
  message(STATUS "bench: XNNPACK not found (libxnnpack-dev, libpthreadpool-dev): bench_kernels runs without its peer")
endif()

# grconv_bench(<name> LIBS ...): bench_<name> from bench/<name>.cpp, linking the libraries that file includes.
function(grconv_bench name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(bench_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(bench_${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(bench_${name} PRIVATE GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRCONV_BIN_DIR="${PROJECT_BINARY_DIR}/firmware-host")
  grconv_isa_flags(${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
endfunction()

grconv_bench(kernels     LIBS grconv::bench_peak grconv::runtime_core)
grconv_bench(peak        LIBS grconv::bench_peak)
grconv_bench(layers      LIBS grconv::bench_peak grconv::runtime)
grconv_bench(layer_table LIBS grconv::runtime_core nlohmann_json::nlohmann_json)
grconv_bench(decode      LIBS grconv::runtime)
if(TARGET grconv::edge_node)  # the edge node needs DDS (GRCONV_WITH_DDS)
  grconv_bench(edge_latency LIBS grconv::edge_node grconv::camera_synthetic)
endif()

if(GRCONV_HAVE_XNNPACK AND TARGET bench_kernels)
  target_include_directories(bench_kernels SYSTEM PRIVATE ${GRCONV_XNNPACK_INCLUDE_DIR} ${GRCONV_PTHREADPOOL_INCLUDE_DIR})
  target_link_libraries(bench_kernels PRIVATE ${GRCONV_XNNPACK_LIBRARY} ${GRCONV_PTHREADPOOL_LIBRARY})
  target_compile_definitions(bench_kernels PRIVATE GRCONV_HAVE_XNNPACK=1)
endif()
